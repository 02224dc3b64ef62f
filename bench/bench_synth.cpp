// bench_synth: the sample capture's cost.
// 1. Per-frame generation (timeline, primitives, meshing, noise, UVs) at the default size
//    (30k triangles), single thread: median over 21 frames spread over the built-in script,
//    thread CPU time and wall time (the machine is shared).
// 2. write_synth_capture of 100 frames with -j1 and -j2 (wall time), into a temporary directory.
// Usage: bench_synth [frames_for_write=100] [triangles=30000]
#include <tbb/task_arena.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "t3dv/internal/synth.h"

namespace {

double thread_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint32_t write_frames = argc > 1 ? std::uint32_t(std::atoi(argv[1])) : 100;
  t3dv::SynthOptions o;
  if (argc > 2) o.triangles = std::uint32_t(std::atoi(argv[2]));
  auto cap = t3dv::SynthCapture::create(o);
  if (!cap.ok()) {
    std::fprintf(stderr, "%s\n", cap.status().to_string().c_str());
    return 1;
  }
  std::vector<double> cpu, wall, tris;
  for (int i = 0; i < 21; ++i) {
    const std::uint32_t f = std::uint32_t(i * (cap->frame_count() - 1) / 20);
    const double c0 = thread_ms(), w0 = wall_ms();
    auto fr = cap->frame(t3dv::FrameIndex(f));
    cpu.push_back(thread_ms() - c0);
    wall.push_back(wall_ms() - w0);
    if (!fr.ok()) return 1;
    tris.push_back(double(fr->mesh.triangle_count()));
  }
  std::printf(
      "frame generation (%u-triangle target, 1 thread, 21 frames): median %.1f ms CPU, "
      "%.1f ms wall; max %.1f ms CPU; median %.0f triangles\n",
      o.triangles, median(cpu), median(wall), *std::max_element(cpu.begin(), cpu.end()),
      median(tris));
  {
    const double c0 = thread_ms();
    auto a = cap->atlas(t3dv::FrameIndex(0));
    std::printf("atlas rendering (1024x1024): %.1f ms CPU\n", thread_ms() - c0);
    if (!a.ok()) return 1;
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("t3dv_bench_synth_" + std::to_string(getpid()));
  {
    // The writer's share: formatting and writing one frame's OBJ (+ MTL).
    fs::create_directories(dir);
    auto fr = cap->frame(t3dv::FrameIndex(300));
    if (!fr.ok()) return 1;
    std::vector<double> obj;
    for (int i = 0; i < 5; ++i) {
      const double c0 = thread_ms();
      if (!t3dv::write_obj(fr->mesh, (dir / "f.obj").string()).ok()) return 1;
      obj.push_back(thread_ms() - c0);
    }
    std::printf("write_obj of one %zu-triangle frame: median %.1f ms CPU, %.2f MB\n",
                fr->mesh.triangle_count(), median(obj), double(fs::file_size(dir / "f.obj")) / 1e6);
  }
  t3dv::SynthOptions wo = o;
  wo.frames = write_frames;
  for (int threads : {1, 2}) {
    fs::remove_all(dir);
    t3dv::SynthWriteSummary summary;
    const double w0 = wall_ms();
    t3dv::Status st;
    tbb::task_arena(threads).execute(
        [&] { st = t3dv::write_synth_capture(wo, dir.string(), {}, &summary); });
    const double ms = wall_ms() - w0;
    if (!st.ok()) {
      std::fprintf(stderr, "%s\n", st.to_string().c_str());
      return 1;
    }
    std::printf("write_synth_capture %u frames, -j%d: %.2f s wall (%.1f ms/frame), %.1f MB\n",
                write_frames, threads, ms / 1e3, ms / write_frames,
                double(summary.bytes_written) / 1e6);
  }
  fs::remove_all(dir);
  return 0;
}
