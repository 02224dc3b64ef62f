// Bit-exact float32 arithmetic: every expression below is written in the evaluation order the
// spec states, with explicit parentheses; the build disables FMA contraction.
#include "t3dv/internal/rigid_transform.h"

#include <cmath>

namespace t3dv {
namespace {

constexpr std::uint32_t kMaxComponent = (1u << kRotationComponentBits) - 1u;
// float32(1/√2) and float32(√2 / (2^15 − 1)), written as exact float literals.
constexpr float kHalfSqrt2 = 0.707106769084930419921875f;
constexpr float kStep = 4.315968908485956490039825439453125e-05f;

float component(const Quat& q, int i) {
  switch (i) {
    case 0:
      return q.w;
    case 1:
      return q.x;
    case 2:
      return q.y;
    default:
      return q.z;
  }
}

void set_component(Quat& q, int i, float v) {
  switch (i) {
    case 0:
      q.w = v;
      break;
    case 1:
      q.x = v;
      break;
    case 2:
      q.y = v;
      break;
    default:
      q.z = v;
      break;
  }
}

}  // namespace

Quat normalized(const Quat& q) {
  const float n = std::sqrt(((q.w * q.w + q.x * q.x) + q.y * q.y) + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

std::uint64_t quantize_rotation(const Quat& input) {
  const Quat q = normalized(input);
  int largest = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::fabs(component(q, i)) > std::fabs(component(q, largest))) largest = i;
  }
  const float sign = component(q, largest) < 0.0f ? -1.0f : 1.0f;
  std::uint64_t bits = std::uint64_t(largest) << (3 * kRotationComponentBits);
  int slot = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double c = double(sign * component(q, i));
    double k = std::round((c + double(kHalfSqrt2)) / double(kStep));
    k = std::fmin(std::fmax(k, 0.0), double(kMaxComponent));
    bits |= std::uint64_t(k) << (slot * kRotationComponentBits);
    --slot;
  }
  return bits;
}

bool rotation_bits_valid(std::uint64_t bits) {
  return (bits >> (3 * kRotationComponentBits + 2)) == 0;
}

Quat dequantize_rotation(std::uint64_t bits) {
  const int largest = int((bits >> (3 * kRotationComponentBits)) & 3u);
  Quat q{0, 0, 0, 0};
  float sum = 0.0f;
  int slot = 2;
  float c[3];
  for (int j = 0; j < 3; ++j) {
    const std::uint32_t k = std::uint32_t(bits >> (slot * kRotationComponentBits)) & kMaxComponent;
    c[j] = float(k) * kStep - kHalfSqrt2;
    --slot;
  }
  sum = (c[0] * c[0] + c[1] * c[1]) + c[2] * c[2];
  int j = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    set_component(q, i, c[j++]);
  }
  const float rest = 1.0f - sum;
  set_component(q, largest, std::sqrt(rest > 0.0f ? rest : 0.0f));
  return q;
}

Quat slerp(const Quat& a, const Quat& b0, float t) {
  float dot = ((a.w * b0.w + a.x * b0.x) + a.y * b0.y) + a.z * b0.z;
  Quat b = b0;
  if (dot < 0.0f) {
    b = {-b0.w, -b0.x, -b0.y, -b0.z};
    dot = -dot;
  }
  if (dot > 1.0f) dot = 1.0f;
  // f(s) = sin(sθ)/sin θ as a series in (x − 1), x = cos θ; coefficients by recurrence, summed
  // by Horner from the highest term down.
  const float xm1 = dot - 1.0f;
  auto weight = [xm1](float s) {
    constexpr int kTerms = 24;
    float coeff[kTerms];
    coeff[0] = s;
    const float s2 = s * s;
    for (int i = 1; i < kTerms; ++i) {
      const float fi = float(i);
      coeff[i] = coeff[i - 1] * ((s2 - fi * fi) / (fi * (2.0f * fi + 1.0f)));
    }
    float acc = coeff[kTerms - 1];
    for (int i = kTerms - 2; i >= 0; --i) acc = acc * xm1 + coeff[i];
    return acc;
  };
  const float wa = weight(1.0f - t);
  const float wb = weight(t);
  const Quat r{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
  return normalized(r);
}

float interpolation_parameter(std::uint32_t i, std::uint32_t a, std::uint32_t b) {
  return float(i - a) / float(b - a);
}

void interpolate_transforms(const std::vector<RigidTransform>& a,
                            const std::vector<RigidTransform>& b, float t,
                            std::vector<RigidTransform>& out) {
  const float s = 1.0f - t;
  out.resize(a.size());
  for (std::size_t n = 0; n < out.size(); ++n) {
    out[n].rotation = slerp(a[n].rotation, b[n].rotation, t);
    for (int c = 0; c < 3; ++c)
      out[n].translation[c] = s * a[n].translation[c] + t * b[n].translation[c];
  }
}

Quat quat_from_eigen(const Eigen::Quaternionf& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

Eigen::Quaternionf quat_to_eigen(const Quat& q) {
  return Eigen::Quaternionf(q.w, q.x, q.y, q.z);
}

BoneMatrix bone_matrix(const RigidTransform& tr, const Vec3f& pivot) {
  const Quat& q = tr.rotation;
  const float x2 = q.x + q.x, y2 = q.y + q.y, z2 = q.z + q.z;
  const float xx = q.x * x2, xy = q.x * y2, xz = q.x * z2;
  const float yy = q.y * y2, yz = q.y * z2, zz = q.z * z2;
  const float wx = q.w * x2, wy = q.w * y2, wz = q.w * z2;
  BoneMatrix b;
  float* m = b.m;
  m[0] = 1.0f - (yy + zz);
  m[1] = xy - wz;
  m[2] = xz + wy;
  m[4] = xy + wz;
  m[5] = 1.0f - (xx + zz);
  m[6] = yz - wx;
  m[8] = xz - wy;
  m[9] = yz + wx;
  m[10] = 1.0f - (xx + yy);
  for (int r = 0; r < 3; ++r) {
    const float* row = m + 4 * r;
    const float rc = (row[0] * pivot.x() + row[1] * pivot.y()) + row[2] * pivot.z();
    m[4 * r + 3] = (pivot[r] + tr.translation[r]) - rc;
  }
  return b;
}

}  // namespace t3dv
