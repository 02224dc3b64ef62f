// SKIN / XFRM / RESD layouts and the residual arithmetic: round trips, the checks a parser of
// untrusted bytes must make, and the weld-class normal properties the decoder relies on.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <random>

#include "shapes.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/residual.h"

namespace t3dv {
namespace {

SkinBinding random_binding(std::uint32_t vertices, std::uint32_t bones, std::uint32_t seed) {
  std::mt19937 rng(seed);
  SkinBinding b;
  for (std::uint32_t i = 0; i < bones; ++i) b.bone_pivots.push_back(Vec3f(float(i), 0.5f, -1.0f));
  b.bones.resize(vertices);
  b.weights.resize(vertices);
  for (std::uint32_t v = 0; v < vertices; ++v) {
    std::uint32_t left = kSkinWeightSum;
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      b.bones[v][k] = std::uint16_t(rng() % bones);
      const std::uint32_t w = k == kMaxBonesPerVertex - 1 ? left : rng() % (left + 1);
      b.weights[v][k] = std::uint16_t(w);
      left -= w;
    }
  }
  return b;
}

TEST(SkinChunk, RoundTripsExactly) {
  const SkinBinding b = random_binding(1000, 40, 1);
  auto bytes = encode_skin_chunk(b);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  auto back = parse_skin_chunk(*bytes, 1000);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->bones, b.bones);
  EXPECT_EQ(back->weights, b.weights);
  ASSERT_EQ(back->bone_pivots.size(), b.bone_pivots.size());
  for (std::size_t i = 0; i < b.bone_pivots.size(); ++i)
    EXPECT_EQ(back->bone_pivots[i], b.bone_pivots[i]);
}

TEST(SkinChunk, RejectsWrongVertexCountAndBadContent) {
  const SkinBinding b = random_binding(200, 8, 2);
  auto bytes = encode_skin_chunk(b);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(parse_skin_chunk(*bytes, 201).status().code(), StatusCode::kCorrupt);
  DecoderLimits tight;
  tight.max_bones = 4;
  EXPECT_EQ(parse_skin_chunk(*bytes, 200, tight).status().code(), StatusCode::kLimitExceeded);
  // A NaN pivot.
  auto nan = *bytes;
  const float q = std::nanf("");
  std::memcpy(nan.data() + 16, &q, 4);
  EXPECT_EQ(parse_skin_chunk(nan, 200).status().code(), StatusCode::kCorrupt);
  // Every truncation fails cleanly.
  for (std::size_t n = 0; n < bytes->size(); ++n) {
    std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + n);
    EXPECT_FALSE(parse_skin_chunk(cut, 200).ok()) << n;
  }
  // A bone id past the bone set or weights that do not sum: the encoder refuses them.
  SkinBinding bad = b;
  bad.bones[7][2] = 8;
  EXPECT_FALSE(encode_skin_chunk(bad).ok());
  bad = b;
  bad.weights[3][0] += 1;
  EXPECT_FALSE(encode_skin_chunk(bad).ok());
}

TEST(SkinChunk, FlippedBytesNeverCrash) {
  const SkinBinding b = random_binding(300, 12, 3);
  auto bytes = encode_skin_chunk(b);
  ASSERT_TRUE(bytes.ok());
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < bytes->size(); ++i) {
    auto m = *bytes;
    m[i] ^= 0x5A;
    auto r = parse_skin_chunk(m, 300);
    if (!r.ok()) {
      ++rejected;
    } else {
      EXPECT_TRUE(validate_skin_binding(*r, 300).ok()) << i;  // accepted only when valid
    }
  }
  EXPECT_GT(rejected, bytes->size() / 2);
}

std::vector<RigidTransform> random_transforms(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<RigidTransform> t(n);
  for (auto& x : t) {
    x.rotation = normalized(Quat{g(rng), g(rng), g(rng), g(rng)});
    x.translation = Vec3f(g(rng), g(rng), g(rng)) * 0.3f;
  }
  return t;
}

TEST(TransformRecord, StoredRoundTripAndQuantisationBound) {
  const auto t = random_transforms(60, 4);
  auto rec = quantize_transforms(t, 2e-5f);
  ASSERT_TRUE(rec.ok());
  auto bytes = encode_transform_record(*rec);
  ASSERT_TRUE(bytes.ok());
  auto back = parse_transform_record(*bytes, 60);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->rotations, rec->rotations);
  EXPECT_EQ(back->translations, rec->translations);
  const auto d = dequantize_transforms(*back);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_LE((d[i].translation - t[i].translation).cwiseAbs().maxCoeff(), 1.0001e-5f);
    const float dot =
        std::abs(d[i].rotation.w * t[i].rotation.w + d[i].rotation.x * t[i].rotation.x +
                 d[i].rotation.y * t[i].rotation.y + d[i].rotation.z * t[i].rotation.z);
    EXPECT_GE(dot, 0.9999998f);  // within a few float ulps of the same rotation
  }
  EXPECT_EQ(parse_transform_record(*bytes, 59).status().code(), StatusCode::kCorrupt);
  for (std::size_t n = 0; n < bytes->size(); ++n) {
    std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + n);
    EXPECT_FALSE(parse_transform_record(cut, 60).ok()) << n;
  }
}

TransformRecord interpolated(std::uint32_t from, std::uint32_t to) {
  TransformRecord r;
  r.kind = format::kTransformInterpolated;
  r.from = FrameIndex(from);
  r.to = FrameIndex(to);
  return r;
}

TEST(TransformRecord, InterpolatedAnchorsAndBadInput) {
  auto bytes = encode_transform_record(interpolated(3, 9));
  ASSERT_TRUE(bytes.ok());
  ASSERT_EQ(bytes->size(), format::kTransformInterpolatedBytes);
  auto back = parse_transform_record(*bytes, 17);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->from, FrameIndex(3));
  EXPECT_EQ(back->to, FrameIndex(9));
  auto swapped = *bytes;
  std::swap_ranges(swapped.begin() + 4, swapped.begin() + 8, swapped.begin() + 8);
  EXPECT_EQ(parse_transform_record(swapped, 17).status().code(), StatusCode::kCorrupt);
  auto kind = *bytes;
  kind[0] = 7;
  EXPECT_EQ(parse_transform_record(kind, 17).status().code(), StatusCode::kParseError);
  std::vector<RigidTransform> nan(1);
  nan[0].translation.x() = std::nanf("");
  EXPECT_FALSE(quantize_transforms(nan, 1e-4f).ok());
  std::vector<RigidTransform> far(1);
  far[0].translation.x() = 1e6f;
  EXPECT_FALSE(quantize_transforms(far, 1e-5f).ok());
}

TEST(ResidualRecord, RoundTripIntraAndPredicted) {
  std::mt19937 rng(5);
  ResidualRecord r;
  r.step = 1e-3f;
  for (int v = 0; v < 5000; ++v) r.values.push_back(int(rng() % 2001) - 1000);
  r.values[17] = 32767;
  r.values[18] = -32767;
  auto bytes = encode_residual_record(r);
  ASSERT_TRUE(bytes.ok());
  auto back = parse_residual_record(*bytes, 5000);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->values, r.values);
  EXPECT_EQ(back->kind, format::kResidualIntra);
  EXPECT_FALSE(back->base.valid());
  r.kind = format::kResidualPredicted;
  r.base = FrameIndex(41);
  bytes = encode_residual_record(r);
  ASSERT_TRUE(bytes.ok());
  back = parse_residual_record(*bytes, 5000);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->base, FrameIndex(41));
  EXPECT_EQ(parse_residual_record(*bytes, 4999).status().code(), StatusCode::kCorrupt);
  r.values[0] = 32768;
  EXPECT_FALSE(encode_residual_record(r).ok());
  r.values[0] = 0;
  r.base = FrameIndex::invalid();
  EXPECT_FALSE(encode_residual_record(r).ok());
}

TEST(Records, ReservedFieldsAreErrorsUnlessTheFileIsOfANewerMinor) {
  // spec/t3dv-format.md §1: rejected in a file the reader fully understands, ignored in a
  // newer-minor file (which may define them).
  EXPECT_EQ(format::reserved_rule(format::kVersionMinor), format::Reserved::kReject);
  EXPECT_EQ(format::reserved_rule(format::kVersionMinor + 1), format::Reserved::kIgnore);
  auto tb = encode_transform_record(interpolated(1, 4));
  ASSERT_TRUE(tb.ok());
  for (std::size_t at : {std::size_t(1), std::size_t(13)}) {
    auto b = *tb;
    b[at] = 0x5A;
    EXPECT_EQ(parse_transform_record(b, 3).status().code(), StatusCode::kParseError) << at;
    auto back = parse_transform_record(b, 3, format::Reserved::kIgnore);
    ASSERT_TRUE(back.ok()) << at;
    EXPECT_EQ(back->to, FrameIndex(4));
  }
  ResidualRecord r;
  r.step = 1e-3f;
  r.values = {1, -2, 3, 0};
  auto rb = encode_residual_record(r);
  ASSERT_TRUE(rb.ok());
  for (std::size_t at : {std::size_t(2), std::size_t(3), std::size_t(21)}) {
    auto b = *rb;
    b[at] = 0x5A;
    EXPECT_EQ(parse_residual_record(b, 4).status().code(), StatusCode::kParseError) << at;
    auto back = parse_residual_record(b, 4, 0, format::Reserved::kIgnore);
    ASSERT_TRUE(back.ok()) << at;
    EXPECT_EQ(back->values, r.values);
  }
  // Byte 1 is the subdivision level, not a reserved field: a level where subdivision is not
  // allowed stays an error in every minor.
  auto level = *rb;
  level[1] = 1;
  EXPECT_FALSE(parse_residual_record(level, 4, 0, format::Reserved::kIgnore).ok());
}

TEST(ResidualRecord, ZstdSizeMustMatchTheLayout) {
  ResidualRecord r;
  r.values.assign(100, 3);
  auto bytes = encode_residual_record(r);
  ASSERT_TRUE(bytes.ok());
  // Claim more vertices than the frame holds: the declared zstd size no longer matches.
  auto m = *bytes;
  m[4] = 101;
  EXPECT_FALSE(parse_residual_record(m, 101).ok());
  for (std::size_t i = 0; i < bytes->size(); ++i) {
    auto f = *bytes;
    f[i] ^= 0xFF;
    (void)parse_residual_record(f, 100);  // must not crash
  }
}

TEST(Residual, WeldClassesAreSmallestIdenticalPosition) {
  std::vector<Vec3f> p = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 0, 0), Vec3f(1, 0, 0),
                          Vec3f(-0.0f, 0, 0)};
  const auto w = weld_classes(p);
  EXPECT_EQ(w, (std::vector<std::uint32_t>{0, 1, 0, 1, 4}));  // -0 has other bits
}

TEST(Residual, NormalsAreUnitAndSeamCopiesAgree) {
  Mesh m = test::make_sphere(12, 24, 0.5f);
  // Split the mesh along a seam: duplicate every vertex used by the first half of the
  // triangles, as Draco does at UV seams.
  const std::size_t n = m.positions.size();
  for (std::size_t t = 0; t < m.triangles.size() / 2; ++t)
    for (auto& v : m.triangles[t]) {
      m.positions.push_back(m.positions[v]);
      v = std::uint32_t(m.positions.size() - 1);
    }
  const auto weld = weld_classes(m.positions);
  std::vector<Vec3f> normals(m.positions.size());
  weld_normals(m.positions, m.triangles, weld, normals);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    if (normals[v].squaredNorm() == 0) continue;  // unreferenced original vertices
    EXPECT_NEAR(normals[v].norm(), 1.0f, 1e-5f);
    EXPECT_EQ(normals[v], normals[weld[v]]);
    EXPECT_GT(normals[v].dot(m.positions[v].normalized()), 0.95f) << v;  // outward on a sphere
  }
  (void)n;
  // Displacing by +1 unit of 1 cm grows the sphere by 1 cm everywhere.
  std::vector<std::int32_t> r(m.positions.size(), 1);
  auto q = m.positions;
  apply_residual(q, normals, r, 0.01f);
  for (std::size_t v = 0; v < q.size(); ++v) {
    if (normals[v].squaredNorm() > 0) {
      EXPECT_NEAR(q[v].norm(), 0.51f, 1e-3f);
    }
  }
}

// The decoder's precomputed weld topology gives the reference normals bit for bit, also when
// the copies of a weld class are skinned apart (a third-party encoder may weight them
// differently), so face normals must use each corner's own position.
TEST(Residual, PrecomputedWeldTopologyMatchesTheReference) {
  Mesh m = test::make_sphere(10, 20, 0.5f);
  for (std::size_t t = 0; t < m.triangles.size(); t += 3)
    for (auto& v : m.triangles[t]) {
      m.positions.push_back(m.positions[v]);
      v = std::uint32_t(m.positions.size() - 1);
    }
  const auto weld = weld_classes(m.positions);
  const WeldTopology topology = weld_topology(m.triangles, weld);
  EXPECT_EQ(topology.roots.size() + topology.copies.size(), m.positions.size());
  auto moved = m.positions;
  for (std::size_t v = 0; v < moved.size(); ++v)
    if (weld[v] != v) moved[v] += Vec3f(0.01f, -0.02f, 0.005f) * float(v % 3);
  for (const auto* p : {&m.positions, &moved}) {
    std::vector<Vec3f> want(p->size()), got(p->size(), Vec3f(9, 9, 9));
    weld_normals(*p, m.triangles, weld, want);
    weld_normals(*p, m.triangles, topology, got);
    ASSERT_EQ(std::memcmp(want.data(), got.data(), want.size() * sizeof(Vec3f)), 0);
  }
}

TEST(Residual, WeldClassesOnALargeMeshMatchASort) {
  // Many exact duplicates (including -0 against +0) through the hash table's probing.
  std::vector<Vec3f> p;
  for (int i = 0; i < 20000; ++i) {
    const float x = float(i % 997) * 0.001f;
    p.push_back(Vec3f(i % 3 == 0 ? -0.0f : 0.0f, x, float(i % 5)));
  }
  const auto w = weld_classes(p);
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> first;
  for (std::uint32_t v = 0; v < p.size(); ++v) {
    std::array<std::uint32_t, 3> key;
    std::memcpy(key.data(), p[v].data(), 12);
    first.emplace(key, v);
    ASSERT_EQ(w[v], first.at(key)) << v;
  }
}

}  // namespace
}  // namespace t3dv
