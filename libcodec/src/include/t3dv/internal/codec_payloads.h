// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Byte layouts of the codec's chunks and records (spec/t3dv-format.md §7): SKIN (a keyframe's
// skin binding), XFRM records (a frame's node transforms, stored or interpolated) and RESD
// records (a frame's quantised residual displacements). Parsers take untrusted bytes: every
// count is checked against the expected size before anything is allocated, zstd frames must
// declare exactly the size the layout implies, and every value is range-checked.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/index.h"
#include "t3dv/internal/rigid_transform.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/status.h"

namespace t3dv {

// --- SKIN -------------------------------------------------------------------------------------

/// Lays out a SKIN payload. Errors: kInvalidArgument when the binding fails
/// validate_skin_binding, has no bones or more than 256 bones (ids are stored as u8).
Result<std::vector<std::uint8_t>> encode_skin_chunk(const SkinBinding& binding);

/// Parses a SKIN payload of a keyframe with `vertex_count` decoded vertices. Errors:
/// kParseError (sizes, reserved fields, zstd frame), kCorrupt (vertex count differs from the
/// keyframe's, bone id past the bone set, weights not summing to 2^15, non-finite pivot),
/// kLimitExceeded (bone count over limits.max_bones).
Result<SkinBinding> parse_skin_chunk(std::span<const std::uint8_t> payload,
                                     std::uint32_t vertex_count, const DecoderLimits& limits = {});

// --- XFRM records -----------------------------------------------------------------------------

/// One frame's transform record.
struct TransformRecord {
  std::uint8_t kind = format::kTransformStored;
  // kTransformStored: per bone, the 47-bit rotation code and the translation in units of
  // translation_step (> 0, finite).
  float translation_step = 1e-5f;
  std::vector<std::uint64_t> rotations;
  std::vector<std::array<std::int32_t, 3>> translations;
  // kTransformInterpolated: the stored frames this one lies between (from < frame < to).
  FrameIndex from;
  FrameIndex to;
  std::size_t bone_count() const { return rotations.size(); }
};

/// Quantises transforms into a stored record: rotations by quantize_rotation, translations to
/// the nearest multiple of `step`. Errors: kInvalidArgument (non-finite values, step <= 0, a
/// translation beyond the i32 range of units).
Result<TransformRecord> quantize_transforms(std::span<const RigidTransform> transforms, float step);
/// The decoded transforms of a stored record (rotation dequantized, translation = float(k) *
/// step per component, float32).
std::vector<RigidTransform> dequantize_transforms(const TransformRecord& record);
void dequantize_transforms(const TransformRecord& record, std::vector<RigidTransform>& out);

Result<std::vector<std::uint8_t>> encode_transform_record(const TransformRecord& record);
/// Parses a record for a keyframe with `bone_count` bones. Errors: kParseError (sizes, kind,
/// reserved fields, zstd), kCorrupt (bone count differs, rotation code invalid, step not
/// positive and finite, anchors not ordered). Reserved fields are ignored when `reserved` is
/// kIgnore (a newer-minor file).
Result<TransformRecord> parse_transform_record(
    std::span<const std::uint8_t> bytes, std::uint32_t bone_count,
    format::Reserved reserved = format::Reserved::kReject);

/// An interpolated transform record's anchors (from, to), read from its fixed prefix without
/// checking the record (parse_transform_record does): what a push stream needs to know before
/// the anchors' records arrive. Both invalid() when `bytes` is not 16 bytes of kind 1.
std::pair<FrameIndex, FrameIndex> interpolation_anchors(std::span<const std::uint8_t> bytes);

// --- RESD records -----------------------------------------------------------------------------

/// One frame's residual record: per keyframe vertex a signed value in units of `step`
/// (metres); for a predicted record, the value is added to base's decoded residual.
struct ResidualRecord {
  std::uint8_t kind = format::kResidualIntra;
  float step = 1e-3f;
  FrameIndex base;  ///< kResidualPredicted only
  std::vector<std::int32_t> values;
  /// Subdivision level (0 or 1): level 1 subdivides the frame's output
  /// (t3dv/internal/subdivision.h) and carries one value per midpoint in units of midpoint_step.
  /// The midpoint values are the frame's own (never added to the base frame's).
  std::uint8_t subdivision = 0;
  float midpoint_step = 0;
  std::vector<std::int32_t> midpoints;
};

/// Errors: kInvalidArgument (a value outside ±kResidualMaxUnits, step not positive and finite,
/// predicted without a base).
Result<std::vector<std::uint8_t>> encode_residual_record(const ResidualRecord& record);
/// Parses a record for a keyframe with `vertex_count` vertices. `max_midpoints` bounds the
/// midpoint count of a subdivided record before anything is allocated (the caller checks the
/// exact count against the keyframe's subdivision topology); 0 = subdivision not allowed (byte 1
/// must then be 0). Errors: kParseError, kCorrupt (vertex count
/// differs, bad step, a value outside ±kResidualMaxUnits, midpoints over max_midpoints).
/// The `max_midpoints` of parse_residual_record for a keyframe of `triangle_count` triangles:
/// 3·T (a weld edge per triangle side at most).
inline std::uint64_t residual_midpoint_bound(std::uint64_t triangle_count) {
  return 3 * triangle_count;
}

/// A predicted residual record's base frame, read from its fixed prefix without checking the
/// record (parse_residual_record does); invalid() for an intra record or a prefix too short.
FrameIndex residual_base(std::span<const std::uint8_t> bytes);

Result<ResidualRecord> parse_residual_record(std::span<const std::uint8_t> bytes,
                                             std::uint32_t vertex_count,
                                             std::uint64_t max_midpoints = 0,
                                             format::Reserved reserved = format::Reserved::kReject);

}  // namespace t3dv
