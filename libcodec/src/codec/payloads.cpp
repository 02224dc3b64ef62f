// SKIN, XFRM and RESD layouts (spec/t3dv-format.md §7.2–7.4): the parsers (the writers are in
// payloads_write.cpp, t3dv::codec only). Planar byte layouts inside zstd
// frames: bone ids, weight bytes and residual bytes of neighbouring vertices (Draco's traversal
// order is spatially coherent) sit next to each other, which is what zstd compresses well.
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "t3dv/codec_hooks.h"
#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/derived_keyframe.h"

namespace t3dv {

using namespace byte_codec;
namespace f = format;

// SKIN stores bone ids as u8 planes (format.h), so the profile's bone bound must fit them.
static_assert(f::BaselineProfile::max_bones - 1 <= std::numeric_limits<std::uint8_t>::max());

namespace {

std::string at(std::uint64_t offset, const std::string& what) {
  return "byte " + std::to_string(offset) + ": " + what;
}

/// Decompresses a zstd frame that must declare and hold exactly `expected` bytes. The declared
/// size is checked before any allocation.
Result<std::vector<std::uint8_t>> zstd_unpack(std::span<const std::uint8_t> packed,
                                              std::uint64_t expected, std::uint64_t offset) {
  const ZstdFrameInfo info = codec_hooks().zstd_frame_info(packed);
  if (!info.valid) return parse_error(at(offset, "not a zstd frame"));
  if (!info.size_declared || info.content_bytes != expected) {
    return parse_error(
        at(offset, "zstd frame declares " +
                       (!info.size_declared ? std::string("no size")
                                            : std::to_string(info.content_bytes) + " bytes") +
                       ", the layout needs " + std::to_string(expected)));
  }
  if (info.frame_bytes != packed.size()) {
    return parse_error(at(offset, "zstd frame does not fill its " + std::to_string(packed.size()) +
                                      " bytes exactly"));
  }
  std::vector<std::uint8_t> out(expected);
  std::size_t n = 0;
  const Status s = codec_hooks().zstd_decompress(packed, out, n);
  if (!s.ok() || n != expected) {
    return parse_error(at(offset, std::string("zstd frame is damaged: ") +
                                      (!s.ok() ? s.message() : std::string("short output"))));
  }
  return out;
}

bool reserved_zero(std::span<const std::uint8_t> b, std::size_t from, std::size_t n) {
  for (std::size_t i = from; i < from + n; ++i)
    if (b[i] != 0) return false;
  return true;
}

std::int32_t unzigzag(std::uint16_t u) {
  return std::int32_t(u >> 1) ^ -std::int32_t(u & 1);
}

}  // namespace

// --- SKIN -------------------------------------------------------------------------------------

Result<SkinBinding> parse_skin_chunk(std::span<const std::uint8_t> p, std::uint32_t vertex_count,
                                     const DecoderLimits& limits) {
  if (p.size() < f::kSkinPrefixBytes)
    return parse_error(
        at(0, "SKIN payload of " + std::to_string(p.size()) + " bytes is shorter than its prefix"));
  ByteReader r(p);
  const std::uint32_t bones = r.u32();
  const std::uint32_t n = r.u32();
  const std::uint32_t weight_bits = r.u32();
  const std::uint32_t packed_bytes = r.u32();
  if (bones == 0) return corrupt(at(0, "SKIN has no bones"));
  if (bones > limits.max_bones || bones > f::BaselineProfile::max_bones)
    return limit_exceeded(
        at(0, "SKIN has " + std::to_string(bones) + " bones, limit " +
                  std::to_string(std::min(limits.max_bones, f::BaselineProfile::max_bones))));
  if (n != vertex_count)
    return corrupt(at(4, "SKIN binds " + std::to_string(n) + " vertices, its keyframe has " +
                             std::to_string(vertex_count)));
  if (weight_bits != f::kSkinWeightBits)
    return unsupported(at(8, "SKIN weight_bits " + std::to_string(weight_bits) + " (only " +
                                 std::to_string(f::kSkinWeightBits) + " is defined)"));
  const std::uint64_t pivots_end = f::kSkinPrefixBytes + 12ull * bones;
  if (std::uint64_t(p.size()) != pivots_end + packed_bytes)
    return parse_error(at(12, "SKIN payload of " + std::to_string(p.size()) +
                                  " bytes, its fields need " +
                                  std::to_string(pivots_end + packed_bytes)));
  SkinBinding b;
  b.bone_pivots.resize(bones);
  for (std::uint32_t i = 0; i < bones; ++i) {
    const float x = r.f32(), y = r.f32(), z = r.f32();
    b.bone_pivots[i] = Vec3f(x, y, z);
    if (!b.bone_pivots[i].allFinite())
      return corrupt(at(f::kSkinPrefixBytes + 12ull * i,
                        "pivot of bone " + std::to_string(i) + " is not finite"));
  }
  T3DV_ASSIGN_OR_RETURN(
      std::vector<std::uint8_t> raw,
      zstd_unpack(p.subspan(pivots_end), std::uint64_t(f::kSkinPlanes) * n, pivots_end));
  b.bones.resize(n);
  b.weights.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      const std::uint16_t id = raw[k * n + v];
      if (id >= bones)
        return corrupt("SKIN: vertex " + std::to_string(v) + " slot " + std::to_string(k) +
                       " references bone " + std::to_string(id) + " of " + std::to_string(bones));
      b.bones[v][k] = id;
    }
    std::uint32_t others = 0;
    for (int k = 1; k < kMaxBonesPerVertex; ++k) {
      const std::uint16_t wgt = std::uint16_t(raw[(3 + k) * n + v] | raw[(6 + k) * n + v] << 8);
      b.weights[v][k] = wgt;
      others += wgt;
    }
    if (others > kSkinWeightSum)
      return corrupt("SKIN: weights of vertex " + std::to_string(v) + " slots 1-3 sum to " +
                     std::to_string(others) + ", over " + std::to_string(kSkinWeightSum));
    b.weights[v][0] = std::uint16_t(kSkinWeightSum - others);
  }
  return b;
}

// --- XFRM -------------------------------------------------------------------------------------

void dequantize_transforms(const TransformRecord& record, std::vector<RigidTransform>& out) {
  out.resize(record.bone_count());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].rotation = dequantize_rotation(record.rotations[i]);
    for (int c = 0; c < 3; ++c)
      out[i].translation[c] = float(record.translations[i][c]) * record.translation_step;
  }
}

std::vector<RigidTransform> dequantize_transforms(const TransformRecord& record) {
  std::vector<RigidTransform> out;
  dequantize_transforms(record, out);
  return out;
}

std::pair<FrameIndex, FrameIndex> interpolation_anchors(std::span<const std::uint8_t> b) {
  if (b.size() != f::kTransformInterpolatedBytes || b[0] != f::kTransformInterpolated)
    return {FrameIndex::invalid(), FrameIndex::invalid()};
  ByteReader fr(b.subspan(4));
  const std::uint32_t from = fr.u32();
  return {FrameIndex(from), FrameIndex(fr.u32())};
}

FrameIndex residual_base(std::span<const std::uint8_t> b) {
  if (b.size() < f::kResidualPrefixBytes || b[0] != f::kResidualPredicted)
    return FrameIndex::invalid();
  const std::uint32_t base = ByteReader(b.subspan(12)).u32();
  return base == f::kNone ? FrameIndex::invalid() : FrameIndex(base);
}

Result<TransformRecord> parse_transform_record(std::span<const std::uint8_t> b,
                                               std::uint32_t bone_count, f::Reserved rule) {
  const bool reject = rule == f::Reserved::kReject;
  if (b.size() < 16)
    return parse_error(at(0, "transform record of " + std::to_string(b.size()) +
                                 " bytes is shorter than its 16-byte prefix"));
  TransformRecord r;
  r.kind = b[0];
  if (!reserved_zero(b, 1, 3) && reject) return parse_error(at(1, "reserved bytes not zero"));
  ByteReader fr(b.subspan(4));
  if (r.kind == f::kTransformInterpolated) {
    if (b.size() != f::kTransformInterpolatedBytes)
      return parse_error(
          at(0, "interpolated transform record of " + std::to_string(b.size()) + " bytes, not 16"));
    std::tie(r.from, r.to) = interpolation_anchors(b);
    fr.u64();  // the anchors
    if (fr.u32() != 0 && reject) return parse_error(at(12, "reserved field not zero"));
    if (!(r.from < r.to)) return corrupt(at(4, "interpolation anchors are not ordered"));
    return r;
  }
  if (r.kind != f::kTransformStored)
    return parse_error(at(0, "unknown transform record kind " + std::to_string(r.kind)));
  const std::uint32_t bones = fr.u32();
  r.translation_step = fr.f32();
  const std::uint32_t packed_bytes = fr.u32();
  if (bones != bone_count)
    return corrupt(at(4, "transform record has " + std::to_string(bones) +
                             " bones, its keyframe's skin has " + std::to_string(bone_count)));
  if (!(r.translation_step > 0.0f) || !std::isfinite(r.translation_step))
    return corrupt(at(8, "translation step is not positive and finite"));
  if (std::uint64_t(b.size()) != f::kTransformStoredPrefixBytes + packed_bytes)
    return parse_error(at(12, "transform record of " + std::to_string(b.size()) +
                                  " bytes, its fields need " +
                                  std::to_string(f::kTransformStoredPrefixBytes + packed_bytes)));
  T3DV_ASSIGN_OR_RETURN(
      std::vector<std::uint8_t> raw,
      zstd_unpack(b.subspan(f::kTransformStoredPrefixBytes), f::kTransformBoneBytes * bones,
                  f::kTransformStoredPrefixBytes));
  r.rotations.resize(bones);
  r.translations.resize(bones);
  for (std::uint32_t i = 0; i < bones; ++i) {
    const std::uint8_t* q = raw.data() + f::kTransformBoneBytes * i;
    std::uint64_t code = 0;
    for (int k = 0; k < 6; ++k) code |= std::uint64_t(q[k]) << (8 * k);
    if (!rotation_bits_valid(code))
      return corrupt("transform record: rotation code of bone " + std::to_string(i) +
                     " is invalid");
    r.rotations[i] = code;
    for (int c = 0; c < 3; ++c) r.translations[i][c] = std::int32_t(load_u32(q + 6 + 4 * c));
  }
  return r;
}

// --- RESD -------------------------------------------------------------------------------------

namespace {
Status unpack_values(std::span<const std::uint8_t> packed, std::uint32_t n, std::uint64_t offset,
                     const char* what, std::vector<std::int32_t>& out) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> raw, zstd_unpack(packed, 2ull * n, offset));
  out.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    const std::int32_t value = unzigzag(std::uint16_t(raw[v] | raw[n + v] << 8));
    if (std::abs(value) > f::kResidualMaxUnits)
      return corrupt(std::string("residual record: value of ") + what + " " + std::to_string(v) +
                     " out of range");
    out[v] = value;
  }
  return {};
}
}  // namespace

Result<ResidualRecord> parse_residual_record(std::span<const std::uint8_t> b,
                                             std::uint32_t vertex_count,
                                             std::uint64_t max_midpoints, f::Reserved rule) {
  const bool reject = rule == f::Reserved::kReject;
  if (b.size() < f::kResidualPrefixBytes)
    return parse_error(at(
        0, "residual record of " + std::to_string(b.size()) + " bytes is shorter than its prefix"));
  ResidualRecord r;
  r.kind = b[0];
  r.subdivision = b[1];
  if (max_midpoints == 0 && r.subdivision != 0)
    return parse_error(at(1, "subdivision level " + std::to_string(r.subdivision) +
                                 " where subdivision is not allowed"));
  if (r.subdivision > f::kMaxSubdivisionLevel)
    return parse_error(at(
        1, "subdivision level " + std::to_string(r.subdivision) + " (this reader knows 0 and 1)"));
  if (!reserved_zero(b, 2, 2) && reject) return parse_error(at(2, "reserved bytes not zero"));
  if (r.kind != f::kResidualIntra && r.kind != f::kResidualPredicted)
    return parse_error(at(0, "unknown residual record kind " + std::to_string(r.kind)));
  ByteReader fr(b.subspan(4));
  const std::uint32_t n = fr.u32();
  r.step = fr.f32();
  const std::uint32_t base = fr.u32();
  const std::uint32_t packed_bytes = fr.u32();
  const std::uint32_t reserved = fr.u32();
  if (n != vertex_count)
    return corrupt(at(4, "residual record has " + std::to_string(n) + " values, its keyframe has " +
                             std::to_string(vertex_count) + " vertices"));
  if (!(r.step > 0.0f) || !std::isfinite(r.step))
    return corrupt(at(8, "residual step is not positive and finite"));
  if (r.kind == f::kResidualIntra) {
    if (base != f::kNone) return corrupt(at(12, "intra residual record names a base frame"));
  } else {
    if (base == f::kNone) return corrupt(at(12, "predicted residual record has no base frame"));
    r.base = residual_base(b);
  }
  if (reserved != 0 && reject) return parse_error(at(20, "reserved field not zero"));
  const std::uint64_t vertex_end = f::kResidualPrefixBytes + std::uint64_t(packed_bytes);
  const std::uint64_t mid_start = vertex_end + f::kResidualMidpointPrefixBytes;
  if (r.subdivision == 0 ? std::uint64_t(b.size()) != vertex_end
                         : std::uint64_t(b.size()) < mid_start)
    return parse_error(at(16, "residual record of " + std::to_string(b.size()) +
                                  " bytes, its fields need " +
                                  std::to_string(r.subdivision ? mid_start : vertex_end)));
  T3DV_RETURN_IF_ERROR(unpack_values(b.subspan(f::kResidualPrefixBytes, packed_bytes), n,
                                     f::kResidualPrefixBytes, "vertex", r.values));
  if (r.subdivision == 0) return r;
  ByteReader mr(b.subspan(vertex_end));
  const std::uint32_t m = mr.u32();
  r.midpoint_step = mr.f32();
  const std::uint32_t mid_bytes = mr.u32();
  const std::uint32_t mid_reserved = mr.u32();
  if (m > max_midpoints)
    return corrupt(at(vertex_end, "residual record has " + std::to_string(m) +
                                      " midpoints, its keyframe at most " +
                                      std::to_string(max_midpoints)));
  if (!(r.midpoint_step > 0.0f) || !std::isfinite(r.midpoint_step))
    return corrupt(at(vertex_end + 4, "midpoint step is not positive and finite"));
  if (mid_reserved != 0 && reject)
    return parse_error(at(vertex_end + 12, "reserved field not zero"));
  if (std::uint64_t(b.size()) != mid_start + mid_bytes)
    return parse_error(at(vertex_end + 8, "residual record of " + std::to_string(b.size()) +
                                              " bytes, its fields need " +
                                              std::to_string(mid_start + mid_bytes)));
  T3DV_RETURN_IF_ERROR(unpack_values(b.subspan(mid_start), m, mid_start, "midpoint", r.midpoints));
  return r;
}

// --- KDRV (format 2.0 draft, docs/format-2.md) -----------------------------------------------

Result<DerivedKeyframeRecord> parse_derived_keyframe(std::span<const std::uint8_t> b,
                                                     std::uint32_t base_vertex_count,
                                                     std::uint32_t base_bone_count,
                                                     std::span<const Triangle> base_triangles,
                                                     f::Reserved reserved) {
  if (b.size() < kDerivedPrefixBytes)
    return parse_error(at(0, "derived keyframe of " + std::to_string(b.size()) +
                                 " bytes is shorter than its prefix"));
  DerivedKeyframeRecord r;
  r.base_keyframe = load_u32(b.data());
  const std::uint32_t n = load_u32(b.data() + 4);
  r.step = load_f32(b.data() + 8);
  const std::uint64_t transforms_bytes = load_u32(b.data() + 12);
  if (n != base_vertex_count)
    return corrupt("derived keyframe: " + std::to_string(n) + " vertices, its base has " +
                   std::to_string(base_vertex_count));
  if (!(r.step > 0.0f && r.step <= kDerivedMaxStep))
    return corrupt("derived keyframe: step " + std::to_string(r.step) + " is not in (0, " +
                   std::to_string(kDerivedMaxStep) + "]");
  const std::uint64_t pivots_at = kDerivedPrefixBytes + transforms_bytes;
  const std::uint64_t codes_at = pivots_at + 12ull * base_bone_count;
  if (codes_at > b.size())
    return parse_error(at(12, "transform record and pivots (" +
                                  std::to_string(codes_at - kDerivedPrefixBytes) +
                                  " bytes) run past the payload's end"));
  auto transforms = parse_transform_record(b.subspan(kDerivedPrefixBytes, transforms_bytes),
                                           base_bone_count, reserved);
  if (!transforms.ok()) return transforms.status().with_context("derived keyframe");
  if (transforms->kind != f::kTransformStored)
    return corrupt("derived keyframe: its transform record is not a stored one");
  r.transforms = std::move(transforms).value();
  r.pivots.resize(base_bone_count);
  for (std::uint32_t i = 0; i < base_bone_count; ++i) {
    for (int c = 0; c < 3; ++c) r.pivots[i][c] = load_f32(b.data() + pivots_at + 12 * i + 4 * c);
    if (!r.pivots[i].allFinite())
      return corrupt("derived keyframe: pivot of bone " + std::to_string(i) + " is not finite");
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> raw,
                        zstd_unpack(b.subspan(codes_at), 6ull * n, codes_at));
  const LowerNeighbours lower = lower_neighbours(base_triangles, n);
  r.codes.resize(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) {
      const std::size_t lo = std::size_t(2 * c) * n + v, hi = std::size_t(2 * c + 1) * n + v;
      const std::int64_t code = std::int64_t(predicted_code(lower, r.codes, v, c)) +
                                unzigzag(std::uint16_t(raw[lo] | raw[hi] << 8));
      if (code < -kDerivedMaxUnits || code > kDerivedMaxUnits)
        return corrupt("derived keyframe: code of vertex " + std::to_string(v) + " out of range");
      r.codes[v][c] = std::int32_t(code);
    }
  }
  return r;
}

}  // namespace t3dv
