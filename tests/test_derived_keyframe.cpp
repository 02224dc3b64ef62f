// Derived keyframes (format 2.0, spec/t3dv-format-2.md): the KDRV layout's round trip,
// the integer predictor, the derived rest's arithmetic, and the checks a parser of untrusted
// bytes must make.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "t3dv/format.h"
#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/derived_keyframe.h"

namespace t3dv {
namespace {

/// A w × h grid of vertices, two triangles per cell.
std::vector<Triangle> grid_triangles(std::uint32_t w, std::uint32_t h) {
  std::vector<Triangle> t;
  for (std::uint32_t y = 0; y + 1 < h; ++y)
    for (std::uint32_t x = 0; x + 1 < w; ++x) {
      const std::uint32_t a = y * w + x;
      t.push_back({a, a + 1, a + w});
      t.push_back({a + 1, a + w + 1, a + w});
    }
  return t;
}

struct Base {
  std::vector<Vec3f> rest;
  std::vector<Triangle> triangles;
  SkinBinding skin;
};

Base grid_base(std::uint32_t w, std::uint32_t h, std::uint32_t bones) {
  Base b;
  b.triangles = grid_triangles(w, h);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) b.rest.push_back(Vec3f(0.01f * x, 0.01f * y, 0.0f));
  for (std::uint32_t i = 0; i < bones; ++i)
    b.skin.bone_pivots.push_back(Vec3f(0.1f * float(i), 0.05f, 0.0f));
  b.skin.bones.resize(b.rest.size());
  b.skin.weights.resize(b.rest.size());
  for (std::size_t v = 0; v < b.rest.size(); ++v) {
    b.skin.bones[v] = {std::uint16_t(v % bones), std::uint16_t((v + 1) % bones), 0, 0};
    b.skin.weights[v] = {std::uint16_t(kSkinWeightSum - 5000), 5000, 0, 0};
  }
  return b;
}

DerivedKeyframeRecord random_record(const Base& b, std::uint32_t seed) {
  std::mt19937 rng(seed);
  DerivedKeyframeRecord r;
  r.base_keyframe = 3;
  r.step = 1e-3f;
  std::vector<RigidTransform> t(b.skin.bone_count());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const float a = 0.1f * float(i + 1);
    t[i].rotation = Quat{std::cos(a / 2), 0.0f, std::sin(a / 2), 0.0f};
    t[i].translation = Vec3f(0.01f * float(i), -0.02f, 0.003f);
  }
  auto q = quantize_transforms(t, 2e-5f);
  EXPECT_TRUE(q.ok());
  r.transforms = *q;
  for (std::size_t i = 0; i < t.size(); ++i)
    r.pivots.push_back(b.skin.bone_pivots[i] + t[i].translation);
  std::uniform_int_distribution<int> d(-40, 40);
  r.codes.resize(b.rest.size());
  for (auto& c : r.codes) c = {d(rng), d(rng), d(rng)};
  return r;
}

TEST(DerivedKeyframe, RoundTripsExactly) {
  const Base b = grid_base(30, 20, 5);
  const DerivedKeyframeRecord r = random_record(b, 1);
  auto bytes = encode_derived_keyframe(r, b.triangles);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  EXPECT_EQ(derived_keyframe_base(*bytes), 3u);
  auto back = parse_derived_keyframe(*bytes, std::uint32_t(b.rest.size()), 5, b.triangles);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->base_keyframe, r.base_keyframe);
  EXPECT_EQ(back->step, r.step);
  EXPECT_EQ(back->codes, r.codes);
  EXPECT_EQ(back->transforms.rotations, r.transforms.rotations);
  EXPECT_EQ(back->transforms.translations, r.transforms.translations);
  ASSERT_EQ(back->pivots.size(), r.pivots.size());
  for (std::size_t i = 0; i < r.pivots.size(); ++i) EXPECT_EQ(back->pivots[i], r.pivots[i]);
}

TEST(DerivedKeyframe, SmoothCodesCostLittle) {
  // The predictor's point: a displacement smooth over the mesh leaves near-zero differences.
  const Base b = grid_base(100, 100, 3);
  DerivedKeyframeRecord r = random_record(b, 2);
  for (std::size_t v = 0; v < r.codes.size(); ++v)
    r.codes[v] = {std::int32_t(v % 100) / 4, 7, -std::int32_t(v / 100) / 3};
  auto bytes = encode_derived_keyframe(r, b.triangles);
  ASSERT_TRUE(bytes.ok());
  EXPECT_LT(bytes->size(), 6 * r.codes.size() / 20);  // under 0.3 bytes per vertex
}

TEST(DerivedKeyframe, PredictionIsTheMeanRoundedHalfUp) {
  // One vertex (3) with lower neighbours 0, 1 and 2 (a fan), codes chosen per case.
  const std::vector<Triangle> tris = {{0, 1, 3}, {1, 2, 3}};
  const LowerNeighbours lower = lower_neighbours(tris, 4);
  ASSERT_EQ(lower.begin[4] - lower.begin[3], 3u);
  for (const auto& [a, bb, c] : std::vector<std::array<int, 3>>{
           {0, 0, 1}, {-1, 0, 0}, {-1, -1, 0}, {-2, -2, -1}, {5, 6, 6}, {-5, -6, -6}, {1, 2, 0}}) {
    std::vector<std::array<std::int32_t, 3>> codes(4, {0, 0, 0});
    codes[0][0] = a;
    codes[1][0] = bb;
    codes[2][0] = c;
    const double mean = double(a + bb + c) / 3.0;
    EXPECT_EQ(predicted_code(lower, codes, 3, 0), std::int32_t(std::floor(mean + 0.5)))
        << a << " " << bb << " " << c;
  }
  // Halves round up, also below zero: (-1 + 0) / 2 = -0.5 -> 0, (-2 - 1) / 2 = -1.5 -> -1.
  const std::vector<Triangle> edge = {{0, 1, 2}};
  const LowerNeighbours two = lower_neighbours(edge, 3);
  std::vector<std::array<std::int32_t, 3>> codes = {{-1, -2, 0}, {0, -1, 0}, {0, 0, 0}};
  EXPECT_EQ(predicted_code(two, codes, 2, 0), 0);
  EXPECT_EQ(predicted_code(two, codes, 2, 1), -1);
  EXPECT_EQ(predicted_code(two, codes, 0, 0), 0);  // no lower neighbour
}

TEST(DerivedKeyframe, RestIsTheSkinnedBasePlusTheCodes) {
  const Base b = grid_base(12, 9, 4);
  DerivedKeyframeRecord r = random_record(b, 3);
  ASSERT_TRUE(validate_skin_binding(b.skin, b.rest.size()).ok());
  std::vector<Vec3f> rest(b.rest.size()), skinned(b.rest.size());
  derived_rest(b.rest, b.skin, r, rest);
  const std::vector<RigidTransform> t = dequantize_transforms(r.transforms);
  std::vector<BoneMatrix> m;
  for (std::size_t i = 0; i < t.size(); ++i) m.push_back(bone_matrix(t[i], b.skin.bone_pivots[i]));
  skin_positions(b.rest, b.skin, m, skinned);
  for (std::size_t v = 0; v < rest.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const float d = float(r.codes[v][c]) * r.step;
      EXPECT_EQ(rest[v][c], skinned[v][c] + d) << v;
    }
}

TEST(DerivedKeyframe, EncodingRejectsWhatTheLayoutCannotHold) {
  const Base b = grid_base(6, 6, 2);
  DerivedKeyframeRecord r = random_record(b, 4);
  DerivedKeyframeRecord bad = r;
  bad.step = 0;
  EXPECT_EQ(encode_derived_keyframe(bad, b.triangles).status().code(),
            StatusCode::kInvalidArgument);
  bad = r;
  bad.codes[1][0] = bad.codes[0][0] + 40000;  // vertex 1's only lower neighbour is vertex 0
  EXPECT_EQ(encode_derived_keyframe(bad, b.triangles).status().code(),
            StatusCode::kInvalidArgument);
  bad = r;
  bad.pivots.pop_back();
  EXPECT_EQ(encode_derived_keyframe(bad, b.triangles).status().code(),
            StatusCode::kInvalidArgument);
  bad = r;
  bad.codes[5][2] = kDerivedMaxUnits + 1;
  EXPECT_EQ(encode_derived_keyframe(bad, b.triangles).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(DerivedKeyframe, ParsingRejectsDamage) {
  const Base b = grid_base(10, 8, 3);
  const std::uint32_t n = std::uint32_t(b.rest.size());
  auto good = encode_derived_keyframe(random_record(b, 5), b.triangles);
  ASSERT_TRUE(good.ok());
  auto code = [&](std::vector<std::uint8_t> bytes, std::uint32_t v = 0, std::uint32_t bones = 3) {
    return parse_derived_keyframe(bytes, v ? v : n, bones, b.triangles).status().code();
  };
  EXPECT_EQ(code(*good), StatusCode::kOk);
  EXPECT_EQ(code(*good, n + 1), StatusCode::kCorrupt);  // vertex count differs from the base's
  EXPECT_NE(code(*good, 0, 4), StatusCode::kOk);        // bone count differs
  for (float step : {0.0f, -1e-3f, 2.0f, std::nanf(""), INFINITY}) {
    auto bytes = *good;
    byte_codec::store(bytes.data() + 8, step);
    EXPECT_EQ(code(bytes), StatusCode::kCorrupt) << step;
  }
  auto huge = *good;  // transforms_bytes past the end
  byte_codec::store_u32(huge.data() + 12, 0xFFFFFF00u);
  EXPECT_EQ(code(huge), StatusCode::kParseError);
  auto pivot = *good;  // a NaN pivot: the first pivot follows the transform record
  const std::uint32_t t = byte_codec::load_u32(pivot.data() + 12);
  byte_codec::store(pivot.data() + 16 + t, std::nanf(""));
  EXPECT_EQ(code(pivot), StatusCode::kCorrupt);
  for (std::size_t cut : {std::size_t(0), std::size_t(10), good->size() - 1}) {
    std::vector<std::uint8_t> bytes(good->begin(), good->begin() + std::ptrdiff_t(cut));
    EXPECT_EQ(code(bytes), StatusCode::kParseError) << cut;
  }
  auto tail = *good;  // bytes after the zstd frame
  tail.push_back(0);
  EXPECT_EQ(code(tail), StatusCode::kParseError);
  // A reserved byte of the transform record: rejected in a 2.0 file, ignored in a newer minor's.
  auto reserved = *good;
  reserved[16 + 1] = 1;
  EXPECT_EQ(code(reserved), StatusCode::kParseError);
  EXPECT_TRUE(parse_derived_keyframe(reserved, n, 3, b.triangles, format::Reserved::kIgnore).ok());
}

TEST(DerivedKeyframe, BaseIsReadFromThePrefixWhateverItsValue) {
  std::vector<std::uint8_t> prefix(kDerivedPrefixBytes, 0);
  byte_codec::store_u32(prefix.data(), 0xFFFFFFFFu);  // a value (corrupt later), not "too short"
  EXPECT_EQ(derived_keyframe_base(prefix), std::optional<std::uint32_t>(0xFFFFFFFFu));
  prefix.pop_back();
  EXPECT_FALSE(derived_keyframe_base(prefix).has_value());
}

}  // namespace
}  // namespace t3dv
