// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Node (bone) transforms as the decoder evaluates them: rotations as unit quaternions stored
// smallest-three quantised, translations on a stored step, and slerp for frames that are
// interpolated. Every function here is specified bit-exactly in float32 (spec/t3dv-format.md,
// "Reconstruction arithmetic"): the library is built without FMA contraction and evaluates the
// operations in the order the spec gives, so conforming decoders produce identical bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "t3dv/mesh.h"

namespace t3dv {

/// A unit quaternion, w + xi + yj + zk.
struct Quat {
  float w = 1.0f, x = 0.0f, y = 0.0f, z = 0.0f;
  friend bool operator==(const Quat&, const Quat&) = default;
};

/// The rigid motion of one node: p' = R(q) (p - pivot) + pivot + translation, where pivot is the
/// node's rest centroid (stored with the skin binding).
struct RigidTransform {
  Quat rotation;
  Vec3f translation = Vec3f::Zero();
};

/// Bits per quantised quaternion component (the three smallest). 2 + 3 * 15 = 47 bits per
/// rotation; step ≈ 4.3e-5 (≈ 0.0025° of rotation error at most).
inline constexpr int kRotationComponentBits = 15;

/// Smallest-three quantisation. The largest-magnitude component (lowest index on ties, order
/// w, x, y, z) is dropped and made non-negative by negating the whole quaternion (the
/// hemisphere rule); the other three, each in [-1/√2, 1/√2], are stored as
/// round((c + 1/√2) / √2 · (2^15 - 1)). Packed into the low 47 bits: bits 45..46 the dropped
/// index, then the three components in w, x, y, z order skipping the dropped one, first at
/// bits 30..44. Precondition: `q` has finite components, not all zero (it is normalised first).
std::uint64_t quantize_rotation(const Quat& q);

/// Exact inverse of the packing, then the float32 reconstruction of the spec:
/// c = float(k) · S − H with S = float32(√2 / (2^15 − 1)), H = float32(1/√2);
/// dropped = sqrt(max(0, 1 − ((a·a + b·b) + c·c))). Values with bits above 46 set, or a dropped
/// index > 3, are rejected by `rotation_bits_valid`.
Quat dequantize_rotation(std::uint64_t bits);
bool rotation_bits_valid(std::uint64_t bits);

/// Spherical linear interpolation between unit quaternions, t ∈ [0, 1], bit-exact: b is negated
/// when dot(a, b) < 0 (shortest arc); with x = dot, the weights sin((1−t)θ)/sin θ and
/// sin(tθ)/sin θ are evaluated by the series Σ_{i<24} c_i(s) (x − 1)^i with c_0 = s,
/// c_i = c_{i−1} · (s² − i²) / (i (2i + 1)) (Horner, float32, the order in the spec); the result is
/// normalised. Exact at t = 0 and t = 1 up to normalisation; accurate to ~1e-6 elsewhere.
Quat slerp(const Quat& a, const Quat& b, float t);

/// spec/reconstruction.md §3: the parameter of frame i between stored frames a < i < b,
/// float32(i − a) / float32(b − a).
float interpolation_parameter(std::uint32_t i, std::uint32_t a, std::uint32_t b);

/// spec/reconstruction.md §3: per node, slerp(a, b, t) of the rotations and (1 − t)·a + t·b of
/// the translations, in float32 in that order. `out` is resized to a.size(). Precondition:
/// a.size() == b.size(). The one implementation of the rule: the decoder, the encoder's
/// interpolation error and the skim transcoder's materialised frames all call it.
void interpolate_transforms(const std::vector<RigidTransform>& a,
                            const std::vector<RigidTransform>& b, float t,
                            std::vector<RigidTransform>& out);

/// Normalises in float32: q / sqrt(((w·w + x·x) + y·y) + z·z). Precondition: q non-zero.
Quat normalized(const Quat& q);

/// Conversions for encoder-side math (not part of the normative decode path).
Quat quat_from_eigen(const Eigen::Quaternionf& q);
Eigen::Quaternionf quat_to_eigen(const Quat& q);

/// A node transform as a 3×4 row-major matrix [R | T] with T = (pivot + t) − R·pivot, so that
/// p' = R·p + T. Evaluated exactly as the spec's "bone matrix" (float32, fixed order).
struct BoneMatrix {
  float m[12];
};
BoneMatrix bone_matrix(const RigidTransform& transform, const Vec3f& pivot);

}  // namespace t3dv
