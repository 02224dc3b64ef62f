// Linear blend skinning of a keyframe by its nodes (bones), as the decoder evaluates it.
// Weights are integers summing to 2^15 per vertex, indexed by the keyframe's *decoded* vertices
// (after the Draco round trip), at most four bones per vertex; the arithmetic is bit-exact
// float32 in the order spec/t3dv-format.md states.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/mesh.h"
#include "t3dv/rigid_transform.h"
#include "t3dv/status.h"

namespace t3dv {

inline constexpr int kSkinWeightBits = 15;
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

}  // namespace t3dv
