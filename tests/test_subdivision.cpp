// The level-1 subdivision of the residual layer (spec/reconstruction.md §4.1): output topology
// invariants (vertex and triangle counts, closed surfaces stay closed with the same genus, seams
// stay shut), the normative arithmetic and numbering, and the RESD midpoint block's round trip
// and rejections.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "shapes.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/subdivision.h"

namespace t3dv {
namespace {

using test::make_box;
using test::make_sphere;
using test::make_torus;

std::size_t edge_count(const Mesh& m) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> e;
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      e.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  return e.size();
}

Mesh subdivided(const Mesh& m, const SubdivisionTopology& st, std::span<const std::int32_t> r,
                float step) {
  std::vector<Vec3f> normals(m.positions.size());
  weld_normals(m.positions, m.triangles,
               std::span<const std::uint32_t>(st.weld).first(m.positions.size()), normals);
  Mesh out;
  out.positions.resize(st.vertex_count());
  subdivide_positions(st, m.positions, normals, r, step, out.positions);
  out.triangles = st.triangles;
  return out;
}

bool same_bits(const Vec3f& a, const Vec3f& b) {
  return std::memcmp(a.data(), b.data(), 12) == 0;
}

TEST(Subdivision, ClosedSurfacesStayClosedWithTheirGenus) {
  for (const Mesh& m : {make_sphere(8, 12, 1.0f), make_torus(12, 8, 1.0f, 0.3f),
                        make_box(Vec3f(0, 0, 0), Vec3f(1, 2, 3))}) {
    const auto weld = weld_classes(m.positions);
    const SubdivisionTopology st = subdivision_topology(m.triangles, weld);
    // No seams in these meshes: one new vertex and one midpoint per edge.
    EXPECT_EQ(st.edges.size(), edge_count(m));
    EXPECT_EQ(st.midpoint_count(), edge_count(m));
    EXPECT_EQ(st.vertex_count(), m.positions.size() + edge_count(m));
    ASSERT_EQ(st.triangles.size(), 4 * m.triangles.size());
    for (const Triangle& t : st.triangles)
      for (std::uint32_t v : t) EXPECT_LT(v, st.vertex_count());
    std::vector<std::int32_t> r(st.midpoint_count(), 0);
    const Mesh s = subdivided(m, st, r, 1e-3f);
    const MeshTopology before = analyse_topology(m), after = analyse_topology(s);
    ASSERT_EQ(after.components.size(), before.components.size());
    EXPECT_TRUE(after.closed_manifold());
    EXPECT_EQ(after.total_genus(), before.total_genus());
  }
}

TEST(Subdivision, AFanAroundOneVertexIsNumberedInLinearishTime) {
  // A hostile keyframe: 300,000 triangles (0, i, i+1) around vertex 0, every spoke in vertex
  // 0's bucket. A linear scan per lookup would take ~10^11 steps (the test would time out).
  constexpr std::uint32_t kTriangles = 300000;
  std::vector<Triangle> tris;
  for (std::uint32_t i = 1; i <= kTriangles; ++i) tris.push_back({0, i, i + 1});
  std::vector<std::uint32_t> weld(kTriangles + 2);
  for (std::uint32_t v = 0; v < weld.size(); ++v) weld[v] = v;
  const SubdivisionTopology st = subdivision_topology(tris, weld);
  // Spokes (0, i) for i = 1..T+1 and rim edges (i, i+1): 2T + 1 edges in first appearance.
  ASSERT_EQ(st.edges.size(), 2u * kTriangles + 1);
  EXPECT_EQ(st.midpoint_count(), 2u * kTriangles + 1);
  EXPECT_EQ(st.edges[0], (std::array<std::uint32_t, 2>{0, 1}));
  EXPECT_EQ(st.edges[1], (std::array<std::uint32_t, 2>{1, 2}));
  EXPECT_EQ(st.edges[2], (std::array<std::uint32_t, 2>{0, 2}));
  EXPECT_EQ(st.edges[3], (std::array<std::uint32_t, 2>{2, 3}));  // (0,2) is not new again
  // Triangle 1 = (0, 2, 3): edges (0,2) → 2, (2,3) → 3, (3,0) → 4; its first child (a, ab, ca).
  const auto n = std::uint32_t(weld.size());
  EXPECT_EQ(st.triangles[4], (Triangle{0, n + 2, n + 4}));
}

TEST(Subdivision, NumberingAndChildOrderAreTheSpecs) {
  // Two triangles sharing edge (1, 2).
  const std::vector<Triangle> tris = {{0, 1, 2}, {2, 1, 3}};
  const std::vector<std::uint32_t> weld = {0, 1, 2, 3};
  const SubdivisionTopology st = subdivision_topology(tris, weld);
  ASSERT_EQ(st.edges.size(), 5u);
  // First appearance: (0,1) → 4, (1,2) → 5, (2,0) → 6, then (1,3) → 7, (3,2) → 8.
  EXPECT_EQ(st.edges[0], (std::array<std::uint32_t, 2>{0, 1}));
  EXPECT_EQ(st.edges[1], (std::array<std::uint32_t, 2>{1, 2}));
  EXPECT_EQ(st.edges[2], (std::array<std::uint32_t, 2>{0, 2}));
  EXPECT_EQ(st.edges[3], (std::array<std::uint32_t, 2>{1, 3}));
  EXPECT_EQ(st.edges[4], (std::array<std::uint32_t, 2>{2, 3}));
  ASSERT_EQ(st.triangles.size(), 8u);
  EXPECT_EQ(st.triangles[0], (Triangle{0, 4, 6}));
  EXPECT_EQ(st.triangles[1], (Triangle{4, 1, 5}));
  EXPECT_EQ(st.triangles[2], (Triangle{6, 5, 2}));
  EXPECT_EQ(st.triangles[3], (Triangle{4, 5, 6}));
  // Second triangle (2, 1, 3): edges (2,1) = 5, (1,3) = 7, (3,2) = 8.
  EXPECT_EQ(st.triangles[4], (Triangle{2, 5, 8}));
  EXPECT_EQ(st.triangles[5], (Triangle{5, 1, 7}));
  EXPECT_EQ(st.triangles[6], (Triangle{8, 7, 3}));
  EXPECT_EQ(st.triangles[7], (Triangle{5, 7, 8}));
}

TEST(Subdivision, MidpointArithmetic) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Triangle> tris = {{0, 1, 2}};
  const SubdivisionTopology st = subdivision_topology(tris, weld_classes(p));
  const std::vector<Vec3f> n = {{0, 0, 1}, {0, 0, 1}, {0, 0, 0}};
  const std::vector<std::int32_t> r = {3, -2, 5};
  std::vector<Vec3f> out(st.vertex_count());
  subdivide_positions(st, p, n, r, 0.25f, out);
  for (int v = 0; v < 3; ++v) EXPECT_TRUE(same_bits(out[v], p[v]));
  // (0,1): midpoint (0.5, 0, 0), direction normalize((0,0,2)) = (0,0,1), d = 0.75.
  EXPECT_TRUE(same_bits(out[3], Vec3f(0.5f, 0, 0.75f)));
  // (1,2): direction normalize((0,0,1)) = (0,0,1), d = -0.5.
  EXPECT_TRUE(same_bits(out[4], Vec3f(0.5f, 0.5f, -0.5f)));
  // (2,0): (0,0,1) + (0,0,0) → (0,0,1), d = 1.25.
  EXPECT_TRUE(same_bits(out[5], Vec3f(0, 0.5f, 1.25f)));
  // Zero normals: no displacement.
  const std::vector<Vec3f> zero(3, Vec3f::Zero());
  subdivide_positions(st, p, zero, r, 0.25f, out);
  EXPECT_TRUE(same_bits(out[3], Vec3f(0.5f, 0, 0)));
}

TEST(Subdivision, SeamCopiesShareOneMidpointAndKeepTheirUvs) {
  // A quad split along (1, 2), where vertices 1 and 2 are duplicated (a UV seam): 4 and 5 have
  // the rest positions of 1 and 2.
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Triangle> tris = {{0, 1, 2}, {5, 4, 3}};
  const auto weld = weld_classes(p);
  ASSERT_EQ(weld[4], 1u);
  ASSERT_EQ(weld[5], 2u);
  const SubdivisionTopology st = subdivision_topology(tris, weld);
  EXPECT_EQ(st.edges.size(), 6u);                   // (1,2) and (5,4) are different edges...
  EXPECT_EQ(st.midpoint_count(), 5u);               // ...with one midpoint
  EXPECT_EQ(st.midpoint_of[1], st.midpoint_of[3]);  // new vertices 7 (1,2) and 9 (5,4)
  EXPECT_EQ(st.weld[9], 7u);
  const std::vector<Vec3f> n(6, Vec3f(0, 0, 1));
  std::vector<std::int32_t> r(5, 0);
  r[st.midpoint_of[1]] = 4;
  std::vector<Vec3f> out(st.vertex_count());
  subdivide_positions(st, p, n, r, 0.5f, out);
  EXPECT_TRUE(same_bits(out[7], out[9]));
  EXPECT_TRUE(same_bits(out[7], Vec3f(0.5f, 0.5f, 2.0f)));
  const std::vector<Vec2f> uv = {{0, 0}, {0.5f, 0},      {0, 0.5f},
                                 {1, 1}, {0.75f, 0.25f}, {0.25f, 0.75f}};
  std::vector<Vec2f> ouv;
  subdivide_uvs(st, uv, ouv);
  ASSERT_EQ(ouv.size(), st.vertex_count());
  EXPECT_EQ(ouv[7], Vec2f(0.25f, 0.25f));
  EXPECT_EQ(ouv[9], Vec2f(0.5f, 0.5f));
}

TEST(Subdivision, RecordRoundTripAndRejections) {
  ResidualRecord r;
  r.kind = format::kResidualPredicted;
  r.base = FrameIndex(3);
  r.step = 2.5e-4f;
  r.values = {1, -2, 3, 0};
  r.subdivision = 1;
  r.midpoint_step = 5e-4f;
  r.midpoints = {0, 1, -1, 7, -32767, 32767};
  auto bytes = encode_residual_record(r);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ((*bytes)[1], 1);
  auto back = parse_residual_record(*bytes, 4, 6);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->subdivision, 1);
  EXPECT_EQ(back->values, r.values);
  EXPECT_EQ(back->midpoints, r.midpoints);
  EXPECT_EQ(back->midpoint_step, r.midpoint_step);
  EXPECT_EQ(back->base, r.base);
  // A caller that allows no subdivision (max_midpoints 0): byte 1 must be 0.
  EXPECT_EQ(parse_residual_record(*bytes, 4, 0).status().code(), StatusCode::kParseError);
  // More midpoints than the keyframe can have.
  EXPECT_EQ(parse_residual_record(*bytes, 4, 5).status().code(), StatusCode::kCorrupt);
  // Truncated, and with trailing bytes.
  std::vector<std::uint8_t> cut(bytes->begin(), bytes->end() - 1);
  EXPECT_FALSE(parse_residual_record(cut, 4, 6).ok());
  std::vector<std::uint8_t> longer = *bytes;
  longer.push_back(0);
  EXPECT_FALSE(parse_residual_record(longer, 4, 6).ok());
  // Level 2 is not defined.
  std::vector<std::uint8_t> level2 = *bytes;
  level2[1] = 2;
  EXPECT_EQ(parse_residual_record(level2, 4, 6).status().code(), StatusCode::kParseError);
  // Without subdivision the layout is 0.1's, byte for byte.
  ResidualRecord plain = r;
  plain.subdivision = 0;
  plain.midpoints.clear();
  auto pb = encode_residual_record(plain);
  ASSERT_TRUE(pb.ok());
  EXPECT_EQ((*pb)[1], 0);
  EXPECT_TRUE(parse_residual_record(*pb, 4, 0).ok());
  EXPECT_TRUE(parse_residual_record(*pb, 4, 6).ok());
  // A bad midpoint step is refused by the writer.
  r.midpoint_step = 0;
  EXPECT_FALSE(encode_residual_record(r).ok());
}

}  // namespace
}  // namespace t3dv
