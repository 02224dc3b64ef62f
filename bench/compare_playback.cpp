#include "compare_playback.h"

#include <malloc.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "compare_draco.h"
#include "t3dv/decoder.h"

namespace t3dv::bench {
namespace {
std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
}  // namespace

void configure_player_allocator() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double own_peak_rss_mib() {
  // VmHWM belongs to the current address space (reset by exec), unlike ru_maxrss, which keeps
  // the high-water mark of the forked parent image.
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return peak_rss_mib();
  char line[256];
  double kib = -1;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, "VmHWM: %lf kB", &kib) == 1) break;
  }
  std::fclose(f);
  return kib >= 0 ? kib / 1024.0 : peak_rss_mib();
}

double peak_rss_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

Result<std::vector<std::vector<std::uint8_t>>> read_stream_blob(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found(path + ": cannot open");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  std::vector<std::vector<std::uint8_t>> streams;
  if (bytes.size() < 4) return corrupt(path + ": truncated stream blob");
  const std::uint32_t n = get_u32(bytes.data());
  std::size_t pos = 4;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (bytes.size() - pos < 4) return corrupt(path + ": truncated stream blob");
    const std::uint32_t size = get_u32(bytes.data() + pos);
    pos += 4;
    if (bytes.size() - pos < size) return corrupt(path + ": truncated stream blob");
    streams.emplace_back(bytes.begin() + std::ptrdiff_t(pos),
                         bytes.begin() + std::ptrdiff_t(pos + size));
    pos += size;
  }
  return streams;
}

Result<Playback> play_t3dv(const std::string& path, bool normals) {
  Playback p;
  const double c0 = thread_cpu_ms(), w0 = wall_ms();
  T3DV_ASSIGN_OR_RETURN(Decoder decoder, Decoder::open(path));
  DecodedFrame frame;
  p.frames = decoder.frame_count();
  p.frame_cpu_ms.reserve(p.frames);
  for (std::uint32_t i = 0; i < p.frames; ++i) {
    const double f0 = thread_cpu_ms();
    T3DV_RETURN_IF_ERROR(decoder.decode(FrameIndex(i), frame, normals));
    p.frame_cpu_ms.push_back(thread_cpu_ms() - f0);
  }
  p.cpu_ms_total = thread_cpu_ms() - c0;
  p.wall_ms_total = wall_ms() - w0;
  p.keyframe_switches = decoder.stats().keyframe_switches;
  p.keyframe_loads = decoder.stats().keyframe_loads;
  p.peak_rss_mib = own_peak_rss_mib();
  return p;
}

Result<Playback> play_draco(const std::string& blob_path) {
  T3DV_ASSIGN_OR_RETURN(const auto streams, read_stream_blob(blob_path));
  Playback p;
  p.frames = std::uint32_t(streams.size());
  Mesh mesh;
  const double c0 = thread_cpu_ms(), w0 = wall_ms();
  for (const auto& s : streams) {
    const double f0 = thread_cpu_ms();
    T3DV_RETURN_IF_ERROR(draco_decode_frame(s, mesh));
    p.frame_cpu_ms.push_back(thread_cpu_ms() - f0);
  }
  p.cpu_ms_total = thread_cpu_ms() - c0;
  p.wall_ms_total = wall_ms() - w0;
  p.keyframe_switches = p.keyframe_loads = p.frames;  // every frame is a keyframe
  p.peak_rss_mib = own_peak_rss_mib();
  return p;
}

int play_main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: bench_play t3dv|t3dv-normals|draco PATH\n");
    return 2;
  }
  const std::string kind = argv[1], path = argv[2];
  configure_player_allocator();
  Result<Playback> r = kind == "draco"          ? play_draco(path)
                       : kind == "t3dv"         ? play_t3dv(path, false)
                       : kind == "t3dv-normals" ? play_t3dv(path, true)
                                                : Result<Playback>(invalid_argument("kind"));
  if (!r.ok()) {
    std::fprintf(stderr, "play %s %s: %s\n", kind.c_str(), path.c_str(),
                 r.status().message().c_str());
    return 1;
  }
  nlohmann::json j{{"frames", r->frames},
                   {"cpu_ms_total", r->cpu_ms_total},
                   {"wall_ms_total", r->wall_ms_total},
                   {"frame_cpu_ms", r->frame_cpu_ms},
                   {"keyframe_switches", r->keyframe_switches},
                   {"keyframe_loads", r->keyframe_loads},
                   {"peak_rss_mib", r->peak_rss_mib}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace t3dv::bench
