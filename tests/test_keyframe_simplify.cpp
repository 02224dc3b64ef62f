// Keyframe simplification (internal encoder header): fewer vertices, the surface within its
// bound, UVs, seams and borders kept.
#include "keyframe_simplify.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <utility>

#include "t3dv/internal/fitting.h"
#include "t3dv/internal/synth.h"

namespace t3dv::encoder_detail {
namespace {

/// A 10k-triangle sample body with its texture atlas (one submesh, UV seams).
const Mesh& body() {
  static const Mesh m = [] {
    SynthOptions o;
    o.triangles = 10000;
    const SynthCapture c = SynthCapture::create(o).value();
    return c.frame(FrameIndex(7)).value().mesh;
  }();
  return m;
}

/// The edges used by exactly one triangle (an open border), as position pairs.
std::set<std::pair<std::uint32_t, std::uint32_t>> border_edges(const Mesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (const auto& [e, n] : uses)
    if (n == 1) out.insert(e);
  return out;
}

double max_distance_to(const Mesh& from, const Mesh& to) {
  const SurfaceTarget target = SurfaceTarget::build(to).value();
  double worst = 0;
  for (const Vec3f& p : from.positions) worst = std::max(worst, double(target.closest(p).distance));
  return worst;
}

TEST(KeyframeSimplify, ZeroBoundKeepsTheMesh) {
  const Mesh s = simplify_keyframe_mesh(body(), 0.0);
  EXPECT_EQ(s.positions, body().positions);
  EXPECT_EQ(s.triangles, body().triangles);
  EXPECT_EQ(s.uv_triangles, body().uv_triangles);
}

TEST(KeyframeSimplify, FewerVerticesWithinTheBoundBothWays) {
  const Mesh& m = body();
  for (double bound : {0.0005, 0.001, 0.002}) {
    SCOPED_TRACE(bound);
    const Mesh s = simplify_keyframe_mesh(m, bound);
    ASSERT_TRUE(validate_mesh(s, "simplified").ok());
    EXPECT_LT(s.vertex_count(), m.vertex_count());
    // meshoptimizer's error is a quadric estimate, not a Hausdorff distance: allow it twice.
    EXPECT_LE(max_distance_to(m, s), 2 * bound);
    EXPECT_LE(max_distance_to(s, m), 2 * bound);
  }
  // A looser bound never keeps more.
  EXPECT_LE(simplify_keyframe_mesh(m, 0.002).vertex_count(),
            simplify_keyframe_mesh(m, 0.001).vertex_count());
}

TEST(KeyframeSimplify, KeptCornersKeepTheirPositionAndUv) {
  const Mesh& m = body();
  ASSERT_TRUE(m.has_uvs());
  std::set<std::pair<std::array<float, 3>, std::array<float, 2>>> corners;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3f& p = m.positions[m.triangles[t][k]];
      const Vec2f& uv = m.uvs[m.uv_triangles[t][k]];
      corners.insert({{p.x(), p.y(), p.z()}, {uv.x(), uv.y()}});
    }
  const Mesh s = simplify_keyframe_mesh(m, 0.001);
  ASSERT_EQ(s.uv_triangles.size(), s.triangles.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3f& p = s.positions[s.triangles[t][k]];
      const Vec2f& uv = s.uvs[s.uv_triangles[t][k]];
      ASSERT_TRUE(corners.count({{p.x(), p.y(), p.z()}, {uv.x(), uv.y()}}))
          << "triangle " << t << " corner " << k << ": a pair the mesh did not have";
    }
}

TEST(KeyframeSimplify, OpenBordersStayInPlace) {
  // Half the body: every border edge's endpoints survive (a hole or a submesh's edge must not
  // move or it opens a crack).
  Mesh m = body();
  Mesh half;
  half.materials = m.materials;
  half.positions = m.positions;
  half.uvs = m.uvs;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Triangle& tri = m.triangles[t];
    if (m.positions[tri[0]].x() + m.positions[tri[1]].x() + m.positions[tri[2]].x() < 0) continue;
    half.triangles.push_back(tri);
    half.uv_triangles.push_back(m.uv_triangles[t]);
  }
  half.submeshes.push_back({0, std::uint32_t(half.triangles.size()), m.submeshes[0].material});
  std::set<std::array<float, 3>> border_points;
  for (const auto& [a, b] : border_edges(half))
    for (std::uint32_t v : {a, b})
      border_points.insert({half.positions[v].x(), half.positions[v].y(), half.positions[v].z()});
  ASSERT_FALSE(border_points.empty());
  const Mesh s = simplify_keyframe_mesh(half, 0.002);
  std::set<std::array<float, 3>> kept;
  for (const Vec3f& p : s.positions) kept.insert({p.x(), p.y(), p.z()});
  for (const auto& p : border_points) EXPECT_TRUE(kept.count(p));
  EXPECT_LT(s.vertex_count(), half.vertex_count());
}

}  // namespace
}  // namespace t3dv::encoder_detail
