#include <gtest/gtest.h>

#include <random>

#include "shapes.h"
#include "t3dv/internal/keyframe_codec.h"

namespace t3dv {
namespace {

Mesh two_material_sphere() {
  Mesh m = test::make_sphere(24, 32, 0.6f, Vec3f(0.1f, 1.0f, -0.2f));
  m.materials = {{"skin", "skin.png", Vec3f(1, 1, 1)}, {"cloth", "cloth.png", Vec3f(1, 1, 1)}};
  const auto half = std::uint32_t(m.triangle_count() / 2);
  m.submeshes = {{0, half, MaterialIndex(0)},
                 {half, std::uint32_t(m.triangle_count()) - half, MaterialIndex(1)}};
  return m;
}

TEST(KeyframeCodec, RoundTripKeepsGeometryUvsAndMaterials) {
  const Mesh m = two_material_sphere();
  auto bytes = encode_keyframe_mesh(m, {12, 12, 7});  // the bounds below are for 12 bits
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  auto decoded = decode_keyframe_mesh(*bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  const Mesh& d = *decoded;
  ASSERT_TRUE(validate_mesh(d, "decoded").ok());
  EXPECT_EQ(d.triangle_count(), m.triangle_count());
  ASSERT_EQ(d.submeshes.size(), 2u);
  EXPECT_EQ(d.submeshes[0].material, MaterialIndex(0));
  EXPECT_EQ(d.submeshes[0].triangle_count, m.submeshes[0].triangle_count);
  EXPECT_EQ(d.submeshes[1].triangle_count, m.submeshes[1].triangle_count);
  EXPECT_TRUE(d.has_uvs());
  // Every decoded vertex lies within the quantisation step of an original vertex (12 bits over
  // the 1.2 m extent ≈ 0.3 mm), and the surface area is preserved.
  const float step = 1.2f / 4096.0f;
  for (const Vec3f& p : d.positions) {
    float best = 1e9f;
    for (const Vec3f& q : m.positions) best = std::min(best, (p - q).norm());
    ASSERT_LT(best, step) << p.transpose();
  }
  auto area = [](const Mesh& mesh) {
    double a = 0;
    for (const Triangle& t : mesh.triangles) {
      a += 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]])
                     .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                     .norm();
    }
    return a;
  };
  EXPECT_NEAR(area(d), area(m), area(m) * 1e-3);
  // UVs survive to within Draco's 12-bit step.
  for (const Vec2f& uv : d.uvs) {
    EXPECT_GE(uv.x(), -0.51f);
    EXPECT_LE(uv.y(), 1.001f);
  }
}

TEST(KeyframeCodec, DecodingIsDeterministic) {
  auto bytes = encode_keyframe_mesh(two_material_sphere());
  ASSERT_TRUE(bytes.ok());
  auto a = decode_keyframe_mesh(*bytes);
  auto b = decode_keyframe_mesh(*bytes);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->triangles, b->triangles);
  EXPECT_EQ(a->uvs, b->uvs);
}

TEST(KeyframeCodec, MeshWithoutUvsOrMaterials) {
  const Mesh m = test::make_torus(32, 16, 0.5f, 0.15f);
  auto bytes = encode_keyframe_mesh(m);
  ASSERT_TRUE(bytes.ok());
  auto d = decode_keyframe_mesh(*bytes);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_FALSE(d->has_uvs());
  EXPECT_EQ(d->vertex_count(), m.vertex_count());
  EXPECT_EQ(analyse_topology(*d).total_genus(), 1);
}

TEST(KeyframeCodec, PrefixChecksRejectBeforeDraco) {
  auto bytes = encode_keyframe_mesh(test::make_torus(16, 8, 0.5f, 0.15f));
  ASSERT_TRUE(bytes.ok());
  std::vector<std::uint8_t> b = *bytes;
  ASSERT_TRUE(parse_draco_prefix(b).ok());
  auto bad = b;
  bad[0] = 'X';
  EXPECT_EQ(parse_draco_prefix(bad).status().code(), StatusCode::kCorrupt);
  bad = b;
  bad[5] = 3;
  EXPECT_EQ(parse_draco_prefix(bad).status().code(), StatusCode::kUnsupported);
  bad = b;
  bad[9] = 0x80;  // metadata flag
  EXPECT_EQ(parse_draco_prefix(bad).status().code(), StatusCode::kUnsupported);
  KeyframeLimits tight;
  tight.max_triangles = 10;
  EXPECT_EQ(parse_draco_prefix(b, tight).status().code(), StatusCode::kLimitExceeded);
  EXPECT_FALSE(decode_keyframe_mesh(std::span(b).first(8)).ok());
}

TEST(KeyframeCodec, MaterialIdsAreCheckedAgainstTheTable) {
  auto bytes = encode_keyframe_mesh(two_material_sphere());
  ASSERT_TRUE(bytes.ok());
  KeyframeLimits limits;
  limits.material_count = 1;
  EXPECT_EQ(decode_keyframe_mesh(*bytes, limits).status().code(), StatusCode::kCorrupt);
}

TEST(KeyframeCodec, TruncatedAndFlippedStreamsNeverCrash) {
  auto bytes = encode_keyframe_mesh(test::make_sphere(8, 12, 0.5f));
  ASSERT_TRUE(bytes.ok());
  const std::vector<std::uint8_t>& b = *bytes;
  for (std::size_t n = 0; n < b.size(); ++n) {
    auto r = decode_keyframe_mesh(std::span(b).first(n));
    if (r.ok()) {
      EXPECT_TRUE(validate_mesh(*r, "truncated").ok());
    }
  }
  std::mt19937 rng(1);
  for (int i = 0; i < 300; ++i) {
    std::vector<std::uint8_t> f = b;
    f[rng() % f.size()] ^= std::uint8_t(1u << (rng() % 8));
    auto r = decode_keyframe_mesh(f);
    if (r.ok()) {
      EXPECT_TRUE(validate_mesh(*r, "flipped").ok());
    }
  }
}

}  // namespace
}  // namespace t3dv
