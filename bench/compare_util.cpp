#include "compare_util.h"

#include "compare_playback.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <nlohmann/json.hpp>

#include "t3dv/io.h"

namespace t3dv::bench {

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  // Nearest rank: the smallest value with at least p % of the values at or below it.
  const double rank = std::ceil(p / 100.0 * double(v.size()));
  const std::size_t i = std::size_t(std::clamp(rank, 1.0, double(v.size()))) - 1;
  return v[i];
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean_finite(const std::vector<double>& v) {
  double s = 0;
  std::size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) s += x, ++n;
  }
  return n ? s / double(n) : std::numeric_limits<double>::quiet_NaN();
}

namespace {
void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}
}  // namespace

Status write_stream_blob(const std::string& path,
                         const std::vector<std::vector<std::uint8_t>>& streams) {
  std::vector<std::uint8_t> out;
  put_u32(out, std::uint32_t(streams.size()));
  for (const auto& s : streams) {
    put_u32(out, std::uint32_t(s.size()));
    out.insert(out.end(), s.begin(), s.end());
  }
  return write_file_atomic(path, out.data(), out.size());
}

Result<Playback> run_playback_child(const std::string& exe, const std::string& kind,
                                    const std::string& path) {
  int fds[2];
  if (pipe(fds) != 0) return io_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) return io_error("fork failed");
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    execl(exe.c_str(), exe.c_str(), kind.c_str(), path.c_str(), (char*)nullptr);
    _exit(127);
  }
  close(fds[1]);
  std::string out;
  char buf[65536];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, std::size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return internal_error("playback child failed for " + kind + " " + path);
  }
  const auto j = nlohmann::json::parse(out, nullptr, false);
  if (j.is_discarded()) return internal_error("playback child printed no JSON");
  Playback p;
  p.frames = j["frames"];
  p.cpu_ms_total = j["cpu_ms_total"];
  p.wall_ms_total = j["wall_ms_total"];
  p.frame_cpu_ms = j["frame_cpu_ms"].get<std::vector<double>>();
  p.keyframe_switches = j["keyframe_switches"];
  p.keyframe_loads = j["keyframe_loads"];
  p.peak_rss_mib = j["peak_rss_mib"];
  return p;
}

}  // namespace t3dv::bench
