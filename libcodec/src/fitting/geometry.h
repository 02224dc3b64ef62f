// Small geometric kernels of the fitting module (internal).
#pragma once

#include <cmath>

#include "t3dv/internal/rigid_transform.h"
#include "t3dv/mesh.h"

namespace t3dv::fitting_detail {

/// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection §5.1.5).
inline Vec3f closest_on_triangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float den = d1 - d3;
    return den > 0 ? Vec3f(a + (d1 / den) * ab) : a;
  }
  const Vec3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float den = d2 - d6;
    return den > 0 ? Vec3f(a + (d2 / den) * ac) : a;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float den = (d4 - d3) + (d5 - d6);
    return den > 0 ? Vec3f(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const float sum = va + vb + vc;
  if (!(sum > 0)) return a;  // degenerate triangle
  const float v = vb / sum, w = vc / sum;
  return a + ab * v + ac * w;
}

/// Parameter s of the crossing of the line o + s·d with triangle (a, b, c) (Möller–Trumbore),
/// accepting points within a relative `slack` outside the edges so that a line through a shared
/// edge is not lost between its two triangles. False when parallel or outside.
inline bool line_triangle(const Vec3f& o, const Vec3f& d, const Vec3f& a, const Vec3f& b,
                          const Vec3f& c, float slack, float& s) {
  const Vec3f e1 = b - a, e2 = c - a;
  const Vec3f pv = d.cross(e2);
  const float det = e1.dot(pv);
  if (!(std::fabs(det) > 1e-20f)) return false;
  const float inv = 1.0f / det;
  const Vec3f tv = o - a;
  const float u = tv.dot(pv) * inv;
  if (u < -slack || u > 1 + slack) return false;
  const Vec3f qv = tv.cross(e1);
  const float v = d.dot(qv) * inv;
  if (v < -slack || u + v > 1 + slack) return false;
  s = e2.dot(qv) * inv;
  return std::isfinite(s);
}

/// Rigid motion of a node about its pivot c: p' = R (p − c) + c + t, in double.
struct Motion {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  ///< translation of the pivot
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  ///< pivot
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return R * (p - c) + c + t; }
};

/// The same rigid motion of space expressed about another pivot.
inline Motion repivot(const Motion& m, const Eigen::Vector3d& pivot) {
  Motion r;
  r.R = m.R;
  r.c = pivot;
  r.t = m.apply(pivot) - pivot;
  return r;
}

inline Motion to_motion(const RigidTransform& t, const Vec3f& pivot) {
  Motion m;
  Eigen::Quaterniond q(double(t.rotation.w), double(t.rotation.x), double(t.rotation.y),
                       double(t.rotation.z));
  const double n = q.norm();
  if (n > 0)
    q.coeffs() /= n;
  else
    q = Eigen::Quaterniond::Identity();
  m.R = q.toRotationMatrix();
  m.t = t.translation.cast<double>();
  m.c = pivot.cast<double>();
  return m;
}

/// Unit quaternion (w ≥ 0 not required) and float translation of a motion.
inline RigidTransform to_transform(const Motion& m) {
  Eigen::Quaterniond q(m.R);
  q.normalize();
  RigidTransform t;
  t.rotation = normalized(Quat{float(q.w()), float(q.x()), float(q.y()), float(q.z())});
  t.translation = m.t.cast<float>();
  return t;
}

inline bool finite(const Vec3f& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace t3dv::fitting_detail
