// bench_stream FILE.t3dv [--rate MBPS] [--piece BYTES] [--prefetch FRAMES]
//
// What a streaming player sees (spec/t3dv-format.md §6.4), side by side in one run:
// 1. Playback in real time at the file's fps on the calling thread, once without and once with
//    keyframe prefetch (DecoderOptions::prefetch_frames): per-frame wall time of decode() (what
//    the playing thread waits), p50 / p99 / max, the frames later than one frame interval, the
//    keyframe switches, and the keyframe cache's peak bytes.
// 2. A throttled push stream (the file arriving at MBPS megabytes per second in pieces of BYTES):
//    the time and bytes until frame 0 is decodable, and until the middle frame is.
// Wall times (the machine is shared: run it twice and compare medians; the figures of one run
// are measured side by side).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "t3dv/decoder.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::size_t(p * double(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

struct PlayResult {
  std::vector<double> call_ms;
  std::uint32_t late = 0;
  std::uint64_t switches = 0, loads = 0, peak_cache = 0;
};

// Decodes every frame at its presentation time (frame i at i / fps after the start).
bool play_real_time(const std::string& path, std::uint32_t prefetch, PlayResult& out) {
  t3dv::DecoderOptions options;
  options.prefetch_frames = prefetch;
  auto dec = t3dv::Decoder::open(path, options);
  if (!dec.ok()) {
    std::fprintf(stderr, "bench_stream: %s\n", dec.status().to_string().c_str());
    return false;
  }
  const double interval_ms = 1000.0 / dec->fps();
  t3dv::DecodedFrame frame;
  const auto start = Clock::now();
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    std::this_thread::sleep_until(
        start + std::chrono::microseconds(std::int64_t(double(i) * interval_ms * 1000.0)));
    const auto t = Clock::now();
    const t3dv::Status s = dec->decode(t3dv::FrameIndex(i), frame, false);
    const double ms = ms_since(t);
    if (!s.ok()) {
      std::fprintf(stderr, "bench_stream: %s\n", s.to_string().c_str());
      return false;
    }
    out.call_ms.push_back(ms);
    if (ms > interval_ms) ++out.late;
    out.peak_cache = std::max(out.peak_cache, dec->stats().cache_bytes);
  }
  out.switches = dec->stats().keyframe_switches;
  out.loads = dec->stats().keyframe_loads;
  return true;
}

// Frame 0 is the open latency (its keyframe cannot be prefetched): reported apart.
void print_play(const char* name, const PlayResult& r) {
  const std::vector<double> after(r.call_ms.begin() + (r.call_ms.empty() ? 0 : 1), r.call_ms.end());
  const auto over_2ms =
      std::count_if(after.begin(), after.end(), [](double ms) { return ms > 2.0; });
  std::printf(
      "  %-22s frame 0 %6.2f ms; then p50 %6.3f ms  p99 %6.3f ms  max %6.3f ms  >2 ms %3ld  "
      "late %3u  switches %4llu  loads %4llu  peak cache %6.1f MiB\n",
      name, r.call_ms.empty() ? 0.0 : r.call_ms[0], percentile(after, 0.5), percentile(after, 0.99),
      percentile(after, 1.0), long(over_2ms), r.late, (unsigned long long)r.switches,
      (unsigned long long)r.loads, double(r.peak_cache) / (1 << 20));
}

// Pushes the file at `rate` bytes per second in pieces; reports when frames 0 and mid become
// decodable.
void throttled_stream(const std::vector<std::uint8_t>& bytes, double rate, std::size_t piece) {
  t3dv::Decoder dec = t3dv::Decoder::open_stream();
  const auto start = Clock::now();
  double first_ms = -1, mid_ms = -1;
  std::uint64_t first_bytes = 0, mid_bytes = 0;
  std::uint32_t mid = 0;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    std::this_thread::sleep_until(start +
                                  std::chrono::microseconds(std::int64_t(double(at) / rate * 1e6)));
    const std::size_t n = std::min(piece, bytes.size() - at);
    if (!dec.push({bytes.data() + at, n}).ok()) break;
    if (!dec.opened()) continue;
    mid = dec.frame_count() / 2;
    t3dv::DecodedFrame frame;
    if (first_ms < 0 && dec.ready(t3dv::FrameIndex(0)).ok() &&
        dec.decode(t3dv::FrameIndex(0), frame, false).ok()) {
      first_ms = ms_since(start);
      first_bytes = at + n;
    }
    if (mid_ms < 0 && dec.ready(t3dv::FrameIndex(mid)).ok()) {
      mid_ms = ms_since(start);
      mid_bytes = at + n;
    }
    if (first_ms >= 0 && mid_ms >= 0) break;
  }
  const double total_ms = double(bytes.size()) / rate * 1e3;
  if (first_ms < 0) {
    std::printf("  frame 0 never decodable before the end of the stream (standard layout?)\n");
    return;
  }
  std::printf("  frame 0: %8.1f ms, %5.1f %% of %zu bytes (whole file: %.1f ms)\n", first_ms,
              100.0 * double(first_bytes) / double(bytes.size()), bytes.size(), total_ms);
  std::printf("  frame %u: %8.1f ms, %5.1f %%\n", mid, mid_ms,
              100.0 * double(mid_bytes) / double(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_stream FILE.t3dv [--rate MBPS] [--piece BYTES] [--prefetch N]\n");
    return 2;
  }
  const std::string path = argv[1];
  double rate_mbps = 2.0;
  std::size_t piece = 16384;
  std::uint32_t prefetch = 0;
  for (int a = 2; a + 1 < argc; a += 2) {
    if (std::strcmp(argv[a], "--rate") == 0)
      rate_mbps = std::atof(argv[a + 1]);
    else if (std::strcmp(argv[a], "--piece") == 0)
      piece = std::size_t(std::atol(argv[a + 1]));
    else if (std::strcmp(argv[a], "--prefetch") == 0)
      prefetch = std::uint32_t(std::atol(argv[a + 1]));
    else
      return 2;
  }
  if (!(rate_mbps > 0) || piece == 0) return 2;
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    std::fprintf(stderr, "bench_stream: %s: cannot read\n", path.c_str());
    return 1;
  }
  auto probe = t3dv::Decoder::open(path);
  if (!probe.ok()) {
    std::fprintf(stderr, "bench_stream: %s\n", probe.status().to_string().c_str());
    return 1;
  }
  if (prefetch == 0) prefetch = std::uint32_t(probe->fps() + 0.5);  // one second ahead
  std::printf("bench_stream %s: %u frames at %.2f fps, %u keyframes, %zu bytes\n", path.c_str(),
              probe->frame_count(), probe->fps(), probe->keyframe_count(), bytes.size());
  std::printf("real-time playback, decode() wall time on the playing thread:\n");
  PlayResult plain, ahead;
  if (!play_real_time(path, 0, plain) || !play_real_time(path, prefetch, ahead)) return 1;
  print_play("no prefetch", plain);
  char name[64];
  std::snprintf(name, sizeof name, "prefetch %u frames", prefetch);
  print_play(name, ahead);
  std::printf("throttled push stream at %.2f MB/s, pieces of %zu bytes:\n", rate_mbps, piece);
  throttled_stream(bytes, rate_mbps * 1e6, piece);
  return 0;
}
