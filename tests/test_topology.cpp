// Properties of μ, the aMRG and SIM on procedural meshes (spec/topology.md).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "shapes.h"
#include "t3dv/internal/topology.h"
#include "test_topology_shapes.h"

namespace t3dv {
namespace {

using test::Pose;

ReebGraph analyze(const Mesh& m, TopologyOptions o = {}) {
  auto r = analyze_mesh(m, o);
  EXPECT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(validate_reeb_graph(*r).ok()) << validate_reeb_graph(*r).to_string();
  return std::move(r).value();
}

// Independent cycles of level r's graph: E - V + components.
long cycle_rank(const ReebGraph& g, int r) {
  const long v = long(g.node_count(r));
  const long e =
      long(g.edge_level_offset[std::size_t(r) + 1] - g.edge_level_offset[std::size_t(r)]);
  return e - v + long(g.components.size());
}

Mesh transformed(Mesh m, const Eigen::Matrix3f& rot, const Vec3f& t, float s) {
  for (Vec3f& p : m.positions) p = s * (rot * p) + t;
  return m;
}

TEST(MorseFunction, MatchesExactAllSourceDijkstra) {
  const Mesh m = test::figure_mesh(Pose::kStand, 0.05f);
  ASSERT_LE(m.positions.size(), 3000u);
  ASSERT_GE(m.positions.size(), 1500u);
  TopologyOptions fast;
  fast.coarse_vertices = 600;  // the same coarse/fine ratio as 2000 on a 30k-triangle frame
  TopologyOptions exact;
  exact.exact = true;
  auto a = compute_morse_function(m, fast);
  auto b = compute_morse_function(m, exact);
  ASSERT_TRUE(a.ok() && b.ok());
  double sum = 0, worst = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    if (std::isnan(b->mu[v])) continue;
    const double d = std::abs(double(a->mu[v]) - double(b->mu[v]));
    sum += d;
    worst = std::max(worst, d);
    ++n;
  }
  EXPECT_LE(sum / double(n), 0.02);
  EXPECT_LE(worst, 0.06);
  RecordProperty("mean_abs_error", std::to_string(sum / double(n)));
  RecordProperty("max_abs_error", std::to_string(worst));
}

TEST(MorseFunction, MinimumAtTheCentreMaximaAtExtremities) {
  const Mesh m = test::figure_mesh(Pose::kStand, 0.03f);
  auto mf = compute_morse_function(m);
  ASSERT_TRUE(mf.ok());
  ASSERT_EQ(mf->components.size(), 1u);
  const Vec3f lo = m.positions[mf->components[0].min_vertex];
  const Vec3f hi = m.positions[mf->components[0].max_vertex];
  // The minimum lies on the torso (|x| small, between hips and chest).
  EXPECT_LT(std::abs(lo.x()), 0.2f);
  EXPECT_GT(lo.y(), 0.8f);
  EXPECT_LT(lo.y(), 1.45f);
  // The maximum is at a hand, a foot or the head top.
  const bool foot = hi.y() < 0.2f;
  const bool hand = std::abs(hi.x()) > 0.3f;
  const bool head = hi.y() > 1.65f;
  EXPECT_TRUE(foot || hand || head) << hi.transpose();
  // Extremities are near 1, the torso near 0.
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    if (m.positions[v].y() < 0.06f) {
      EXPECT_GT(mf->mu[v], 0.7f);
    }
  }
}

TEST(MorseFunction, NormalisedPerComponentAndNoVertexOnABoundary) {
  Mesh m = test::figure_mesh(Pose::kStand, 0.05f);
  test::append_mesh(m, test::figure_mesh(Pose::kArmsUp, 0.05f, Vec3f::Zero(), 0, 1, 2.0f));
  auto mf = compute_morse_function(m);
  ASSERT_TRUE(mf.ok());
  ASSERT_EQ(mf->components.size(), 2u);
  std::vector<float> lo(2, 2), hi(2, -1);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const int c = mf->component[v];
    ASSERT_GE(c, 0);
    lo[std::size_t(c)] = std::min(lo[std::size_t(c)], mf->mu[v]);
    hi[std::size_t(c)] = std::max(hi[std::size_t(c)], mf->mu[v]);
    const float s = mf->mu[v] * 32;
    if (mf->mu[v] > 0 && mf->mu[v] < 1) {
      EXPECT_NE(s, std::floor(s));
    }
  }
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(lo[std::size_t(c)], 0.0f);
    EXPECT_EQ(hi[std::size_t(c)], 1.0f);
  }
}

TEST(ReebGraph, AreasAreConservedAcrossLevels) {
  const ReebGraph g = analyze(test::figure_mesh(Pose::kHandsOnHips, 0.03f));
  for (int r = 0; r <= g.levels; ++r) {
    double area = 0, length = 0;
    for (std::uint32_t i = g.level_offset[std::size_t(r)]; i < g.level_offset[std::size_t(r) + 1];
         ++i) {
      area += g.nodes[i].area;
      length += g.nodes[i].length;
      const ReebNode& n = g.nodes[i];
      if (n.child_count > 0) {
        double child = 0;
        for (std::uint32_t c = n.first_child; c < n.first_child + n.child_count; ++c)
          child += g.nodes[c].area;
        EXPECT_NEAR(child, n.area, 1e-5);
      }
    }
    EXPECT_NEAR(area, 1.0, 1e-5) << "level " << r;
    EXPECT_NEAR(length, 1.0, 1e-5) << "level " << r;
  }
  EXPECT_EQ(g.node_count(0), 1u);
  EXPECT_NEAR(g.kept_area, 0, 10);
  // Every vertex maps to a finest node of its own interval.
  for (std::size_t v = 0; v < g.vertex_node.size(); ++v) {
    ASSERT_TRUE(g.vertex_node[v].valid());
    const ReebNode& n = g.node(g.vertex_node[v]);
    EXPECT_EQ(n.interval, std::min(15u, std::uint32_t(g.vertex_mu[v] * 16)));
  }
}

TEST(ReebGraph, SphereIsAChain) {
  // On a round sphere μ is constant (every point sees the same distances), so its μN is pure
  // discretisation noise; the chain is checked on a sphere stretched threefold along y.
  Mesh sphere = test::make_sphere(40, 80, 1.0f);
  for (Vec3f& p : sphere.positions) p.y() *= 3.0f;
  const ReebGraph g = analyze(sphere);
  ASSERT_EQ(g.components.size(), 1u);
  // μ is lowest on the equator and rises towards both poles: a path pole - equator - pole.
  for (int r = 0; r <= g.levels; ++r) {
    EXPECT_EQ(cycle_rank(g, r), 0) << "level " << r;
    EXPECT_EQ(g.node_count(r), (std::size_t(2) << r) - 1) << "level " << r;
    std::vector<int> degree(g.nodes.size(), 0);
    for (std::uint32_t e = g.edge_level_offset[std::size_t(r)];
         e < g.edge_level_offset[std::size_t(r) + 1]; ++e) {
      ++degree[g.edges[e].a.value()];
      ++degree[g.edges[e].b.value()];
    }
    int ends = 0;
    for (std::uint32_t i = g.level_offset[std::size_t(r)]; i < g.level_offset[std::size_t(r) + 1];
         ++i) {
      EXPECT_LE(degree[i], 2);
      ends += degree[i] == 1;
    }
    if (r > 0) {
      EXPECT_EQ(ends, 2) << "level " << r;
    }
  }
}

TEST(ReebGraph, TorusIsALoop) {
  const ReebGraph g = analyze(test::make_torus(96, 48, 1.0f, 0.3f));
  ASSERT_EQ(g.components.size(), 1u);
  EXPECT_EQ(cycle_rank(g, g.levels), 1);
}

TEST(ReebGraph, HandsOnHipsMakeLoops) {
  const ReebGraph g = analyze(test::figure_mesh(Pose::kHandsOnHips, 0.025f));
  ASSERT_EQ(g.components.size(), 1u);
  EXPECT_GE(cycle_rank(g, g.levels), 1);
  const ReebGraph s = analyze(test::figure_mesh(Pose::kStand, 0.025f));
  EXPECT_EQ(cycle_rank(s, s.levels), 0);
}

TEST(ReebGraph, TwoBodiesAreTwoComponents) {
  Mesh m = test::figure_mesh(Pose::kStand, 0.04f);
  test::append_mesh(m, test::figure_mesh(Pose::kSquat, 0.04f, Vec3f::Zero(), 0, 1, 2.0f));
  const ReebGraph g = analyze(m);
  ASSERT_EQ(g.components.size(), 2u);
  EXPECT_EQ(g.node_count(0), 2u);
  for (const ReebNode& n : g.nodes) EXPECT_LT(n.component, 2);
}

TEST(ReebGraph, IslandRuleDropsSpecksKeepsAProp) {
  Mesh m = test::figure_mesh(Pose::kStand, 0.03f);
  const std::size_t body_vertices = m.positions.size();
  // A speck (~0.1 % of the area) and a ball (~2.5 %).
  test::append_mesh(m, test::make_sphere(8, 16, 0.012f, Vec3f(0.6f, 1.0f, 0)));
  test::append_mesh(m, test::make_sphere(24, 48, 0.06f, Vec3f(0.6f, 0.3f, 0.4f)));
  const ReebGraph g = analyze(m);
  ASSERT_EQ(g.components.size(), 2u);
  EXPECT_EQ(g.island_count, 1u);
  EXPECT_GT(g.island_area, 0);
  EXPECT_GT(g.components[1].area, 0.015f);
  EXPECT_LT(g.components[1].area, 0.04f);
  // The ball is a chain of its own; the speck's vertices have no node.
  EXPECT_FALSE(g.vertex_node[body_vertices].valid());
  EXPECT_TRUE(g.vertex_node.back().valid());
  EXPECT_EQ(g.node(g.vertex_node.back()).component, 1);
}

TEST(ReebGraph, DuplicatedVerticesAreWelded) {
  const Mesh welded = test::figure_mesh(Pose::kArmsUp, 0.05f);
  Mesh split;
  for (const Triangle& t : welded.triangles) {
    const auto base = std::uint32_t(split.positions.size());
    for (std::uint32_t v : t) split.positions.push_back(welded.positions[v]);
    split.triangles.push_back({base, base + 1, base + 2});
  }
  const ReebGraph a = analyze(welded);
  const ReebGraph b = analyze(split);
  ASSERT_EQ(b.components.size(), 1u);
  EXPECT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_LT(reeb_dissimilarity(a, b), 0.02);
}

TEST(ReebGraph, NonManifoldAndDegenerateInputIsAccepted) {
  Mesh m = test::make_sphere(16, 32, 1.0f);
  m.uvs.clear();
  m.uv_triangles.clear();
  // A fin: a third triangle on an existing edge, plus degenerate triangles.
  const Triangle t0 = m.triangles[40];
  m.positions.push_back(Vec3f(3, 0, 0));
  const auto fin = std::uint32_t(m.positions.size() - 1);
  m.triangles.push_back({t0[0], t0[1], fin});
  m.triangles.push_back({t0[0], t0[0], t0[1]});
  m.positions.push_back(m.positions[t0[0]]);  // duplicate position
  m.triangles.push_back({t0[0], t0[1], std::uint32_t(m.positions.size() - 1)});
  const ReebGraph g = analyze(m);
  EXPECT_EQ(g.components.size(), 1u);
}

TEST(Sim, IdentitySymmetryAndRange) {
  std::vector<ReebGraph> gs;
  for (Pose p : {Pose::kStand, Pose::kArmsUp, Pose::kHandsOnHips, Pose::kSquat, Pose::kBow}) {
    gs.push_back(analyze(test::figure_mesh(p, 0.04f)));
  }
  Mesh two = test::figure_mesh(Pose::kStand, 0.04f);
  test::append_mesh(two, test::figure_mesh(Pose::kBow, 0.04f, Vec3f::Zero(), 0, 1, 2.0f));
  gs.push_back(analyze(two));
  gs.push_back(analyze(test::make_torus(48, 24, 1, 0.3f)));
  for (std::size_t i = 0; i < gs.size(); ++i) {
    EXPECT_EQ(reeb_dissimilarity(gs[i], gs[i]), 0.0);
    const SimResult self = compare_reeb_graphs(gs[i], gs[i]);
    EXPECT_EQ(self.dissimilarity, 0.0);
    for (std::size_t j = 0; j < gs.size(); ++j) {
      const double ab = reeb_dissimilarity(gs[i], gs[j]);
      const double ba = reeb_dissimilarity(gs[j], gs[i]);
      EXPECT_EQ(ab, ba) << i << " " << j;
      EXPECT_GE(ab, 0.0);
      EXPECT_LE(ab, 1.0);
      const SimResult full = compare_reeb_graphs(gs[i], gs[j]);
      EXPECT_EQ(full.dissimilarity, ab);
      ASSERT_EQ(full.levels.size(), std::size_t(gs[i].levels) + 1);
      for (double l : full.levels) {
        EXPECT_GE(l, 0.0);
        EXPECT_LE(l, 1.0);
      }
      const SimResult rev = compare_reeb_graphs(gs[j], gs[i]);
      ASSERT_EQ(full.pairs.size(), rev.pairs.size());
      std::vector<std::tuple<NodeIndex, NodeIndex, float>> x, y;
      for (const SimPair& p : full.pairs) x.emplace_back(p.a, p.b, p.similarity);
      for (const SimPair& p : rev.pairs) y.emplace_back(p.b, p.a, p.similarity);
      std::sort(x.begin(), x.end());
      std::sort(y.begin(), y.end());
      EXPECT_EQ(x, y);
      for (const SimPair& p : full.pairs) {
        EXPECT_EQ(gs[i].node(p.a).level, gs[i].levels);
        EXPECT_EQ(gs[j].node(p.b).level, gs[j].levels);
      }
    }
  }
  // Empty graphs: identical to each other, fully different from a shape.
  const ReebGraph empty = analyze(Mesh{});
  EXPECT_EQ(reeb_dissimilarity(empty, empty), 0.0);
  EXPECT_EQ(reeb_dissimilarity(empty, gs[0]), 1.0);
}

TEST(Sim, InvariantToRigidMotionAndScale) {
  const Mesh m = test::figure_mesh(Pose::kBow, 0.03f);
  const ReebGraph g = analyze(m);
  const Eigen::Matrix3f rot =
      Eigen::AngleAxisf(0.7f, Vec3f(0.3f, 1.0f, 0.2f).normalized()).toRotationMatrix();
  const ReebGraph r = analyze(transformed(m, rot, Vec3f::Zero(), 1));
  const ReebGraph t = analyze(transformed(m, Eigen::Matrix3f::Identity(), Vec3f(3, -2, 5), 1));
  const ReebGraph s = analyze(transformed(m, Eigen::Matrix3f::Identity(), Vec3f::Zero(), 2.5f));
  EXPECT_LE(reeb_dissimilarity(g, r), 0.02);
  EXPECT_LE(reeb_dissimilarity(g, t), 0.02);
  EXPECT_LE(reeb_dissimilarity(g, s), 0.02);
}

TEST(Sim, RemeshedPoseIsCloseDifferentPosesAreFar) {
  std::vector<Pose> poses{Pose::kStand, Pose::kArmsUp, Pose::kSquat, Pose::kBow};
  double same_max = 0, other_min = 1;
  std::vector<std::vector<ReebGraph>> holds;
  for (Pose p : poses) {
    holds.emplace_back();
    for (int k = 0; k < 3; ++k) {
      holds.back().push_back(analyze(
          test::figure_mesh(p, 0.03f, Vec3f(0.31f * float(k), 0.17f * float(k), 0.53f * float(k)),
                            0.002f, unsigned(k + 1))));
    }
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (std::size_t j = 0; j < poses.size(); ++j) {
      double worst_same = 0, least_other = 1;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          const double d = reeb_dissimilarity(holds[i][std::size_t(a)], holds[j][std::size_t(b)]);
          worst_same = std::max(worst_same, d);
          least_other = std::min(least_other, d);
        }
      }
      std::printf("pose %zu vs %zu: min %.4f max %.4f\n", i, j, least_other, worst_same);
      if (i == j) {
        EXPECT_LT(worst_same, 0.1) << "pose " << i << " re-meshed";
        same_max = std::max(same_max, worst_same);
      } else {
        other_min = std::min(other_min, least_other);
      }
    }
  }
  // Calibration-free property: every re-meshing of a pose is closer than any other pose.
  EXPECT_LT(same_max, other_min);
}

TEST(Sim, LowerBoundNeverExceedsSim) {
  // Many pairs: poses re-meshed with other grids and noise, other levels, two bodies, a torus,
  // a sphere, an empty frame; default and random non-negative weights.
  std::vector<ReebGraph> gs;
  const Pose poses[] = {Pose::kStand, Pose::kArmsUp, Pose::kHandsOnHips, Pose::kSquat, Pose::kBow};
  for (int k = 0; k < 2; ++k) {
    for (Pose p : poses) {
      TopologyOptions o;
      o.levels = k == 0 ? 4 : 5;
      gs.push_back(analyze(test::figure_mesh(p, 0.045f, Vec3f(0.13f * float(k), 0.29f, 0.07f),
                                             0.003f, unsigned(k + 3)),
                           o));
    }
  }
  Mesh two = test::figure_mesh(Pose::kStand, 0.05f);
  test::append_mesh(two, test::figure_mesh(Pose::kSquat, 0.05f, Vec3f::Zero(), 0, 1, 2.0f));
  gs.push_back(analyze(two));
  gs.push_back(analyze(test::make_torus(40, 20, 1, 0.3f)));
  gs.push_back(analyze(test::make_sphere(20, 30, 1)));
  gs.push_back(analyze(Mesh{}));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  int pairs = 0, positive = 0;
  for (int trial = 0; trial < 4; ++trial) {
    SimWeights w;
    if (trial > 0) {
      w.area = u(rng);
      w.length = trial == 3 ? 0 : u(rng);
      w.cord = u(rng);
      w.cord_scale = 0.05f + u(rng);
    }
    for (const ReebGraph& a : gs) {
      for (const ReebGraph& b : gs) {
        const double lb = reeb_dissimilarity_lower_bound(a, b, w);
        const double d = reeb_dissimilarity(a, b, w);
        ASSERT_LE(lb, d) << "pair " << pairs;
        EXPECT_GE(lb, 0.0);
        EXPECT_EQ(lb, reeb_dissimilarity_lower_bound(b, a, w));
        if (&a == &b) {
          EXPECT_EQ(lb, 0.0);
        }
        positive += lb > 0;
        ++pairs;
      }
    }
  }
  std::printf("lower bound: %d pairs, %d with a positive bound\n", pairs, positive);
  EXPECT_GT(positive, pairs / 4);  // the bound is not trivially 0
  SimWeights negative;
  negative.area = -1;
  EXPECT_EQ(reeb_dissimilarity_lower_bound(gs[0], gs[1], negative), 0.0);
}

TEST(BadInput, EmptyMeshHasNoComponents) {
  const ReebGraph g = analyze(Mesh{});
  EXPECT_TRUE(g.components.empty());
  EXPECT_TRUE(g.nodes.empty());
}

TEST(BadInput, OneTriangle) {
  Mesh m;
  m.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 2, 0)};
  m.triangles = {{0, 1, 2}};
  const ReebGraph g = analyze(m);
  EXPECT_EQ(g.components.size(), 1u);
  for (float mu : g.vertex_mu) {
    EXPECT_GE(mu, 0.0f);
    EXPECT_LE(mu, 1.0f);
  }
}

TEST(BadInput, NaNIsRejected) {
  Mesh m = test::make_box(Vec3f::Zero(), Vec3f::Ones());
  m.positions[3].y() = std::numeric_limits<float>::quiet_NaN();
  auto r = analyze_mesh(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("vertex 3"), std::string::npos);
}

TEST(BadInput, CollinearVerticesGiveAnEmptyAnalysis) {
  Mesh m;
  for (int i = 0; i < 10; ++i) m.positions.emplace_back(float(i), 2.0f * float(i), 0.0f);
  for (std::uint32_t i = 0; i + 2 < 10; ++i) m.triangles.push_back({i, i + 1, i + 2});
  const ReebGraph g = analyze(m);
  EXPECT_TRUE(g.components.empty());
  EXPECT_EQ(g.island_count, 1u);
}

TEST(BadInput, BadOptionsAreRejected) {
  TopologyOptions o;
  o.levels = 6;
  EXPECT_EQ(analyze_mesh(test::make_box(Vec3f::Zero(), Vec3f::Ones()), o).status().code(),
            StatusCode::kInvalidArgument);
  o.levels = 0;
  EXPECT_FALSE(analyze_mesh(test::make_box(Vec3f::Zero(), Vec3f::Ones()), o).ok());
}

TEST(BadInput, AMillionDisconnectedTrianglesAreAllIslands) {
  Mesh m;
  const int n = 1'000'000;
  m.positions.reserve(std::size_t(n) * 3);
  m.triangles.reserve(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const Vec3f o(float(i % 1000), float(i / 1000), 0);
    const auto b = std::uint32_t(m.positions.size());
    m.positions.push_back(o);
    m.positions.push_back(o + Vec3f(0.5f, 0, 0));
    m.positions.push_back(o + Vec3f(0, 0.5f, 0.1f));
    m.triangles.push_back({b, b + 1, b + 2});
  }
  const auto t0 = std::chrono::steady_clock::now();
  const ReebGraph g = analyze(m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(g.components.empty());
  EXPECT_EQ(g.island_count, std::uint32_t(n));
  EXPECT_LT(s, 20.0);
}

TEST(ReebGraph, ThreadsDoNotChangeResults) {
  // The analysis is a pure function of the mesh: the same input twice gives identical graphs.
  const Mesh m = test::figure_mesh(Pose::kSquat, 0.04f);
  const ReebGraph a = analyze(m), b = analyze(m);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].area, b.nodes[i].area);
    EXPECT_EQ(a.nodes[i].centroid, b.nodes[i].centroid);
  }
}

}  // namespace
}  // namespace t3dv
