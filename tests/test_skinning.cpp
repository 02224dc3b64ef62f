#include <gtest/gtest.h>

#include <random>

#include "shapes.h"
#include "t3dv/skinning.h"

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

}  // namespace
}  // namespace t3dv
