// bench_fitting: the encoder-side geometry per default sample frame (≈30k triangles), single
// thread: build_skin_binding of a keyframe (after its Draco round trip), SurfaceTarget::build,
// initial_transforms, fit_node_transforms, and SurfaceTarget::along over every vertex (the
// residual layer's query). Keyframes are the middles of the script's segments; targets are
// frames 1, 4 and 12 after them inside the segment. Figures are thread-CPU medians; fit errors
// are mean distances (mm) of the decoder-path skinned keyframe to the target surface.
//   bench_fitting [keyframes] [triangles]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "t3dv/internal/fitting.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"

namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::size_t(p * double(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace t3dv;
  const int keyframes = argc > 1 ? std::atoi(argv[1]) : 8;
  SynthOptions so;
  so.triangles = argc > 2 ? std::uint32_t(std::atoi(argv[2])) : 30000;
  auto capture = SynthCapture::create(so);
  if (!capture.ok()) {
    std::fprintf(stderr, "bench_fitting: %s\n", capture.status().to_string().c_str());
    return 1;
  }
  std::vector<std::uint32_t> keys;
  for (const SynthSegment& s : capture->segments()) {
    if (s.last >= s.first + 30) keys.push_back((s.first + s.last) / 2 - 6);
  }
  if (int(keys.size()) > keyframes) keys.resize(std::size_t(keyframes));
  const std::uint32_t offsets[] = {1, 4, 12};
  std::vector<double> chain_ms, bind_ms, target_ms, init_ms, fit_ms, along_ms;
  std::vector<double> err_init[3], err_fit[3], rms_fit[3], max_fit[3], err_id[3], err_idfit[3];
  std::vector<double> along_hits;
  std::size_t vertices = 0, bones = 0;
  for (std::uint32_t k : keys) {
    auto key = capture->frame(FrameIndex(k));
    if (!key.ok()) return 1;
    auto graph = analyze_mesh(key->mesh);
    auto bits = encode_keyframe_mesh(key->mesh, {12, 12, 7});  // as in earlier results
    if (!graph.ok() || !bits.ok()) return 1;
    auto decoded = decode_keyframe_mesh(*bits);
    if (!decoded.ok()) return 1;
    double t0 = cpu_ms();
    auto binding = build_skin_binding(decoded->positions, key->mesh, *graph);
    bind_ms.push_back(cpu_ms() - t0);
    if (!binding.ok()) {
      std::fprintf(stderr, "bench_fitting: %s\n", binding.status().to_string().c_str());
      return 1;
    }
    vertices += decoded->vertex_count();
    bones += binding->bone_count();
    const std::vector<Vec3f> normals = vertex_normals(*decoded);
    const BoneAdjacency adj = bone_adjacency(*graph);
    // The encoder's tracking: frames k+1 ... k+12, each started from the previous fit (the
    // keyframe's own transforms are the identity).
    std::vector<RigidTransform> prev(binding->bone_count());
    for (std::uint32_t d = 1; d <= 12; ++d) {
      auto frame = capture->frame(FrameIndex(k + d));
      if (!frame.ok()) return 1;
      auto target = SurfaceTarget::build(frame->mesh);
      if (!target.ok()) return 1;
      FitOptions fo;
      fo.rest_normals = normals;
      fo.adjacency = adj;
      t0 = cpu_ms();
      auto fit = fit_node_transforms(decoded->positions, *binding, *target, prev, fo);
      chain_ms.push_back(cpu_ms() - t0);
      if (!fit.ok()) return 1;
      prev = fit->transforms;
      for (int oi = 0; oi < 3; ++oi) {
        if (d == offsets[oi]) {
          err_id[oi].push_back(fit->initial_mean_error * 1e3);
          err_idfit[oi].push_back(fit->mean_error * 1e3);
        }
      }
    }
    for (int oi = 0; oi < 3; ++oi) {
      auto frame = capture->frame(FrameIndex(k + offsets[oi]));
      if (!frame.ok()) return 1;
      auto fgraph = analyze_mesh(frame->mesh);
      if (!fgraph.ok()) return 1;
      const SimResult sim = compare_reeb_graphs(*graph, *fgraph);
      t0 = cpu_ms();
      auto target = SurfaceTarget::build(frame->mesh);
      target_ms.push_back(cpu_ms() - t0);
      if (!target.ok()) return 1;
      t0 = cpu_ms();
      const std::vector<RigidTransform> init = initial_transforms(*graph, *fgraph, sim.pairs);
      init_ms.push_back(cpu_ms() - t0);
      FitOptions fo;
      fo.rest_normals = normals;
      fo.adjacency = adj;
      t0 = cpu_ms();
      auto fit = fit_node_transforms(decoded->positions, *binding, *target, init, fo);
      fit_ms.push_back(cpu_ms() - t0);
      if (!fit.ok()) {
        std::fprintf(stderr, "bench_fitting: %s\n", fit.status().to_string().c_str());
        return 1;
      }
      err_init[oi].push_back(fit->initial_mean_error * 1e3);
      err_fit[oi].push_back(fit->mean_error * 1e3);
      rms_fit[oi].push_back(fit->rms_error * 1e3);
      max_fit[oi].push_back(fit->max_error * 1e3);
      // The residual layer's query: every skinned vertex along its normal.
      const std::vector<Vec3f> skinned =
          skin_as_decoded(decoded->positions, *binding, fit->transforms);
      t0 = cpu_ms();
      std::size_t hits = 0;
      for (std::size_t v = 0; v < skinned.size(); ++v) {
        if (target->along(skinned[v], normals[v], 0.03f)) ++hits;
      }
      along_ms.push_back(cpu_ms() - t0);
      along_hits.push_back(double(hits) / double(skinned.size()));
    }
  }
  std::printf("bench_fitting: %zu keyframes, mean %zu vertices, %zu bones\n", keys.size(),
              vertices / keys.size(), bones / keys.size());
  std::printf("  build_skin_binding      %8.2f ms\n", median(bind_ms));
  std::printf("  SurfaceTarget::build    %8.2f ms\n", median(target_ms));
  std::printf("  initial_transforms      %8.3f ms\n", median(init_ms));
  std::printf("  fit_node_transforms     %8.2f ms  (target + fit %.2f ms)\n", median(fit_ms),
              median(target_ms) + median(fit_ms));
  std::printf("  fit, tracked frames     %8.2f ms\n", median(chain_ms));
  std::printf("  along, every vertex     %8.2f ms  (%.1f %% found within 3 cm)\n", median(along_ms),
              100 * median(along_hits));
  for (int oi = 0; oi < 3; ++oi) {
    std::printf(
        "  +%2u frames: mean error initial %.2f mm -> fitted median %.2f / p90 %.2f / max %.2f "
        "mm; rms %.2f, max distance %.1f mm (medians)\n",
        offsets[oi], median(err_init[oi]), median(err_fit[oi]), quantile(err_fit[oi], 0.9),
        quantile(err_fit[oi], 1.0), median(rms_fit[oi]), median(max_fit[oi]));
    std::printf(
        "             tracked from the previous frame: start %.2f mm -> fitted median %.2f / "
        "max %.2f mm\n",
        median(err_id[oi]), median(err_idfit[oi]), quantile(err_idfit[oi], 1.0));
  }
  return 0;
}
