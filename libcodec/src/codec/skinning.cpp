#include "t3dv/skinning.h"

#include <string>

namespace t3dv {

Status validate_skin_binding(const SkinBinding& b, std::size_t vertex_count) {
  if (b.bones.size() != vertex_count || b.weights.size() != vertex_count) {
    return corrupt("skin binding has " + std::to_string(b.bones.size()) + " bone rows and " +
                   std::to_string(b.weights.size()) + " weight rows for " +
                   std::to_string(vertex_count) + " vertices");
  }
  for (std::size_t i = 0; i < b.bone_pivots.size(); ++i) {
    if (!b.bone_pivots[i].allFinite()) {
      return corrupt("skin binding: pivot of bone " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    std::uint32_t sum = 0;
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      if (b.bones[v][k] >= b.bone_pivots.size()) {
        return corrupt("skin binding: vertex " + std::to_string(v) + " references bone " +
                       std::to_string(b.bones[v][k]) + " of " +
                       std::to_string(b.bone_pivots.size()));
      }
      sum += b.weights[v][k];
    }
    if (sum != kSkinWeightSum) {
      return corrupt("skin binding: weights of vertex " + std::to_string(v) + " sum to " +
                     std::to_string(sum) + ", not " + std::to_string(kSkinWeightSum));
    }
  }
  return {};
}

void skin_positions(std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3f> out) {
  constexpr float kScale = 1.0f / float(kSkinWeightSum);  // exact: a power of two
  const std::size_t n = rest.size();
  for (std::size_t v = 0; v < n; ++v) {
    const float x = rest[v].x(), y = rest[v].y(), z = rest[v].z();
    const auto& ids = binding.bones[v];
    const auto& ws = binding.weights[v];
    float acc[3];
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      const float* m = bones[ids[k]].m;
      const float w = float(ws[k]) * kScale;
      for (int r = 0; r < 3; ++r) {
        const float* row = m + 4 * r;
        const float p = ((row[0] * x + row[1] * y) + row[2] * z) + row[3];
        acc[r] = k == 0 ? w * p : acc[r] + w * p;
      }
    }
    out[v] = Vec3f(acc[0], acc[1], acc[2]);
  }
}

}  // namespace t3dv
