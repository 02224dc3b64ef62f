// The decoder's per-frame paths (skinning.h SkinPlan, residual.h NormalPlan, the padded
// layout) must give the bits of the spec's reference arithmetic, including the cases their
// shortcuts need fallbacks for: zero results (skipped zero-weight slots), products that are not
// finite, vertex counts not a multiple of four, weld copies moved apart, degenerate and
// non-finite triangles.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "shapes.h"
#include "t3dv/internal/residual.h"
#include "t3dv/internal/skinning.h"

namespace t3dv {
namespace {

// spec/reconstruction.md §2, all four slots, written out independently of the library.
Vec3f reference_skin(const Vec3f& p, const std::array<std::uint16_t, 4>& ids,
                     const std::array<std::uint16_t, 4>& ws, const std::vector<BoneMatrix>& bones) {
  float acc[3] = {0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    const float w = float(ws[k]) * (1.0f / 32768.0f);
    for (int r = 0; r < 3; ++r) {
      const float* row = bones[ids[k]].m + 4 * r;
      const float q = ((row[0] * p.x() + row[1] * p.y()) + row[2] * p.z()) + row[3];
      acc[r] = k == 0 ? w * q : acc[r] + w * q;
    }
  }
  return Vec3f(acc[0], acc[1], acc[2]);
}

std::uint32_t bits(float x) {
  return std::bit_cast<std::uint32_t>(x);
}

// Equal bits, or both NaN (NaN payloads are not normative).
bool same(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || bits(a) == bits(b);
}

struct SkinCase {
  std::vector<Vec3f> rest;
  SkinBinding binding;
  std::vector<BoneMatrix> bones;
};

// Random bones plus an identity bone (exact zeros and -0 map to themselves, so some sums are
// zero and their sign depends on the zero-weight slots); 1..4 used slots, sometimes a zero
// first slot or a zero slot between used ones.
SkinCase make_skin_case(std::size_t vertices, std::uint32_t seed, bool shared_bones = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SkinCase c;
  for (int i = 0; i < 7; ++i) c.binding.bone_pivots.push_back(Vec3f(u(rng), u(rng), u(rng)));
  for (const Vec3f& pivot : c.binding.bone_pivots) {
    const Eigen::Quaternionf q(
        Eigen::AngleAxisf(3 * u(rng), Vec3f(u(rng), 1, u(rng)).normalized()));
    c.bones.push_back(bone_matrix({quat_from_eigen(q), Vec3f(u(rng), u(rng), u(rng))}, pivot));
  }
  c.bones.push_back(bone_matrix({}, Vec3f::Zero()));
  c.binding.bone_pivots.push_back(Vec3f::Zero());
  const auto identity = std::uint16_t(c.bones.size() - 1);
  // shared_bones: the four vertices of a block (mostly) use the same bone per slot, the
  // broadcast case of the plan path.
  std::vector<std::uint16_t> block_ids(4 * (vertices / 4 + 1));
  for (auto& id : block_ids) id = std::uint16_t(rng() % c.bones.size());
  for (std::size_t v = 0; v < vertices; ++v) {
    Vec3f x(u(rng), u(rng), u(rng));
    if (v % 7 == 0) x.x() = 0.0f;
    if (v % 11 == 0) x.y() = -0.0f;
    if (v % 17 == 0) x.z() = -0.0f;
    c.rest.push_back(x);
    std::array<std::uint16_t, 4> ids{}, ws{};
    const int used = 1 + int(rng() % 4);
    std::uint32_t left = kSkinWeightSum;
    for (int k = 0; k < 4; ++k) {
      ids[k] = v % 5 == 0 ? identity : std::uint16_t(rng() % c.bones.size());
      if (shared_bones && v % 23 != 0) ids[k] = block_ids[4 * (v / 4) + std::size_t(k)];
      if (k < used) {
        const std::uint32_t w = k + 1 == used ? left : std::min<std::uint32_t>(left, rng() % left);
        ws[k] = std::uint16_t(w);
        left -= w;
      }
    }
    if (v % 13 == 0) std::swap(ws[0], ws[3]);  // a zero first slot
    if (v % 19 == 0) std::swap(ws[1], ws[2]);  // a zero slot between used ones
    c.binding.bones.push_back(ids);
    c.binding.weights.push_back(ws);
  }
  return c;
}

// Returns the number of vertices whose coordinates differ from the reference.
std::size_t skin_mismatches(const SkinCase& c) {
  const SkinPlan plan = make_skin_plan(c.rest, c.binding);
  std::vector<Vec3fPadded> out(c.rest.size());
  skin_positions(plan, c.rest, c.binding, c.bones, out);
  std::size_t bad = 0;
  for (std::size_t v = 0; v < c.rest.size(); ++v) {
    const Vec3f want = reference_skin(c.rest[v], c.binding.bones[v], c.binding.weights[v], c.bones);
    bool ok = true;
    for (int k = 0; k < 3; ++k) ok = ok && same(out[v].v[k], want[k]);
    bad += !ok;
  }
  return bad;
}

TEST(DecodeFast, SkinPlanGivesTheReferenceBits) {
  for (const std::size_t n : {0u, 1u, 3u, 4u, 5u, 4001u, 4004u}) {
    const SkinCase c = make_skin_case(n, 11 + std::uint32_t(n));
    ASSERT_TRUE(validate_skin_binding(c.binding, c.rest.size()).ok());
    EXPECT_EQ(skin_mismatches(c), 0u) << n << " vertices";
    const SkinCase shared = make_skin_case(n, 12 + std::uint32_t(n), true);
    EXPECT_EQ(skin_mismatches(shared), 0u) << n << " vertices, shared bones";
  }
}

// The zero results are where skipping zero-weight slots changes the bits: with A the identity
// and B mapping x to ((-x + 0·y) + 0·z) + -0, a vertex (+0, -0.5, -0.25) has A x = +0 and
// B x = -0; the four-slot sum over (A weight 0, B full weight) is +0 + -0 = +0 while the
// compacted sum is -0. The test fails if the plan path stops recomputing zero results by the
// reference.
TEST(DecodeFast, ZeroResultsNeedTheReference) {
  SkinCase c;
  c.binding.bone_pivots = {Vec3f::Zero(), Vec3f::Zero()};
  const BoneMatrix a{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};
  const BoneMatrix b{{-1, 0, 0, -0.0f, 0, 1, 0, 0, 0, 0, 1, 0}};
  c.bones = {a, b};
  for (int v = 0; v < 11; ++v) {
    c.rest.push_back(Vec3f(0.0f, -0.5f, -0.25f));
    if (v % 2 == 0) {
      c.binding.bones.push_back({0, 1, 0, 0});
      c.binding.weights.push_back({0, std::uint16_t(kSkinWeightSum), 0, 0});
    } else {
      c.binding.bones.push_back({1, 0, 0, 0});
      c.binding.weights.push_back({std::uint16_t(kSkinWeightSum), 0, 0, 0});
    }
  }
  ASSERT_TRUE(validate_skin_binding(c.binding, c.rest.size()).ok());
  const Vec3f want = reference_skin(c.rest[0], c.binding.bones[0], c.binding.weights[0], c.bones);
  ASSERT_EQ(bits(want.x()), 0u);  // +0, where the compacted sum is -0
  EXPECT_EQ(skin_mismatches(c), 0u);
}

// A bone whose M·p overflows: a zero-weight term is then NaN in the reference; the plan path
// must not skip it.
TEST(DecodeFast, NonFiniteProductsUseTheReference) {
  SkinCase c = make_skin_case(1003, 5);
  c.bones[0].m[0] = 3e38f;
  for (Vec3f& x : c.rest) x.x() = x.x() * 2.0f + 1.0f;
  EXPECT_EQ(skin_mismatches(c), 0u);
  c = make_skin_case(1003, 6);
  c.rest[17].y() = std::numeric_limits<float>::infinity();
  EXPECT_EQ(skin_mismatches(c), 0u);
}

// A sphere with UV-seam style copies, some copies moved apart (as a third-party encoder's
// binding could skin them), degenerate triangles (two corners on one weld root) and triangles
// whose normal is zero or not finite.
struct NormalCase {
  std::vector<Vec3f> rest, moved;
  std::vector<Triangle> triangles;
};

NormalCase make_normal_case(int stacks, int slices) {
  Mesh m = test::make_sphere(stacks, slices, 0.5f);
  for (std::size_t t = 0; t < m.triangles.size(); t += 3)
    for (auto& v : m.triangles[t]) {
      m.positions.push_back(m.positions[v]);
      v = std::uint32_t(m.positions.size() - 1);
    }
  NormalCase c;
  c.triangles = m.triangles;
  // Degenerate: corners 0 and 1 on one weld class (a vertex and its copy), zero area.
  c.triangles.push_back({0, 1, 2});
  c.triangles.push_back({3, std::uint32_t(m.positions.size() - 1), 3});
  c.rest = m.positions;
  c.moved = m.positions;
  for (std::size_t v = 0; v < c.moved.size(); ++v)
    c.moved[v] += Vec3f(0.01f, -0.02f, 0.005f) * float(v % 3);
  return c;
}

void expect_normals_match(const NormalCase& c, const std::vector<Vec3f>& p) {
  const auto weld = weld_classes(c.rest);
  const NormalPlan plan = make_normal_plan(c.triangles, weld);
  std::vector<Vec3f> want(p.size());
  weld_normals(p, c.triangles, weld, want);
  std::vector<Vec3fPadded> padded(p.size());
  for (std::size_t v = 0; v < p.size(); ++v) padded[v] = {{p[v].x(), p[v].y(), p[v].z(), 7.0f}};
  NormalScratch scratch;
  weld_normals(padded, c.triangles, plan, scratch);
  std::vector<Vec3f> got(p.size(), Vec3f(9, 9, 9));
  gather_normals(plan, scratch, got);
  for (std::size_t v = 0; v < p.size(); ++v)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(same(got[v][k], want[v][k])) << v << " " << k;
  // Displacement: apply_residual with the reference normals against the padded path.
  std::vector<std::int32_t> r(p.size());
  for (std::size_t v = 0; v < p.size(); ++v) r[v] = std::int32_t(v % 41) - 20;
  auto want_p = p;
  apply_residual(want_p, want, r, 7.3e-4f);
  std::vector<Vec3f> got_p(p.size());
  apply_residual(padded, plan, scratch, r, 7.3e-4f, got_p);
  for (std::size_t v = 0; v < p.size(); ++v)
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(same(got_p[v][k], want_p[v][k])) << v << " " << k;
      ASSERT_TRUE(same(padded[v].v[k], want_p[v][k])) << v << " " << k;
    }
}

TEST(DecodeFast, NormalPlanGivesTheReferenceBits) {
  for (const auto& [stacks, slices] : {std::pair{3, 5}, std::pair{10, 20}, std::pair{37, 61}}) {
    const NormalCase c = make_normal_case(stacks, slices);
    expect_normals_match(c, c.rest);
    expect_normals_match(c, c.moved);
  }
}

TEST(DecodeFast, NormalPlanNonFiniteAndZeroNormals) {
  NormalCase c = make_normal_case(8, 12);
  auto p = c.moved;
  p[5] = Vec3f(3e38f, -3e38f, 1e38f);  // l overflows: that root's normal is 0
  p[9].x() = std::numeric_limits<float>::quiet_NaN();
  p[12] = p[13];  // a sliver
  expect_normals_match(c, p);
}

// Roots are ranked by corner count: every root appears once, each vertex maps to its root's
// rank, and each root's triangle list is in increasing triangle order.
TEST(DecodeFast, NormalPlanStructure) {
  const NormalCase c = make_normal_case(9, 14);
  const auto weld = weld_classes(c.rest);
  const NormalPlan plan = make_normal_plan(c.triangles, weld);
  std::size_t roots = 0, corners = 0;
  for (const auto& g : plan.groups) {
    roots += g.roots;
    corners += std::size_t(g.roots) * g.corners;
  }
  EXPECT_EQ(roots, plan.root_count);
  EXPECT_EQ(corners, 3 * c.triangles.size());
  for (std::size_t v = 0; v < weld.size(); ++v)
    EXPECT_EQ(plan.root_rank[v], plan.root_rank[weld[v]]);
  std::size_t at = 0;
  for (const auto& g : plan.groups)
    for (std::uint32_t r = 0; r < g.roots; ++r, at += g.corners)
      for (std::uint32_t j = 1; j < g.corners; ++j)
        EXPECT_LE(plan.incidence[at + j - 1], plan.incidence[at + j]);
}

}  // namespace
}  // namespace t3dv
