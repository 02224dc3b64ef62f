// The writers of the SKIN, XFRM and RESD layouts (spec/t3dv-format.md §7.2–7.4; the parsers are
// in payloads.cpp). Encoder side: part of t3dv::codec, not of the decoder library.
#include <zstd.h>

#include <cmath>
#include <string>

#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/derived_keyframe.h"

namespace t3dv {

using namespace byte_codec;
namespace f = format;

namespace {

constexpr int kSkinZstdLevel = 19;
constexpr int kRecordZstdLevel = 12;

Result<std::vector<std::uint8_t>> zstd_pack(std::span<const std::uint8_t> raw, int level) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  if (ZSTD_isError(n)) return internal_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::uint16_t zigzag(std::int32_t v) {
  return std::uint16_t((std::uint32_t(v) << 1) ^ std::uint32_t(v >> 31));
}

// The two byte planes (low, high) of zigzag-coded values, zstd packed.
Result<std::vector<std::uint8_t>> pack_values(std::span<const std::int32_t> values,
                                              const char* what) {
  const std::size_t n = values.size();
  std::vector<std::uint8_t> raw(2 * n);
  for (std::size_t v = 0; v < n; ++v) {
    if (std::abs(values[v]) > f::kResidualMaxUnits)
      return invalid_argument(std::string("residual value out of range at ") + what + " " +
                              std::to_string(v));
    const std::uint16_t z = zigzag(values[v]);
    raw[v] = std::uint8_t(z & 0xFF);
    raw[n + v] = std::uint8_t(z >> 8);
  }
  return zstd_pack(raw, kRecordZstdLevel);
}

}  // namespace

// --- SKIN ----------------------------------------------------------------------------------------

Result<std::vector<std::uint8_t>> encode_skin_chunk(const SkinBinding& b) {
  if (Status s = validate_skin_binding(b, b.vertex_count()); !s.ok())
    return invalid_argument(s.message());
  if (b.bone_count() == 0 || b.bone_count() > f::BaselineProfile::max_bones)
    return invalid_argument("skin binding with " + std::to_string(b.bone_count()) + " bones (1.." +
                            std::to_string(f::BaselineProfile::max_bones) + " allowed)");
  const std::size_t n = b.vertex_count();
  // Slot 0's weight is implied (2^15 minus the others): 10 planes instead of 12, 39 % fewer
  // bytes on the sample's keyframes.
  std::vector<std::uint8_t> raw(f::kSkinPlanes * n);
  for (std::size_t v = 0; v < n; ++v) {
    for (int k = 0; k < kMaxBonesPerVertex; ++k) raw[k * n + v] = std::uint8_t(b.bones[v][k]);
    for (int k = 1; k < kMaxBonesPerVertex; ++k) {
      raw[(3 + k) * n + v] = std::uint8_t(b.weights[v][k] & 0xFF);
      raw[(6 + k) * n + v] = std::uint8_t(b.weights[v][k] >> 8);
    }
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> packed, zstd_pack(raw, kSkinZstdLevel));
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.u32(std::uint32_t(b.bone_count()));
  w.u32(std::uint32_t(n));
  w.u32(f::kSkinWeightBits);
  w.u32(std::uint32_t(packed.size()));
  for (const Vec3f& p : b.bone_pivots) {
    w.f32(p.x());
    w.f32(p.y());
    w.f32(p.z());
  }
  w.bytes(packed);
  return out;
}

// --- XFRM ----------------------------------------------------------------------------------------

Result<TransformRecord> quantize_transforms(std::span<const RigidTransform> transforms,
                                            float step) {
  if (!(step > 0.0f) || !std::isfinite(step))
    return invalid_argument("translation step must be positive and finite");
  TransformRecord r;
  r.kind = f::kTransformStored;
  r.translation_step = step;
  r.rotations.reserve(transforms.size());
  r.translations.reserve(transforms.size());
  for (std::size_t i = 0; i < transforms.size(); ++i) {
    const RigidTransform& t = transforms[i];
    const Quat& q = t.rotation;
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) ||
        (q.w == 0 && q.x == 0 && q.y == 0 && q.z == 0) || !t.translation.allFinite())
      return invalid_argument("transform of bone " + std::to_string(i) + " is not finite");
    r.rotations.push_back(quantize_rotation(q));
    std::array<std::int32_t, 3> k{};
    for (int c = 0; c < 3; ++c) {
      const double u = std::nearbyint(double(t.translation[c]) / double(step));
      if (std::abs(u) > 2147483647.0)
        return invalid_argument("translation of bone " + std::to_string(i) +
                                " is out of range for its step");
      k[c] = std::int32_t(u);
    }
    r.translations.push_back(k);
  }
  return r;
}

Result<std::vector<std::uint8_t>> encode_transform_record(const TransformRecord& r) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  if (r.kind == f::kTransformInterpolated) {
    if (!r.from.valid() || !r.to.valid() || !(r.from < r.to))
      return invalid_argument("interpolated transform record needs anchors from < to");
    w.u32(f::kTransformInterpolated);
    w.u32(r.from.value());
    w.u32(r.to.value());
    w.u32(0);
    return out;
  }
  if (r.kind != f::kTransformStored) return invalid_argument("unknown transform record kind");
  if (r.rotations.size() != r.translations.size() || r.rotations.empty())
    return invalid_argument("transform record: rotation and translation counts differ or zero");
  if (!(r.translation_step > 0.0f) || !std::isfinite(r.translation_step))
    return invalid_argument("transform record: step must be positive and finite");
  std::vector<std::uint8_t> raw;
  raw.reserve(f::kTransformBoneBytes * r.rotations.size());
  ByteWriter rw(raw);
  for (std::size_t i = 0; i < r.rotations.size(); ++i) {
    if (!rotation_bits_valid(r.rotations[i]))
      return invalid_argument("transform record: invalid rotation code");
    for (int b = 0; b < 6; ++b) raw.push_back(std::uint8_t(r.rotations[i] >> (8 * b)));
    for (int c = 0; c < 3; ++c) rw.u32(std::uint32_t(r.translations[i][c]));
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> packed, zstd_pack(raw, kRecordZstdLevel));
  w.u32(f::kTransformStored);
  w.u32(std::uint32_t(r.rotations.size()));
  w.f32(r.translation_step);
  w.u32(std::uint32_t(packed.size()));
  w.bytes(packed);
  return out;
}

// --- RESD ----------------------------------------------------------------------------------------

Result<std::vector<std::uint8_t>> encode_residual_record(const ResidualRecord& r) {
  if (r.kind != f::kResidualIntra && r.kind != f::kResidualPredicted)
    return invalid_argument("unknown residual record kind");
  if (r.kind == f::kResidualPredicted && !r.base.valid())
    return invalid_argument("predicted residual record without a base frame");
  if (!(r.step > 0.0f) || !std::isfinite(r.step))
    return invalid_argument("residual step must be positive and finite");
  if (r.subdivision > f::kMaxSubdivisionLevel)
    return invalid_argument("subdivision level above " + std::to_string(f::kMaxSubdivisionLevel));
  if (r.subdivision && (!(r.midpoint_step > 0.0f) || !std::isfinite(r.midpoint_step)))
    return invalid_argument("midpoint step must be positive and finite");
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> packed, pack_values(r.values, "vertex"));
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.u32(std::uint32_t(r.kind) | std::uint32_t(r.subdivision) << 8);
  w.u32(std::uint32_t(r.values.size()));
  w.f32(r.step);
  w.u32(r.kind == f::kResidualPredicted ? r.base.value() : f::kNone);
  w.u32(std::uint32_t(packed.size()));
  w.u32(0);
  w.bytes(packed);
  if (r.subdivision) {
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> mid, pack_values(r.midpoints, "midpoint"));
    w.u32(std::uint32_t(r.midpoints.size()));
    w.f32(r.midpoint_step);
    w.u32(std::uint32_t(mid.size()));
    w.u32(0);
    w.bytes(mid);
  }
  return out;
}

// --- KDRV (format 2.0 draft, docs/format-2.md) -----------------------------------------------

Result<std::vector<std::uint8_t>> encode_derived_keyframe(
    const DerivedKeyframeRecord& r, std::span<const Triangle> base_triangles) {
  const std::size_t n = r.codes.size();
  if (!(r.step > 0.0f && r.step <= kDerivedMaxStep))
    return invalid_argument("derived keyframe: step " + std::to_string(r.step) + " is not in (0, " +
                            std::to_string(kDerivedMaxStep) + "]");
  for (const Triangle& t : base_triangles)
    for (std::uint32_t v : t)
      if (v >= n) return invalid_argument("derived keyframe: triangle index out of range");
  if (r.pivots.size() != r.transforms.bone_count())
    return invalid_argument("derived keyframe: " + std::to_string(r.pivots.size()) +
                            " pivots for " + std::to_string(r.transforms.bone_count()) + " bones");
  for (const Vec3f& p : r.pivots)
    if (!p.allFinite()) return invalid_argument("derived keyframe: a pivot is not finite");
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> transforms,
                        encode_transform_record(r.transforms));
  const LowerNeighbours lower = lower_neighbours(base_triangles, n);
  std::vector<std::uint8_t> raw(6 * n);
  for (std::size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) {
      const std::int32_t code = r.codes[v][c];
      if (code < -kDerivedMaxUnits || code > kDerivedMaxUnits)
        return invalid_argument("derived keyframe: code of vertex " + std::to_string(v) +
                                " out of range");
      const std::int64_t d =
          std::int64_t(code) - predicted_code(lower, r.codes, std::uint32_t(v), c);
      if (d < -32767 || d > 32767)
        return invalid_argument("derived keyframe: vertex " + std::to_string(v) +
                                " differs from its prediction by more than 32767 units");
      const std::uint16_t z = zigzag(std::int32_t(d));
      raw[std::size_t(2 * c) * n + v] = std::uint8_t(z & 0xFF);
      raw[std::size_t(2 * c + 1) * n + v] = std::uint8_t(z >> 8);
    }
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> packed, zstd_pack(raw, kSkinZstdLevel));
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.u32(r.base_keyframe);
  w.u32(std::uint32_t(n));
  w.f32(r.step);
  w.u32(std::uint32_t(transforms.size()));
  w.bytes(transforms);
  for (const Vec3f& p : r.pivots) {
    w.f32(p.x());
    w.f32(p.y());
    w.f32(p.z());
  }
  w.bytes(packed);
  return out;
}

}  // namespace t3dv
