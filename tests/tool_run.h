// Runs the built `t3dv` tool (T3DV_TOOL) with arguments and captures its exit code and output,
// for the tests of the command line.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace t3dv::test {

struct ToolRun {
  int code = -1;
  std::string out, err;
};

/// `args` go to the shell unquoted (quote paths yourself). Output goes through files named per
/// process and call, since ctest runs the cases of one binary in parallel processes.
inline ToolRun run_tool(const std::string& args) {
  static std::atomic<int> calls{0};
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(calls++);
  const std::string out = (dir / ("t3dv_tool_out_" + tag + ".txt")).string();
  const std::string err = (dir / ("t3dv_tool_err_" + tag + ".txt")).string();
  const std::string cmd = std::string("\"") + T3DV_TOOL + "\" " + args + " >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  ToolRun r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream o(out), e(err);
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

}  // namespace t3dv::test
