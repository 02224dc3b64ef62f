// build_skin_binding and bone_adjacency on an elongated shape (with a Draco-like permutation,
// seam copies and quantisation of its vertices) and with an island.
#include <gtest/gtest.h>

#include <cmath>

#include "fitting_shapes.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {
namespace {

struct Limb {
  Mesh mesh = test::make_limb();
  ReebGraph graph = analyze_mesh(mesh).value();
  test::FakeDecoded decoded = test::fake_decode(mesh);
};

const Limb& limb() {
  static const Limb l;
  return l;
}

/// The weights of vertex v as a dense vector over the bones (fractions of 1).
std::vector<double> dense(const SkinBinding& s, std::size_t v) {
  std::vector<double> w(s.bone_count(), 0);
  for (int k = 0; k < kMaxBonesPerVertex; ++k) {
    w[s.bones[v][std::size_t(k)]] += double(s.weights[v][std::size_t(k)]) / kSkinWeightSum;
  }
  return w;
}

double l1(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += std::fabs(a[i] - b[i]);
  return d;
}

TEST(SkinBinding, BonesArePivotedOnTheFinestNodes) {
  const Limb& l = limb();
  auto s = build_skin_binding(l.decoded.positions, l.mesh, l.graph);
  ASSERT_TRUE(s.ok()) << s.status().to_string();
  const int R = l.graph.levels;
  ASSERT_EQ(s->bone_count(), l.graph.node_count(R));
  ASSERT_GT(s->bone_count(), 8u);
  for (std::uint32_t b = 0; b < s->bone_count(); ++b) {
    EXPECT_EQ(s->bone_pivots[b], l.graph.node(bone_node(l.graph, b)).centroid);
  }
  EXPECT_TRUE(validate_skin_binding(*s, l.decoded.positions.size()).ok());
}

TEST(SkinBinding, WeightsAreQuantisedSortedAndSumExactly) {
  const Limb& l = limb();
  const SkinBinding s = build_skin_binding(l.decoded.positions, l.mesh, l.graph).value();
  std::size_t blended = 0;
  for (std::size_t v = 0; v < s.vertex_count(); ++v) {
    std::uint32_t sum = 0;
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      const std::uint16_t w = s.weights[v][std::size_t(k)];
      sum += w;
      if (k > 0) {
        EXPECT_EQ(w % 512, 0u) << v;  // only the largest takes the remainder
        EXPECT_LE(w, s.weights[v][std::size_t(k - 1)]) << v;
        if (w == 0) {
          EXPECT_EQ(s.bones[v][std::size_t(k)], s.bones[v][0]);
        }
      }
    }
    EXPECT_EQ(sum, kSkinWeightSum) << v;
    EXPECT_GE(s.weights[v][0], kSkinWeightSum / 2 - 3 * 512) << v;
    if (s.weights[v][1] > 0) ++blended;
  }
  // About half of the vertices lie within half an interval of a shared boundary.
  EXPECT_GT(blended, s.vertex_count() / 4);
  EXPECT_LT(blended, s.vertex_count() * 7 / 8);
}

TEST(SkinBinding, WeightFieldIsContinuousAcrossIntervalBoundaries) {
  const Limb& l = limb();
  const SkinBinding smooth = build_skin_binding(l.decoded.positions, l.mesh, l.graph).value();
  SkinBuildOptions hard_options;
  hard_options.blend_band = 0;
  const SkinBinding hard =
      build_skin_binding(l.decoded.positions, l.mesh, l.graph, hard_options).value();
  // Decoded vertex of each source vertex (its first copy).
  std::vector<std::size_t> first(l.mesh.vertex_count(), SIZE_MAX);
  for (std::size_t i = 0; i < l.decoded.origin.size(); ++i) {
    if (first[l.decoded.origin[i]] == SIZE_MAX) first[l.decoded.origin[i]] = i;
  }
  double worst_smooth = 0, worst_hard = 0, ratio = 0;
  int boundary_edges = 0;
  for (const Triangle& t : l.mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      if (l.graph.vertex_node[a] == l.graph.vertex_node[b]) continue;
      ++boundary_edges;
      const double dl = l1(dense(smooth, first[a]), dense(smooth, first[b]));
      // The blend is linear in μ with slope 1/2 per half interval on both sides of the
      // boundary: an edge spanning Δμ changes two weights by at most Δμ / (h/2) · 1/2 each.
      const double dmu = std::fabs(double(l.graph.vertex_mu[a]) - double(l.graph.vertex_mu[b]));
      const double h = 1.0 / double(1u << l.graph.levels);
      // (+0.1: the 1/64 steps.) Where a node meets several neighbours across one boundary (a
      // junction, three bones in a slot) the spatial share adds its own variation: checked
      // separately, looser.
      const bool junction = smooth.weights[first[a]][2] > 0 || smooth.weights[first[b]][2] > 0;
      EXPECT_LE(dl, 1.05 * dmu / (0.5 * h) + (junction ? 0.6 : 0.1)) << a << "-" << b;
      ratio = std::max(ratio, dl / std::max(dmu / (0.5 * h), 1e-9));
      worst_smooth = std::max(worst_smooth, dl);
      worst_hard = std::max(worst_hard, l1(dense(hard, first[a]), dense(hard, first[b])));
    }
  }
  ASSERT_GT(boundary_edges, 100);
  EXPECT_EQ(worst_hard, 2.0);  // a hard segmentation jumps from one bone to the other
  std::printf("max L1 weight change across a boundary edge: %.3f (hard: %.1f), %.2f of the slope\n",
              worst_smooth, worst_hard, ratio);
}

TEST(SkinBinding, SeamCopiesGetIdenticalWeights) {
  const Limb& l = limb();
  const SkinBinding s = build_skin_binding(l.decoded.positions, l.mesh, l.graph).value();
  std::vector<std::size_t> first(l.mesh.vertex_count(), SIZE_MAX);
  int copies = 0;
  for (std::size_t i = 0; i < l.decoded.origin.size(); ++i) {
    std::size_t& f = first[l.decoded.origin[i]];
    if (f == SIZE_MAX) {
      f = i;
      continue;
    }
    ++copies;
    EXPECT_EQ(s.bones[i], s.bones[f]);
    EXPECT_EQ(s.weights[i], s.weights[f]);
  }
  EXPECT_GT(copies, 50);
}

TEST(SkinBinding, IslandsBindWholeToTheNearestNode) {
  Mesh mesh = test::make_limb();
  // A small ball beside the upper end: an island (area well below 0.5 % of the limb's).
  test::append_mesh(mesh, test::make_sphere(6, 8, 0.01f, Vec3f(0.15f, 0.45f, 0)));
  const ReebGraph graph = analyze_mesh(mesh).value();
  ASSERT_EQ(graph.island_count, 1u);
  const test::FakeDecoded d = test::fake_decode(mesh);
  const SkinBinding s = build_skin_binding(d.positions, mesh, graph).value();
  // The node whose centroid is nearest to the ball's centre.
  std::uint32_t nearest = 0;
  float best = INFINITY;
  for (std::uint32_t b = 0; b < s.bone_count(); ++b) {
    const float dist = (s.bone_pivots[b] - Vec3f(0.15f, 0.45f, 0)).norm();
    if (dist < best) {
      best = dist;
      nearest = b;
    }
  }
  int island = 0;
  for (std::size_t i = 0; i < d.origin.size(); ++i) {
    if (graph.vertex_node[d.origin[i]].valid()) continue;
    ++island;
    EXPECT_EQ(s.bones[i][0], nearest);
    EXPECT_EQ(s.weights[i][0], kSkinWeightSum);
  }
  EXPECT_GT(island, 20);
}

TEST(SkinBinding, AdjacencyFollowsTheFinestEdges) {
  const Limb& l = limb();
  const BoneAdjacency adj = bone_adjacency(l.graph);
  const int R = l.graph.levels;
  ASSERT_EQ(adj.size(), l.graph.node_count(R));
  std::size_t links = 0;
  for (std::size_t b = 0; b < adj.size(); ++b) {
    EXPECT_TRUE(std::is_sorted(adj[b].begin(), adj[b].end()));
    for (std::uint16_t n : adj[b]) {
      EXPECT_NE(n, b);
      const auto& back = adj[n];
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), std::uint16_t(b)));
      ++links;
    }
  }
  EXPECT_EQ(links, 2 * (l.graph.edge_level_offset[std::size_t(R) + 1] -
                        l.graph.edge_level_offset[std::size_t(R)]));
}

TEST(SkinBinding, Deterministic) {
  const Limb& l = limb();
  const SkinBinding a = build_skin_binding(l.decoded.positions, l.mesh, l.graph).value();
  const SkinBinding b = build_skin_binding(l.decoded.positions, l.mesh, l.graph).value();
  EXPECT_EQ(a.bones, b.bones);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.bone_pivots, b.bone_pivots);
}

TEST(SkinBinding, BadInputIsAnError) {
  const Limb& l = limb();
  EXPECT_EQ(build_skin_binding({}, l.mesh, l.graph).status().code(), StatusCode::kInvalidArgument);
  std::vector<Vec3f> nan = l.decoded.positions;
  nan[10].x() = std::nanf("");
  EXPECT_EQ(build_skin_binding(nan, l.mesh, l.graph).status().code(), StatusCode::kInvalidArgument);
  Mesh other = test::make_sphere(8, 8, 1.0f);
  EXPECT_EQ(build_skin_binding(l.decoded.positions, other, l.graph).status().code(),
            StatusCode::kInvalidArgument);
  SkinBuildOptions few;
  few.max_bones = 4;
  EXPECT_EQ(build_skin_binding(l.decoded.positions, l.mesh, l.graph, few).status().code(),
            StatusCode::kLimitExceeded);
  SkinBuildOptions bad;
  bad.blend_band = 0.7f;
  EXPECT_EQ(build_skin_binding(l.decoded.positions, l.mesh, l.graph, bad).status().code(),
            StatusCode::kInvalidArgument);
  ReebGraph broken = l.graph;
  broken.level_offset.back() += 5;
  EXPECT_EQ(build_skin_binding(l.decoded.positions, l.mesh, broken).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace t3dv
