// bench_quality: the conformance metric on a 30k-triangle pair (a torus with the surface area
// of a person, ~2.4 m², against a copy with ~1 mm Gaussian vertex noise), single-threaded.
// Prints the median over 21 runs of the whole comparison and of its two halves: voxelizing
// both meshes, and the nearest-voxel searches in both directions. Also a pair 2 voxels apart
// (the sphere scaled by 1.02) where few voxels coincide, and the sample capture's performer
// (t3dv/internal/synth.h, ~30k triangles): against itself with 1 mm noise, two consecutive frames,
// and with its upper half moved 4 cm (far voxels, as in a badly fitted trial coding).
#include <time.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "shapes.h"
#include "t3dv/internal/synth.h"
#include "t3dv/quality.h"

namespace {

// Thread CPU time: the machine is shared, and CPU time does not count the time this thread
// waits for a core (wall time is printed beside it).
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  }
};

double ms_since(double t0) {
  return Clock::now() - t0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int g_runs = 21;

int run(const char* name, const t3dv::Mesh& ref, const t3dv::Mesh& test) {
  const int kRuns = g_runs;
  std::vector<double> total, vox, search, wall;
  t3dv::FrameMetric last;
  for (int r = 0; r < kRuns; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const auto t0 = Clock::now();
    auto grid = t3dv::grid_for_reference(ref);
    auto a = t3dv::voxelize(ref, *grid);
    auto b = t3dv::voxelize(test, *grid);
    if (!grid.ok() || !a.ok() || !b.ok()) {
      std::fprintf(stderr, "bench_quality: voxelize failed\n");
      return 1;
    }
    const double t_vox = ms_since(t0);
    const auto t1 = Clock::now();
    auto m = t3dv::compare_voxel_sets(*a, *b);
    const double t_search = ms_since(t1);
    const double t_total = ms_since(t0);
    if (!m.ok()) {
      std::fprintf(stderr, "bench_quality: %s\n", m.status().to_string().c_str());
      return 1;
    }
    last = *m;
    vox.push_back(t_vox);
    search.push_back(t_search);
    total.push_back(t_total);
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
  }
  std::printf(
      "%-28s %6zu/%6zu tris  %7zu/%7zu voxels  cpu %6.2f ms (voxelize %6.2f, nearest "
      "%6.2f)  wall %6.2f ms  psnr %.2f dB  hausdorff %.1f mm\n",
      name, ref.triangle_count(), test.triangle_count(), last.ref_voxels, last.test_voxels,
      median(total), median(vox), median(search), median(wall), last.psnr_db, last.hausdorff_mm);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) g_runs = std::max(1, std::atoi(argv[1]));  // bench_quality [runs]
  using t3dv::Mesh;
  // 150 × 100 × 2 = 30,000 triangles; area 4π²·0.4·0.15 ≈ 2.37 m².
  const Mesh torus = t3dv::test::make_torus(150, 100, 0.4f, 0.15f);
  Mesh noisy = torus;
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  for (t3dv::Vec3f& p : noisy.positions) p += t3dv::Vec3f(noise(rng), noise(rng), noise(rng));
  // 87 × 174 × 2 − 2·174 ≈ 30k triangles.
  const Mesh sphere = t3dv::test::make_sphere(87, 174, 0.5f);
  Mesh grown = sphere;
  for (t3dv::Vec3f& p : grown.positions) p *= 1.02f;
  std::printf("bench_quality: median of %d runs, single thread, thread CPU time\n", g_runs);
  int rc = run("torus vs 1 mm noise", torus, noisy);
  rc |= run("torus vs itself", torus, torus);
  rc |= run("sphere r0.5 vs scaled 1.02", sphere, grown);
  t3dv::SynthOptions so;
  so.frames = 2;
  auto capture = t3dv::SynthCapture::create(so);
  if (!capture.ok()) {
    std::fprintf(stderr, "bench_quality: %s\n", capture.status().to_string().c_str());
    return 1;
  }
  auto f0 = capture->frame(t3dv::FrameIndex(0));
  auto f1 = capture->frame(t3dv::FrameIndex(1));
  if (!f0.ok() || !f1.ok()) {
    std::fprintf(stderr, "bench_quality: synth frame failed\n");
    return 1;
  }
  Mesh performer_noisy = f0->mesh;
  for (t3dv::Vec3f& p : performer_noisy.positions) {
    p += t3dv::Vec3f(noise(rng), noise(rng), noise(rng));
  }
  rc |= run("performer vs 1 mm noise", f0->mesh, performer_noisy);
  rc |= run("performer frame 0 vs 1", f0->mesh, f1->mesh);
  // A badly fitted frame: the upper half (y > 0.9 m) moved 4 cm, so most of its voxels have
  // nothing within the 27-block neighbourhood (the metric's far search).
  Mesh half_moved = f0->mesh;
  for (t3dv::Vec3f& p : half_moved.positions) {
    if (p.y() > 0.9f) p += t3dv::Vec3f(0.04f, 0.0f, 0.0f);
  }
  rc |= run("performer half moved 4 cm", f0->mesh, half_moved);
  return rc;
}
