// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Derived keyframes, format 2.0 (spec/t3dv-format-2.md, docs/format-2.md): a keyframe whose rest
// positions are an earlier keyframe's (its base) skinned to a new pose by a stored transform set,
// plus a quantised displacement. Its pivots are its own; everything else of it (the connectivity,
// UVs, submeshes, textures, bone ids and weights) is the base's, so it costs a transform record and
// a zstd frame of displacement codes instead of a Draco mesh and a SKIN. The decoder needs only
// skinning, the integer predictor and the float32 sum below; the encoder's search for the
// transforms and the displacement lives in src/encoder.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// A derived keyframe's record. codes[v][c] is vertex v's displacement along axis c in units of
/// `step` metres; |code| <= kDerivedMaxUnits (so that float(code) is exact).
struct DerivedKeyframeRecord {
  std::uint32_t base_keyframe = 0;  ///< the keyframe it is derived from (an earlier one)
  float step = 1e-3f;               ///< > 0, finite, <= kDerivedMaxStep
  /// A stored transform record (XFRM's layout) of the base's bones: the pose the base is
  /// skinned to, about the base's pivots.
  TransformRecord transforms;
  std::vector<Vec3f> pivots;  ///< the derived keyframe's bone pivots (finite), one per bone
  std::vector<std::array<std::int32_t, 3>> codes;
};

inline constexpr std::int32_t kDerivedMaxUnits = 1 << 24;
inline constexpr float kDerivedMaxStep = 1.0f;
/// The record's fixed prefix: base_keyframe u32, vertex_count u32, step f32, transforms_bytes
/// u32 (the size of the transform record that follows it).
inline constexpr std::size_t kDerivedPrefixBytes = 16;

/// The predictor's support, per vertex v: the vertices u < v sharing a triangle with v, sorted
/// and unique (compressed rows: neighbours[begin[v] .. begin[v + 1])).
struct LowerNeighbours {
  std::vector<std::uint32_t> begin;
  std::vector<std::uint32_t> neighbours;
};

/// Preconditions: every triangle index < vertex_count.
LowerNeighbours lower_neighbours(std::span<const Triangle> triangles, std::size_t vertex_count);

/// The prediction of vertex v's code on axis c: the rounded mean of its lower neighbours'
/// codes, floor((2·sum + n) / (2·n)), exact in 64-bit integers; 0 without neighbours.
/// Precondition: codes[u] is final for every lower neighbour u of v.
std::int32_t predicted_code(const LowerNeighbours& lower,
                            std::span<const std::array<std::int32_t, 3>> codes, std::uint32_t v,
                            int c);

/// The derived rest: the base's rest skinned by the record's transforms about the base's pivots
/// (skin_positions, bit-exact), then out[v][c] = skinned[v][c] + float(codes[v][c]) · step (a
/// float32 product, then a float32 sum). Preconditions: validate_skin_binding(base_skin,
/// base_rest.size()) succeeded; the record's transforms have base_skin.bone_count() bones;
/// codes.size() == base_rest.size() == out.size(); `out` does not alias `base_rest`.
void derived_rest(std::span<const Vec3f> base_rest, const SkinBinding& base_skin,
                  const DerivedKeyframeRecord& record, std::span<Vec3f> out);

/// The record's base keyframe, read from its prefix without checking the record (the decoder
/// needs the base's triangles to parse it); none when the prefix is too short. Every u32 is a
/// value here, 2^32 − 1 included (a base that is not below its keyframe is corrupt).
std::optional<std::uint32_t> derived_keyframe_base(std::span<const std::uint8_t> bytes);

/// Lays out a record for a base of `base_triangles`: the prefix, the transform record, the
/// pivots (f32 x, y, z each), then one zstd frame of six planes (x low, x high, y low, y high,
/// z low, z high bytes) of the zigzag-coded differences between each code and its prediction.
/// Errors: kInvalidArgument (step not in (0, kDerivedMaxStep], pivots not one finite point per
/// bone, a code beyond ±kDerivedMaxUnits, a difference beyond ±32767, a triangle index out of
/// range), encode_transform_record's.
Result<std::vector<std::uint8_t>> encode_derived_keyframe(const DerivedKeyframeRecord& record,
                                                          std::span<const Triangle> base_triangles);

/// Parses a record whose base has `base_vertex_count` vertices, `base_bone_count` bones and
/// `base_triangles`. Errors: kParseError (sizes, the zstd frame), kCorrupt (vertex count
/// differs from the base's, step not in (0, kDerivedMaxStep], a non-finite pivot, a code beyond
/// ±kDerivedMaxUnits), parse_transform_record's (bone count differs, not a stored record).
/// `reserved` is the file's rule for the transform record's reserved bytes (format::
/// reserved_rule of its minor version: a newer minor's are ignored).
Result<DerivedKeyframeRecord> parse_derived_keyframe(
    std::span<const std::uint8_t> bytes, std::uint32_t base_vertex_count,
    std::uint32_t base_bone_count, std::span<const Triangle> base_triangles,
    format::Reserved reserved = format::Reserved::kReject);

}  // namespace t3dv
