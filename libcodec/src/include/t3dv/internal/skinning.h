// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Linear blend skinning of a keyframe by its nodes (bones), as the decoder evaluates it.
// Weights are integers summing to 2^15 per vertex, indexed by the keyframe's *decoded* vertices
// (after the Draco round trip), at most four bones per vertex; the arithmetic is bit-exact
// float32 in the order spec/t3dv-format.md states.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/format.h"
#include "t3dv/internal/rigid_transform.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// The SKIN chunk's weight precision (spec/t3dv-format.md §7.2), as the skinning math uses it.
inline constexpr int kSkinWeightBits = int(format::kSkinWeightBits);
inline constexpr std::uint32_t kSkinWeightSum = 1u << kSkinWeightBits;
inline constexpr int kMaxBonesPerVertex = 4;

/// Bones and weights of every vertex of one keyframe.
struct SkinBinding {
  std::vector<Vec3f> bone_pivots;  ///< rest centroid of each bone (node) — transforms pivot here
  /// Per vertex: bone ids (< bone_pivots.size()) and weights summing to kSkinWeightSum. Unused
  /// slots have weight 0 (their bone id must still be valid; use the first slot's).
  std::vector<std::array<std::uint16_t, kMaxBonesPerVertex>> bones;
  std::vector<std::array<std::uint16_t, kMaxBonesPerVertex>> weights;
  std::size_t vertex_count() const { return bones.size(); }
  std::size_t bone_count() const { return bone_pivots.size(); }
};

/// Checks a binding against the keyframe it deforms: sizes agree with `vertex_count`, bone ids in
/// range, weights sum to kSkinWeightSum, pivots finite. Errors: kCorrupt naming the vertex.
Status validate_skin_binding(const SkinBinding& binding, std::size_t vertex_count);

/// p'_v = Σ_{k=0..3} (w_k / 2^15) · (M_{b_k} p_v), summed in slot order starting from slot 0's
/// term (all four slots always evaluated), with M p = ((m0·x + m1·y) + m2·z) + m3 per row.
/// Preconditions: validate_skin_binding succeeded; bones.size() == binding.bone_count();
/// rest.size() == out.size() == binding.vertex_count(). `out` may not alias `rest`.
void skin_positions(std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3f> out);

/// One vertex of that sum: vertex `v` of `binding`, at rest position `rest`, the same bits as
/// skin_positions gives it (for callers that skin a sample of the vertices).
/// Preconditions: validate_skin_binding succeeded; bones.size() == binding.bone_count();
/// v < binding.vertex_count().
Vec3f skin_position(const Vec3f& rest, const SkinBinding& binding, std::size_t v,
                    std::span<const BoneMatrix> bones);

/// A position padded to 16 bytes, (x, y, z, w); the decoder's working layout (one SIMD register
/// per vertex). w carries no meaning.
struct alignas(16) Vec3fPadded {
  float v[4];
};

/// out[v] = (positions[v].v[0], v[1], v[2]). Precondition: equal sizes.
void unpad_positions(std::span<const Vec3fPadded> positions, std::span<Vec3f> out);

/// A keyframe's binding rearranged once per keyframe load for the per-frame skinning below:
/// vertices in blocks of four (the last V mod 4 go one by one), each block's slots of non-zero
/// weight compacted in slot order and padded with zero weights to the block's largest count,
/// weights converted to float, and the largest rest coordinate (the finiteness bound the
/// zero-slot skipping needs, computed once instead of per frame).
struct SkinPlan {
  struct Slot {
    std::uint16_t bone[4];
    float weight[4];  ///< float(w) · 2^-15, exact; 0 for padding
  };
  std::uint32_t vertex_count = 0;
  std::uint32_t block_count = 0;          ///< full blocks of four vertices
  float rest_max = 0.0f;                  ///< max |rest coordinate|, +inf if one is not finite
  std::vector<std::uint32_t> slot_begin;  ///< per block, then the end: index into `slots`
  std::vector<Slot> slots;
  std::size_t bytes() const;
};

/// Precondition: validate_skin_binding(binding, rest.size()) succeeded.
SkinPlan make_skin_plan(std::span<const Vec3f> rest, const SkinBinding& binding);

/// The same bits as skin_positions(rest, binding, bones, out) (the sum of §2 of
/// spec/reconstruction.md), four vertices at a time, written to out[v].v[0..2] (w = 0).
/// Preconditions: `plan` = make_skin_plan(rest, binding); bones.size() == binding.bone_count();
/// out.size() == rest.size().
void skin_positions(const SkinPlan& plan, std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3fPadded> out);

}  // namespace t3dv
