#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "shapes.h"
#include "t3dv/internal/skinning.h"

namespace t3dv {
namespace {

SkinBinding two_bone_binding(const Mesh& m) {
  SkinBinding b;
  b.bone_pivots = {Vec3f(0, 0.5f, 0), Vec3f(0, -0.5f, 0)};
  for (const Vec3f& p : m.positions) {
    // Smooth split between the two bones along y.
    const float s = std::clamp(0.5f + p.y(), 0.0f, 1.0f);
    const auto w0 = std::uint16_t(std::lround(s * float(kSkinWeightSum)));
    b.bones.push_back({0, 1, 0, 0});
    b.weights.push_back({w0, std::uint16_t(kSkinWeightSum - w0), 0, 0});
  }
  return b;
}

TEST(Skinning, SameTransformOnAllBonesIsThatRigidMotion) {
  const Mesh m = test::make_sphere(16, 24, 0.5f);
  const SkinBinding b = two_bone_binding(m);
  ASSERT_TRUE(validate_skin_binding(b, m.vertex_count()).ok());
  const Eigen::Quaternionf q(Eigen::AngleAxisf(0.7f, Vec3f(0.3f, 1, 0.2f).normalized()));
  const RigidTransform tr{quat_from_eigen(q), Vec3f(0.1f, 0.2f, -0.3f)};
  std::vector<BoneMatrix> bones;
  for (const Vec3f& c : b.bone_pivots) bones.push_back(bone_matrix(tr, c));
  // Both bones pivot differently but describe one rigid motion only if the pivots' images
  // agree; use a shared pivot to test the blend itself.
  bones[1] = bone_matrix(tr, b.bone_pivots[0]);
  std::vector<Vec3f> out(m.vertex_count());
  skin_positions(m.positions, b, bones, out);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3f expect =
        q * (m.positions[v] - b.bone_pivots[0]) + b.bone_pivots[0] + tr.translation;
    ASSERT_LT((out[v] - expect).norm(), 2e-6f) << v;
  }
}

TEST(Skinning, FullWeightOnOneBoneIsExactlyThatBone) {
  const Mesh m = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 1));
  SkinBinding b;
  b.bone_pivots = {Vec3f::Zero()};
  b.bones.assign(m.vertex_count(), {0, 0, 0, 0});
  b.weights.assign(m.vertex_count(), {std::uint16_t(kSkinWeightSum), 0, 0, 0});
  const std::vector<BoneMatrix> bones = {bone_matrix({}, Vec3f::Zero())};
  std::vector<Vec3f> out(m.vertex_count());
  skin_positions(m.positions, b, bones, out);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) EXPECT_EQ(out[v], m.positions[v]);
}

TEST(Skinning, ValidationNamesTheVertex) {
  const Mesh m = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 1));
  SkinBinding b;
  b.bone_pivots = {Vec3f::Zero()};
  b.bones.assign(m.vertex_count(), {0, 0, 0, 0});
  b.weights.assign(m.vertex_count(), {std::uint16_t(kSkinWeightSum), 0, 0, 0});
  EXPECT_TRUE(validate_skin_binding(b, m.vertex_count()).ok());
  EXPECT_FALSE(validate_skin_binding(b, m.vertex_count() + 1).ok());
  b.bones[5][2] = 1;
  Status s = validate_skin_binding(b, m.vertex_count());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("vertex 5"), std::string::npos);
  b.bones[5][2] = 0;
  b.weights[6][1] = 1;
  s = validate_skin_binding(b, m.vertex_count());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("vertex 6"), std::string::npos);
  b.weights[6][1] = 0;
  b.bone_pivots[0].x() = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(validate_skin_binding(b, m.vertex_count()).ok());
}

// The normative sum with all four slots evaluated (the header's definition, written out).
Vec3f reference_skin(const Vec3f& x, const std::array<std::uint16_t, 4>& ids,
                     const std::array<std::uint16_t, 4>& ws, const std::vector<BoneMatrix>& m) {
  float acc[3];
  for (int k = 0; k < 4; ++k) {
    const float w = float(ws[k]) * (1.0f / float(kSkinWeightSum));
    for (int r = 0; r < 3; ++r) {
      const float* row = m[ids[k]].m + 4 * r;
      const float p = ((row[0] * x.x() + row[1] * x.y()) + row[2] * x.z()) + row[3];
      acc[r] = k == 0 ? w * p : acc[r] + w * p;
    }
  }
  return Vec3f(acc[0], acc[1], acc[2]);
}

bool same_bits(const Vec3f& a, const Vec3f& b) {
  return std::memcmp(a.data(), b.data(), 12) == 0;
}

// skin_positions skips zero-weight slots; it must stay bit-identical to the four-slot sum,
// including the sign of zero results and bones whose transform makes M·p non-finite.
TEST(Skinning, ZeroWeightSlotsGiveTheReferenceBits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Vec3f> rest;
  SkinBinding b;
  for (int i = 0; i < 6; ++i) b.bone_pivots.push_back(Vec3f(u(rng), u(rng), u(rng)));
  std::vector<BoneMatrix> bones;
  for (std::size_t i = 0; i < b.bone_pivots.size(); ++i) {
    const Eigen::Quaternionf q(
        Eigen::AngleAxisf(3 * u(rng), Vec3f(u(rng), 1, u(rng)).normalized()));
    bones.push_back(
        bone_matrix({quat_from_eigen(q), Vec3f(u(rng), u(rng), u(rng))}, b.bone_pivots[i]));
  }
  // An identity bone with zero translation maps exact zeros (and -0) to zeros.
  bones.push_back(bone_matrix({}, Vec3f::Zero()));
  b.bone_pivots.push_back(Vec3f::Zero());
  const std::uint16_t identity = std::uint16_t(bones.size() - 1);
  for (int v = 0; v < 4000; ++v) {
    Vec3f x(u(rng), u(rng), u(rng));
    if (v % 7 == 0) x.x() = 0.0f;
    if (v % 11 == 0) x.y() = -0.0f;
    rest.push_back(x);
    std::array<std::uint16_t, 4> ids{}, ws{};
    const int used = 1 + v % 4;
    std::uint32_t left = kSkinWeightSum;
    for (int k = 0; k < 4; ++k) {
      ids[k] = v % 5 == 0 ? identity : std::uint16_t(rng() % bones.size());
      if (k < used) {
        const std::uint32_t w = k + 1 == used ? left : std::min<std::uint32_t>(left, rng() % left);
        ws[k] = std::uint16_t(w);
        left -= w;
      }
    }
    if (v % 13 == 0) std::swap(ws[0], ws[3]);  // a zero first slot
    b.bones.push_back(ids);
    b.weights.push_back(ws);
  }
  ASSERT_TRUE(validate_skin_binding(b, rest.size()).ok());
  std::vector<Vec3f> out(rest.size());
  skin_positions(rest, b, bones, out);
  for (std::size_t v = 0; v < rest.size(); ++v)
    ASSERT_TRUE(same_bits(out[v], reference_skin(rest[v], b.bones[v], b.weights[v], bones))) << v;
  // A bone whose matrix overflows M·p to infinity: its zero-weight term is NaN in the
  // reference, and skipping it would hide that.
  bones[0].m[0] = 3e38f;
  for (Vec3f& x : rest) x.x() = x.x() * 2.0f + 1.0f;
  skin_positions(rest, b, bones, out);
  for (std::size_t v = 0; v < rest.size(); ++v) {
    const Vec3f want = reference_skin(rest[v], b.bones[v], b.weights[v], bones);
    for (int c = 0; c < 3; ++c) {
      if (std::isnan(want[c]))
        ASSERT_TRUE(std::isnan(out[v][c])) << v;
      else
        ASSERT_EQ(std::bit_cast<std::uint32_t>(out[v][c]), std::bit_cast<std::uint32_t>(want[c]))
            << v;
    }
  }
}

}  // namespace
}  // namespace t3dv
