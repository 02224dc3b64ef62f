// bench_io: the mesh I/O figures. Writes a procedural 30k-triangle torus with per-corner UVs
// (seam, so UVs are indexed separately from positions) and jittered full-precision
// coordinates (~2 MB OBJ) to a temporary directory, then reports the median of N=30 runs of:
// read_obj, tinyobjloader on the same file (the packaged parser we chose not to use; see
// libcodec/src/io/obj_reader.cpp), write_obj, write_ply binary and read_ply binary.
#include <tiny_obj_loader.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "t3dv/io.h"

namespace {

using namespace t3dv;

/// rings x sides torus = 2 * rings * sides triangles, UVs on a (rings+1) x (sides+1) grid.
Mesh make_bench_torus(int rings, int sides) {
  Mesh m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-1e-4f, 1e-4f);
  const float pi = 3.14159265358979f;
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const float a = 2 * pi * float(i) / float(rings), b = 2 * pi * float(j) / float(sides);
      const float r = 0.6f + 0.2f * std::cos(b);
      m.positions.emplace_back(r * std::cos(a) + jitter(rng), 0.2f * std::sin(b) + jitter(rng),
                               r * std::sin(a) + jitter(rng));
    }
  }
  for (int i = 0; i <= rings; ++i) {
    for (int j = 0; j <= sides; ++j) m.uvs.emplace_back(float(i) / rings, float(j) / sides);
  }
  auto v = [&](int i, int j) { return std::uint32_t((i % rings) * sides + (j % sides)); };
  auto t = [&](int i, int j) { return std::uint32_t(i * (sides + 1) + j); };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      m.triangles.push_back({v(i, j), v(i, j + 1), v(i + 1, j)});
      m.uv_triangles.push_back({t(i, j), t(i, j + 1), t(i + 1, j)});
      m.triangles.push_back({v(i + 1, j), v(i, j + 1), v(i + 1, j + 1)});
      m.uv_triangles.push_back({t(i + 1, j), t(i, j + 1), t(i + 1, j + 1)});
    }
  }
  return m;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
}

/// Median wall-clock and median thread-CPU time of `runs` calls. The machine is shared, so the
/// CPU time is the steadier figure (it excludes time spent waiting for a core).
struct Timing {
  double wall_ms, cpu_ms;
};
Timing median_ms(int runs, const std::function<bool()>& fn) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    if (!fn()) {
      std::fprintf(stderr, "bench_io: run failed\n");
      std::exit(1);
    }
    cpu.push_back(thread_cpu_ms() - c0);
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main() {
  namespace fs = std::filesystem;
  const int kRuns = 30;
  const fs::path dir = fs::temp_directory_path() / ("t3dv_bench_io_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string obj = (dir / "torus.obj").string(), ply = (dir / "torus.ply").string();
  const Mesh mesh = make_bench_torus(150, 100);
  if (Status s = write_obj(mesh, obj); !s.ok()) {
    std::fprintf(stderr, "bench_io: %s\n", s.to_string().c_str());
    return 1;
  }
  if (Status s = write_ply(mesh, ply, PlyEncoding::kBinaryLittleEndian); !s.ok()) {
    std::fprintf(stderr, "bench_io: %s\n", s.to_string().c_str());
    return 1;
  }
  std::printf("mesh: %zu vertices, %zu triangles, %zu UVs; OBJ %.2f MB, PLY binary %.2f MB\n",
              mesh.vertex_count(), mesh.triangle_count(), mesh.uvs.size(),
              double(fs::file_size(obj)) / 1e6, double(fs::file_size(ply)) / 1e6);

  std::size_t check = 0;
  const Timing read_obj_ms = median_ms(kRuns, [&] {
    auto r = read_obj(obj);
    if (!r.ok() || r->triangles != mesh.triangles) return false;
    check += r->vertex_count();
    return true;
  });
  const Timing tinyobj_ms = median_ms(kRuns, [&] {
    tinyobj::ObjReader reader;
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    if (!reader.ParseFromFile(obj, config)) return false;
    check += reader.GetAttrib().vertices.size();
    return true;
  });
  const Timing write_obj_ms = median_ms(kRuns, [&] { return write_obj(mesh, obj).ok(); });
  const Timing write_ply_ms =
      median_ms(kRuns, [&] { return write_ply(mesh, ply, PlyEncoding::kBinaryLittleEndian).ok(); });
  const Timing read_ply_ms = median_ms(kRuns, [&] {
    auto r = read_ply(ply);
    if (!r.ok() || r->triangles != mesh.triangles) return false;
    check += r->vertex_count();
    return true;
  });
  std::printf("median of %d runs, single-threaded (wall / thread CPU):\n", kRuns);
  auto row = [](const char* what, Timing t, const char* note) {
    std::printf("  %-20s %8.2f ms %8.2f ms  %s\n", what, t.wall_ms, t.cpu_ms, note);
  };
  row("read_obj", read_obj_ms, "(budget 20 ms)");
  row("tinyobjloader read", tinyobj_ms, "(same file, triangulate; for comparison)");
  row("write_obj", write_obj_ms, "");
  row("write_ply binary", write_ply_ms, "");
  row("read_ply binary", read_ply_ms, "");
  std::error_code ec;
  fs::remove_all(dir, ec);
  return check > 0 ? 0 : 1;
}
