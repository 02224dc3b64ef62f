#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "t3dv/internal/rigid_transform.h"

namespace t3dv {
namespace {

Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return normalized({n(rng), n(rng), n(rng), n(rng)});
}

// Rotation angle of conj(a)·b in double precision; atan2 keeps small angles accurate.
double angle_between(const Quat& a, const Quat& b) {
  const double w = double(a.w) * b.w + double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
  const double x = double(a.w) * b.x - double(a.x) * b.w - double(a.y) * b.z + double(a.z) * b.y;
  const double y = double(a.w) * b.y + double(a.x) * b.z - double(a.y) * b.w - double(a.z) * b.x;
  const double z = double(a.w) * b.z - double(a.x) * b.y + double(a.y) * b.x - double(a.z) * b.w;
  return 2.0 * std::atan2(std::sqrt(x * x + y * y + z * z), std::fabs(w));
}

// Reference slerp in double precision with the shortest-arc rule.
Quat slerp_reference(const Quat& a, Quat b, double t) {
  double d = double(a.w) * b.w + double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
  if (d < 0) {
    b = {-b.w, -b.x, -b.y, -b.z};
    d = -d;
  }
  d = std::min(1.0, d);
  const double th = std::acos(d);
  double wa = 1 - t, wb = t;
  if (th > 1e-9) {
    wa = std::sin((1 - t) * th) / std::sin(th);
    wb = std::sin(t * th) / std::sin(th);
  }
  return normalized({float(wa * a.w + wb * b.w), float(wa * a.x + wb * b.x),
                     float(wa * a.y + wb * b.y), float(wa * a.z + wb * b.z)});
}

TEST(RotationQuantization, RoundTripErrorIsBelowTheStep) {
  std::mt19937 rng(7);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Quat q = random_quat(rng);
    const std::uint64_t bits = quantize_rotation(q);
    ASSERT_TRUE(rotation_bits_valid(bits));
    worst = std::max(worst, angle_between(q, dequantize_rotation(bits)));
  }
  // Component step 4.3e-5 → rotation error well under 1e-4 rad.
  EXPECT_LT(worst, 1.5e-4);
  EXPECT_GT(worst, 0.0);
}

TEST(RotationQuantization, HemisphereRuleMakesQAndMinusQIdentical) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng);
    EXPECT_EQ(quantize_rotation(q), quantize_rotation({-q.w, -q.x, -q.y, -q.z}));
  }
}

TEST(RotationQuantization, IdentityIsCloseAndBitsAreRejectedAbove47) {
  const Quat id = dequantize_rotation(quantize_rotation({1, 0, 0, 0}));
  EXPECT_EQ(id.w, 1.0f);
  EXPECT_LT(std::fabs(id.x), 3e-5f);
  EXPECT_FALSE(rotation_bits_valid(1ull << 47));
}

TEST(Slerp, EndpointsAreExact) {
  std::mt19937 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Quat a = random_quat(rng), b = random_quat(rng);
    EXPECT_EQ(slerp(a, b, 0.0f), normalized(a));
    const Quat r = slerp(a, b, 1.0f);
    const float s = ((a.w * b.w + a.x * b.x) + a.y * b.y) + a.z * b.z < 0 ? -1.0f : 1.0f;
    EXPECT_EQ(r, normalized({s * b.w, s * b.x, s * b.y, s * b.z}));
  }
}

TEST(Slerp, MatchesDoublePrecisionSlerpEverywhere) {
  std::mt19937 rng(5);
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const Quat a = random_quat(rng), b = random_quat(rng);
    const float t = float(i % 17) / 16.0f;
    worst = std::max(worst, angle_between(slerp(a, b, t), slerp_reference(a, b, t)));
  }
  EXPECT_LT(worst, 5e-6);
}

TEST(Slerp, MidpointOfAQuarterTurnIsAnEighthTurn) {
  const float h = std::sqrt(0.5f);
  const Quat a{1, 0, 0, 0}, b{h, 0, h, 0};  // 90° about y
  const Quat m = slerp(a, b, 0.5f);
  const double expected_half_angle = 3.14159265358979 / 8;
  EXPECT_NEAR(m.w, std::cos(expected_half_angle), 1e-6);
  EXPECT_NEAR(m.y, std::sin(expected_half_angle), 1e-6);
  EXPECT_EQ(m.x, 0.0f);
  EXPECT_EQ(m.z, 0.0f);
}

TEST(Slerp, AntipodalInputTakesTheShortArc) {
  const float h = std::sqrt(0.5f);
  const Quat a{1, 0, 0, 0}, b{-h, 0, -h, 0};  // the same 90° rotation, other sign
  const Quat m = slerp(a, b, 0.5f);
  EXPECT_GT(m.w, 0.9f);
  EXPECT_NEAR(angle_between(m, slerp(a, {h, 0, h, 0}, 0.5f)), 0.0, 1e-6);
}

TEST(Slerp, IdenticalInputsGiveTheInput) {
  const Quat q = normalized({0.3f, -0.2f, 0.9f, 0.1f});
  for (float t : {0.0f, 0.25f, 0.5f, 1.0f}) {
    EXPECT_NEAR(angle_between(slerp(q, q, t), q), 0.0, 1e-6);
  }
}

// Golden bits: the normative arithmetic must not drift between builds or refactors. The slerp
// bits were reproduced independently by a NumPy float32 transcription of the spec's formulas.
TEST(ReconstructionArithmetic, GoldenBits) {
  const Quat a = normalized({0.9f, 0.1f, -0.3f, 0.2f});
  const Quat b = normalized({0.2f, 0.7f, 0.4f, -0.5f});
  const Quat m = slerp(a, b, 0.375f);
  std::uint32_t bits[4];
  std::memcpy(&bits[0], &m.w, 4);
  std::memcpy(&bits[1], &m.x, 4);
  std::memcpy(&bits[2], &m.y, 4);
  std::memcpy(&bits[3], &m.z, 4);
  const std::uint64_t q = quantize_rotation(b);
  const Quat d = dequantize_rotation(q);
  std::uint32_t dbits;
  std::memcpy(&dbits, &d.x, 4);
  const BoneMatrix bm = bone_matrix({a, Vec3f(0.1f, -0.2f, 0.3f)}, Vec3f(0.5f, 1.0f, -0.25f));
  std::uint32_t mbits;
  std::memcpy(&mbits, &bm.m[3], 4);
  // Printed on failure so an intended change of the spec can update them.
  std::printf("golden: %08x %08x %08x %08x q=%llx d.x=%08x m3=%08x\n", bits[0], bits[1], bits[2],
              bits[3], static_cast<unsigned long long>(q), dbits, mbits);
  EXPECT_EQ(bits[0], 0x3f5ed437u);
  EXPECT_EQ(bits[1], 0x3ef4e95cu);
  EXPECT_EQ(bits[2], 0xbce04e20u);
  EXPECT_EQ(bits[3], 0xbde7aedau);
  EXPECT_EQ(q, 0x34aaf2ab9153u);
  EXPECT_EQ(dbits, 0x3f38d4e2u);
  EXPECT_EQ(mbits, 0x3f0c2058u);
}

TEST(BoneMatrix, RotatesAboutThePivot) {
  const float h = std::sqrt(0.5f);
  const Vec3f pivot(1, 2, 3);
  const BoneMatrix m = bone_matrix({{h, 0, 0, h}, Vec3f(0, 0, 0.5f)}, pivot);  // 90° about z
  auto apply = [&](const Vec3f& p) {
    Vec3f r;
    for (int i = 0; i < 3; ++i) {
      r[i] =
          ((m.m[4 * i] * p.x() + m.m[4 * i + 1] * p.y()) + m.m[4 * i + 2] * p.z()) + m.m[4 * i + 3];
    }
    return r;
  };
  EXPECT_LT((apply(pivot) - (pivot + Vec3f(0, 0, 0.5f))).norm(), 1e-6f);
  EXPECT_LT((apply(pivot + Vec3f(1, 0, 0)) - (pivot + Vec3f(0, 1, 0.5f))).norm(), 1e-6f);
}

}  // namespace
}  // namespace t3dv
