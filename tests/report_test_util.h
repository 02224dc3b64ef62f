// Shared by the `t3dv report` tests: running the built tool, a small encoded synth capture
// (made once per test binary through the CLI), counting substrings of a page.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch_dir.h"

namespace t3dv::test {

namespace fs = std::filesystem;

struct ToolRun {
  int status = -1;  ///< exit status
  std::string out, err;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline fs::path report_temp_dir(const std::string& name) {
  return scratch_dir("t3dv_report_" + name);
}

/// Runs `env_prefix "T3DV_TOOL" args` through the shell, capturing stdout and stderr.
inline ToolRun run_tool(const std::string& args, const std::string& env_prefix = "") {
  static int counter = 0;
  const fs::path d = report_temp_dir("run");
  const fs::path out = d / ("out" + std::to_string(counter));
  const fs::path err = d / ("err" + std::to_string(counter++));
  const std::string cmd = env_prefix + " \"" + std::string(T3DV_TOOL) + "\" " + args + " >\"" +
                          out.string() + "\" 2>\"" + err.string() + "\"";
  const int st = std::system(cmd.c_str());
  ToolRun r;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

/// A 16-frame capture of two poses (1500 triangles: fast even under the sanitizers), encoded with
/// its labels.
struct SmallEncoding {
  fs::path dir;
  fs::path capture;
  fs::path file;  ///< the .t3dv
};

inline const SmallEncoding& small_encoding() {
  static const SmallEncoding e = [] {
    SmallEncoding s;
    s.dir = report_temp_dir("capture");
    s.capture = s.dir / "cap";
    s.file = s.dir / "small.t3dv";
    std::ofstream(s.dir / "two.script") << "stand 0.5\nraise_arms 0.5\n";
    const ToolRun synth = run_tool("synth -o \"" + s.capture.string() +
                                   "\" --frames 16 --triangles 1500 --seed 3 --script \"" +
                                   (s.dir / "two.script").string() + "\" --quiet");
    EXPECT_EQ(synth.status, 0) << synth.err;
    const ToolRun enc =
        run_tool("encode \"" + s.capture.string() + "\" -o \"" + s.file.string() +
                 "\" --labels \"" + (s.capture / "labels.json").string() + "\" --quiet -j 2");
    EXPECT_EQ(enc.status, 0) << enc.err;
    return s;
  }();
  return e;
}

inline std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace t3dv::test
