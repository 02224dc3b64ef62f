#include "t3dv/internal/skinning.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "t3dv/internal/portability.h"

#if T3DV_SSE2
#include <emmintrin.h>
#endif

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

// Largest magnitude of the rest coordinates; infinity when one is not finite.
float max_magnitude(std::span<const Vec3f> rest) {
  float m = 0.0f;
  for (const Vec3f& p : rest) m = std::max(m, max_magnitude(p.data(), 3));
  return m;
}

// Whether the fast paths may skip zero-weight slots: every M p must be finite (then each
// skipped w·p is ±0, not NaN): |M p| <= 3·|M|max·|p|max + |M|max, far below float max here.
bool products_finite(std::span<const BoneMatrix> bones, float rest_max) {
  float matrix_max = 0.0f;
  for (const BoneMatrix& b : bones) matrix_max = std::max(matrix_max, max_magnitude(b.m, 12));
  return double(matrix_max) * (3.0 * double(rest_max) + 1.0) < 1e30;
}

// One vertex, zero-weight slots 1..3 skipped (see skin_positions); `finite` as above.
inline void skin_vertex_fast(const float* rp, const std::uint16_t* ids, const std::uint16_t* ws,
                             std::span<const BoneMatrix> bones, bool finite, float* acc) {
  constexpr float kScale = 1.0f / float(kSkinWeightSum);
  if (!finite) {
    skin_vertex_reference(rp, ids, ws, bones, acc);
    return;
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
}

}  // namespace

void skin_positions(std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3f> out) {
  // Fast path, bit-identical to the reference: a slot of weight 0 adds w·p = ±0, which leaves a
  // non-zero sum unchanged (and two sums that differ only in the sign of a zero stay so), so
  // skipping those slots gives the same value wherever the result is non-zero; zero results are
  // recomputed by the reference. It needs every skipped w·p to be ±0, not NaN, so it runs only
  // when all M p are finite (products_finite).
  const std::size_t n = rest.size();
  const bool finite = products_finite(bones, max_magnitude(rest));
  for (std::size_t v = 0; v < n; ++v) {
    float acc[3];
    skin_vertex_fast(rest[v].data(), binding.bones[v].data(), binding.weights[v].data(), bones,
                     finite, acc);
    out[v] = Vec3f(acc[0], acc[1], acc[2]);
  }
}

Vec3f skin_position(const Vec3f& rest, const SkinBinding& binding, std::size_t v,
                    std::span<const BoneMatrix> bones) {
  float acc[3];
  skin_vertex_reference(rest.data(), binding.bones[v].data(), binding.weights[v].data(), bones,
                        acc);
  return Vec3f(acc[0], acc[1], acc[2]);
}

std::size_t SkinPlan::bytes() const {
  return sizeof(SkinPlan) + slot_begin.size() * 4 + slots.size() * sizeof(Slot);
}

SkinPlan make_skin_plan(std::span<const Vec3f> rest, const SkinBinding& binding) {
  constexpr float kScale = 1.0f / float(kSkinWeightSum);
  SkinPlan plan;
  const std::size_t n = rest.size();
  plan.vertex_count = std::uint32_t(n);
  plan.block_count = std::uint32_t(n / 4);
  plan.rest_max = max_magnitude(rest);
  auto used_slots = [&](std::size_t v) {
    int c = 0;
    for (int k = 0; k < kMaxBonesPerVertex; ++k) c += binding.weights[v][k] != 0;
    return c;
  };
  // Sized exactly first (the plan stays cached with the keyframe).
  plan.slot_begin.resize(std::size_t(plan.block_count) + 1);
  std::uint32_t total = 0;
  for (std::uint32_t b = 0; b < plan.block_count; ++b) {
    plan.slot_begin[b] = total;
    int k_max = 0;
    for (int l = 0; l < 4; ++l) k_max = std::max(k_max, used_slots(4 * std::size_t(b) + l));
    total += std::uint32_t(k_max);
  }
  plan.slot_begin[plan.block_count] = total;
  plan.slots.resize(total);
  for (std::uint32_t b = 0; b < plan.block_count; ++b) {
    SkinPlan::Slot* slots = plan.slots.data() + plan.slot_begin[b];
    const std::uint32_t k_max = plan.slot_begin[b + 1] - plan.slot_begin[b];
    for (int l = 0; l < 4; ++l) {
      // The lane's non-zero slots in slot order (compacted), then padding: weight 0 on a valid
      // bone (the lane's first), i.e. a skipped ±0 term.
      const std::size_t v = 4 * std::size_t(b) + std::size_t(l);
      std::uint32_t j = 0;
      for (int k = 0; k < kMaxBonesPerVertex; ++k) {
        if (binding.weights[v][k] == 0) continue;
        slots[j].bone[l] = binding.bones[v][k];
        slots[j].weight[l] = float(binding.weights[v][k]) * kScale;
        ++j;
      }
      for (const std::uint16_t first = slots[0].bone[l]; j < k_max; ++j) {
        slots[j].bone[l] = first;
        slots[j].weight[l] = 0.0f;
      }
    }
  }
  return plan;
}

namespace {

// Four vertices of block b: acc[c][l] = coordinate c of lane l, by the compacted slots (the
// fast path's sum: non-zero slots in slot order). Returns a bit mask of the lanes with a zero
// coordinate (to be recomputed by the reference).
#if T3DV_SSE2
inline int skin_block(const SkinPlan& plan, std::uint32_t b, const Vec3f* rest,
                      const BoneMatrix* bones, Vec3fPadded* out) {
  // The block's rest positions, x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3, deinterleaved.
  const float* rp = rest[4 * std::size_t(b)].data();
  const __m128 r0 = _mm_loadu_ps(rp), r1 = _mm_loadu_ps(rp + 4), r2 = _mm_loadu_ps(rp + 8);
  const __m128 t = _mm_shuffle_ps(r1, r2, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
  const __m128 x = _mm_shuffle_ps(r0, t, _MM_SHUFFLE(2, 0, 3, 0));
  const __m128 y =
      _mm_shuffle_ps(_mm_shuffle_ps(r0, r1, _MM_SHUFFLE(0, 0, 1, 1)), t, _MM_SHUFFLE(3, 1, 2, 0));
  const __m128 z =
      _mm_shuffle_ps(_mm_shuffle_ps(r0, r1, _MM_SHUFFLE(1, 1, 2, 2)),
                     _mm_shuffle_ps(r2, r2, _MM_SHUFFLE(3, 0, 3, 0)), _MM_SHUFFLE(1, 0, 2, 0));
  __m128 acc[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  const std::uint32_t end = plan.slot_begin[b + 1];
  for (std::uint32_t j = plan.slot_begin[b]; j < end; ++j) {
    const SkinPlan::Slot& s = plan.slots[j];
    const __m128 w = _mm_loadu_ps(s.weight);
    const float* m0 = bones[s.bone[0]].m;
    const float* m1 = bones[s.bone[1]].m;
    const float* m2 = bones[s.bone[2]].m;
    const float* m3 = bones[s.bone[3]].m;
    const bool first = j == plan.slot_begin[b];
    // Neighbouring vertices often share a bone in a slot: then its rows are broadcast.
    std::uint64_t ids;
    std::memcpy(&ids, s.bone, 8);
    const bool uniform = ids == (ids & 0xFFFFu) * 0x0001000100010001ull;
    for (int r = 0; r < 3; ++r) {
      // Row r of the four lanes' matrices, transposed: c_i = element i of the row, per lane.
      __m128 c0, c1, c2, c3;
      if (uniform) {
        const __m128 row = _mm_loadu_ps(m0 + 4 * r);
        c0 = _mm_shuffle_ps(row, row, 0x00);
        c1 = _mm_shuffle_ps(row, row, 0x55);
        c2 = _mm_shuffle_ps(row, row, 0xAA);
        c3 = _mm_shuffle_ps(row, row, 0xFF);
      } else {
        c0 = _mm_loadu_ps(m0 + 4 * r);
        c1 = _mm_loadu_ps(m1 + 4 * r);
        c2 = _mm_loadu_ps(m2 + 4 * r);
        c3 = _mm_loadu_ps(m3 + 4 * r);
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
      }
      // ((m0·x + m1·y) + m2·z) + m3, then w·P, then acc + w·P: the scalar order, per lane.
      const __m128 p = _mm_add_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, x), _mm_mul_ps(c1, y)), _mm_mul_ps(c2, z)), c3);
      const __m128 wp = _mm_mul_ps(w, p);
      acc[r] = first ? wp : _mm_add_ps(acc[r], wp);
    }
  }
  const __m128 zero = _mm_setzero_ps();
  const int zero_lanes =
      _mm_movemask_ps(_mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(acc[0], zero), _mm_cmpeq_ps(acc[1], zero)),
                                _mm_cmpeq_ps(acc[2], zero)));
  __m128 q0 = acc[0], q1 = acc[1], q2 = acc[2], q3 = zero;
  _MM_TRANSPOSE4_PS(q0, q1, q2, q3);
  Vec3fPadded* o = out + 4 * std::size_t(b);
  _mm_store_ps(o[0].v, q0);
  _mm_store_ps(o[1].v, q1);
  _mm_store_ps(o[2].v, q2);
  _mm_store_ps(o[3].v, q3);
  return zero_lanes;
}
#else
inline int skin_block(const SkinPlan& plan, std::uint32_t b, const Vec3f* rest,
                      const BoneMatrix* bones, Vec3fPadded* out) {
  float rp[12];
  for (int l = 0; l < 4; ++l)
    for (int c = 0; c < 3; ++c) rp[4 * c + l] = rest[4 * std::size_t(b) + std::size_t(l)][c];
  float acc[3][4] = {};
  const std::uint32_t end = plan.slot_begin[b + 1];
  for (std::uint32_t j = plan.slot_begin[b]; j < end; ++j) {
    const SkinPlan::Slot& s = plan.slots[j];
    const bool first = j == plan.slot_begin[b];
    for (int l = 0; l < 4; ++l) {
      const float* m = bones[s.bone[l]].m;
      for (int r = 0; r < 3; ++r) {
        const float* row = m + 4 * r;
        const float p = ((row[0] * rp[l] + row[1] * rp[4 + l]) + row[2] * rp[8 + l]) + row[3];
        const float t = s.weight[l] * p;
        acc[r][l] = first ? t : acc[r][l] + t;
      }
    }
  }
  int zero_lanes = 0;
  for (int l = 0; l < 4; ++l) {
    Vec3fPadded& o = out[4 * std::size_t(b) + l];
    o = {{acc[0][l], acc[1][l], acc[2][l], 0.0f}};
    if (acc[0][l] == 0.0f || acc[1][l] == 0.0f || acc[2][l] == 0.0f) zero_lanes |= 1 << l;
  }
  return zero_lanes;
}
#endif

inline void store(Vec3fPadded& o, const float* acc) {
  o = {{acc[0], acc[1], acc[2], 0.0f}};
}

}  // namespace

void skin_positions(const SkinPlan& plan, std::span<const Vec3f> rest, const SkinBinding& binding,
                    std::span<const BoneMatrix> bones, std::span<Vec3fPadded> out) {
  const std::size_t n = rest.size();
  const bool finite = products_finite(bones, plan.rest_max);
  float acc[3];
  if (!finite) {
    for (std::size_t v = 0; v < n; ++v) {
      skin_vertex_reference(rest[v].data(), binding.bones[v].data(), binding.weights[v].data(),
                            bones, acc);
      store(out[v], acc);
    }
    return;
  }
  // The compacted blocks are the fast path of skin_positions (zero-weight slots skipped, the
  // first non-zero slot starting the sum), four lanes at a time: the same bits wherever the
  // result is non-zero; lanes with a zero coordinate are recomputed by the reference.
  for (std::uint32_t b = 0; b < plan.block_count; ++b) {
    const int zero_lanes = skin_block(plan, b, rest.data(), bones.data(), out.data());
    if (zero_lanes == 0) continue;
    for (int l = 0; l < 4; ++l) {
      if (!(zero_lanes & (1 << l))) continue;
      const std::size_t v = 4 * std::size_t(b) + std::size_t(l);
      skin_vertex_reference(rest[v].data(), binding.bones[v].data(), binding.weights[v].data(),
                            bones, acc);
      store(out[v], acc);
    }
  }
  for (std::size_t v = 4 * std::size_t(plan.block_count); v < n; ++v) {
    skin_vertex_fast(rest[v].data(), binding.bones[v].data(), binding.weights[v].data(), bones,
                     true, acc);
    store(out[v], acc);
  }
}

void unpad_positions(std::span<const Vec3fPadded> positions, std::span<Vec3f> out) {
  for (std::size_t v = 0; v < positions.size(); ++v) std::memcpy(out[v].data(), positions[v].v, 12);
}

}  // namespace t3dv
