#include "t3dv/skinning.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace {

// The normative sum, all four slots (spec/t3dv-format.md).
inline void skin_vertex_reference(const float* rest, const std::uint16_t* ids,
                                  const std::uint16_t* ws, std::span<const BoneMatrix> bones,
                                  float* acc) {
  constexpr float kScale = 1.0f / float(kSkinWeightSum);  // exact: a power of two
  const float x = rest[0], y = rest[1], z = rest[2];
  for (int k = 0; k < kMaxBonesPerVertex; ++k) {
    const float* m = bones[ids[k]].m;
    const float w = float(ws[k]) * kScale;
    for (int r = 0; r < 3; ++r) {
      const float* row = m + 4 * r;
      const float p = ((row[0] * x + row[1] * y) + row[2] * z) + row[3];
      acc[r] = k == 0 ? w * p : acc[r] + w * p;
    }
  }
}

// Largest magnitude of a float array; infinity when any value is not finite.
float max_magnitude(const float* v, std::size_t n) {
  float m = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const float a = std::fabs(v[i]);
    if (!(a <= std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
    m = std::max(m, a);
  }
  return m;
}

}  // namespace

void skin_positions(std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3f> out) {
  constexpr float kScale = 1.0f / float(kSkinWeightSum);
  const std::size_t n = rest.size();
  // Fast path, bit-identical to the reference: a slot of weight 0 adds w·p = ±0, which leaves a
  // non-zero sum unchanged (and two sums that differ only in the sign of a zero stay so), so
  // skipping those slots gives the same value wherever the result is non-zero; zero results are
  // recomputed by the reference. It needs every skipped w·p to be ±0, not NaN, so it runs only
  // when all M p are finite: |M p| <= 3·|M|max·|p|max + |M|max, far below float max here.
  float matrix_max = 0.0f;
  for (const BoneMatrix& b : bones) matrix_max = std::max(matrix_max, max_magnitude(b.m, 12));
  const float rest_max = max_magnitude(rest.data()->data(), 3 * n);
  const bool finite = double(matrix_max) * (3.0 * double(rest_max) + 1.0) < 1e30;
  for (std::size_t v = 0; v < n; ++v) {
    const float* rp = rest[v].data();
    const std::uint16_t* ids = binding.bones[v].data();
    const std::uint16_t* ws = binding.weights[v].data();
    float acc[3];
    if (!finite) {
      skin_vertex_reference(rp, ids, ws, bones, acc);
      out[v] = Vec3f(acc[0], acc[1], acc[2]);
      continue;
    }
    const float x = rp[0], y = rp[1], z = rp[2];
    {
      const float* m = bones[ids[0]].m;
      const float w = float(ws[0]) * kScale;
      for (int r = 0; r < 3; ++r) {
        const float* row = m + 4 * r;
        acc[r] = w * (((row[0] * x + row[1] * y) + row[2] * z) + row[3]);
      }
    }
    for (int k = 1; k < kMaxBonesPerVertex; ++k) {
      if (ws[k] == 0) continue;
      const float* m = bones[ids[k]].m;
      const float w = float(ws[k]) * kScale;
      for (int r = 0; r < 3; ++r) {
        const float* row = m + 4 * r;
        acc[r] = acc[r] + w * (((row[0] * x + row[1] * y) + row[2] * z) + row[3]);
      }
    }
    if (acc[0] == 0.0f || acc[1] == 0.0f || acc[2] == 0.0f)
      skin_vertex_reference(rp, ids, ws, bones, acc);
    out[v] = Vec3f(acc[0], acc[1], acc[2]);
  }
}

}  // namespace t3dv
