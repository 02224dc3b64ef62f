// render_dot_svg (graphviz.h): posix_spawnp with stdout and stderr redirected to files in a
// private temporary directory (no shell, so nothing in the graph text is interpreted).
#include "graphviz.h"

#include <fcntl.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "t3dv/io.h"

extern char** environ;

namespace t3dv::report {
namespace {

namespace fs = std::filesystem;

// Removes the directory when the render returns, whatever the path.
struct TempDir {
  fs::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Result<std::string> render_dot_svg(const std::string& dot_source) {
  std::error_code ec;
  std::string tmpl = (fs::temp_directory_path(ec) / "t3dv_dot_XXXXXX").string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    return io_error(std::string("cannot create a temporary directory for dot: ") +
                    std::strerror(errno));
  TempDir dir{fs::path(buf.data())};
  const std::string in = (dir.path / "graph.dot").string();
  const std::string out = (dir.path / "graph.svg").string();
  const std::string err = (dir.path / "dot.err").string();
  T3DV_RETURN_IF_ERROR(write_file_atomic(in, dot_source.data(), dot_source.size()));

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::string a0 = "dot", a1 = "-Tsvg", a2 = "-o", a3 = out, a4 = in;
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), a4.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "dot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == ENOENT) {
    return not_found(
        "Graphviz `dot` was not found on PATH (install the Debian package graphviz; "
        "tools/setup.sh does)");
  }
  if (rc != 0) return internal_error(std::string("cannot run dot: ") + std::strerror(rc));
  int wstatus = 0;
  while (::waitpid(pid, &wstatus, 0) < 0) {
    if (errno != EINTR) return internal_error(std::string("waitpid(dot): ") + std::strerror(errno));
  }
  // glibc's posix_spawnp reports a missing program as exit status 127 of the child.
  if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 127 && !fs::exists(out)) {
    return not_found(
        "Graphviz `dot` was not found on PATH (install the Debian package graphviz; "
        "tools/setup.sh does)");
  }
  if (!WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    std::string msg = slurp(err);
    if (msg.size() > 400) msg.resize(400);
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    const std::string how = WIFEXITED(wstatus)
                                ? "exit status " + std::to_string(WEXITSTATUS(wstatus))
                                : "signal " + std::to_string(WTERMSIG(wstatus));
    return internal_error("dot -Tsvg failed (" + how + ")" + (msg.empty() ? "" : ": " + msg));
  }
  const std::string svg = slurp(out);
  const std::size_t begin = svg.find("<svg");
  const std::size_t end = svg.rfind("</svg>");
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    return internal_error("dot -Tsvg wrote no <svg> element");
  return svg.substr(begin, end + 6 - begin);
}

}  // namespace t3dv::report
