// The fit on sample-capture frames (t3dv/internal/synth.h, 10k triangles), through the real Draco
// round trip: two frames of one hold, and two near but different poses of a cyclic action.
#include <gtest/gtest.h>

#include <cstdio>

#include "t3dv/internal/fitting.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"

namespace t3dv {
namespace {

const SynthCapture& capture() {
  static const SynthCapture c = [] {
    SynthOptions o;
    o.triangles = 10000;
    return SynthCapture::create(o).value();
  }();
  return c;
}

struct Keyframe {
  Mesh source;
  ReebGraph graph;
  Mesh decoded;
  SkinBinding binding;
  BoneAdjacency adjacency;
  std::vector<Vec3f> normals;
};

Keyframe keyframe(std::uint32_t f) {
  Keyframe k;
  k.source = capture().frame(FrameIndex(f)).value().mesh;
  k.graph = analyze_mesh(k.source).value();
  // 12-bit positions and UVs: the settings the thresholds below were measured with.
  k.decoded = decode_keyframe_mesh(encode_keyframe_mesh(k.source, {12, 12, 7}).value()).value();
  k.binding = build_skin_binding(k.decoded.positions, k.source, k.graph).value();
  k.adjacency = bone_adjacency(k.graph);
  k.normals = vertex_normals(k.decoded);
  return k;
}

struct Result2 {
  FrameFit from_sim, from_identity;
};

Result2 fit(const Keyframe& k, std::uint32_t f) {
  const Mesh frame = capture().frame(FrameIndex(f)).value().mesh;
  const ReebGraph g = analyze_mesh(frame).value();
  const SurfaceTarget target = SurfaceTarget::build(frame).value();
  FitOptions o;
  o.rest_normals = k.normals;
  o.adjacency = k.adjacency;
  o.error_vertices = 0;
  const std::vector<RigidTransform> init =
      initial_transforms(k.graph, g, compare_reeb_graphs(k.graph, g).pairs);
  Result2 r;
  r.from_sim = fit_node_transforms(k.decoded.positions, k.binding, target, init, o).value();
  const std::vector<RigidTransform> identity(k.binding.bone_count());
  r.from_identity =
      fit_node_transforms(k.decoded.positions, k.binding, target, identity, o).value();
  return r;
}

const SynthSegment& segment(bool hold, const std::string& action = "") {
  for (const SynthSegment& s : capture().segments()) {
    if (s.hold == hold && s.last >= s.first + 30 && (action.empty() || s.action == action)) {
      return s;
    }
  }
  ADD_FAILURE() << "no segment";
  return capture().segments().front();
}

void report(const char* what, const Result2& r) {
  std::printf("%s: SIM start %.2f -> %.2f mm (max %.1f mm); identity start %.2f -> %.2f mm\n", what,
              r.from_sim.initial_mean_error * 1e3, r.from_sim.mean_error * 1e3,
              r.from_sim.max_error * 1e3, r.from_identity.initial_mean_error * 1e3,
              r.from_identity.mean_error * 1e3);
}

TEST(SampleFit, TwoFramesOfAHold) {
  const SynthSegment& s = segment(true);
  const Keyframe k = keyframe(s.first + 12);
  ASSERT_TRUE(validate_skin_binding(k.binding, k.decoded.vertex_count()).ok());
  const Result2 r = fit(k, s.first + 20);
  report(s.action.c_str(), r);
  for (const FrameFit* f : {&r.from_sim, &r.from_identity}) {
    EXPECT_LE(f->mean_error, f->initial_mean_error);
    // Measured 2.5 mm: at 10k triangles (≈2 cm edges) two meshings of one pose differ by
    // about that much (the default 30k-triangle frames: ≈1 mm, bench_fitting).
    EXPECT_LT(f->mean_error, 0.0032);
  }
}

TEST(SampleFit, NearDifferentPoses) {
  const SynthSegment& s = segment(false, "walk");
  const std::uint32_t key = (s.first + s.last) / 2;
  const Keyframe k = keyframe(key);
  // Measured (10k triangles): +2 frames 3.3 / 3.4 mm from the SIM / identity start; +5 frames
  // (0.2 s of walking, legs swing ~10 cm) 22 / 9…12 mm — the SIM start is weak there.
  for (std::uint32_t d : {2u, 5u}) {
    const Result2 r = fit(k, key + d);
    report(("walk +" + std::to_string(d)).c_str(), r);
    EXPECT_LE(r.from_sim.mean_error, r.from_sim.initial_mean_error);
    EXPECT_LE(r.from_identity.mean_error, r.from_identity.initial_mean_error);
    EXPECT_LT(r.from_identity.mean_error, d == 2 ? 0.0045 : 0.015);
    EXPECT_LT(r.from_sim.mean_error, d == 2 ? 0.0045 : 0.035);
    EXPECT_LT(r.from_identity.mean_error, 0.5 * r.from_identity.initial_mean_error);
  }
}

}  // namespace
}  // namespace t3dv
