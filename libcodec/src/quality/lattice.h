// The exact barycentric lattice of spec/conformance.md, shared by lattice_samples() and the
// voxelizer so that both produce bit-identical points.
#pragma once

#include <cmath>
#include <cstdint>

#include "t3dv/quality.h"

namespace t3dv::quality_detail {

/// Squared length with the operation order the spec fixes: (x·x + y·y) + z·z.
inline double squared_length(double x, double y, double z) {
  return (x * x + y * y) + z * z;
}

/// n = max(1, ceil(L / (voxel / 2))), L the longest edge; 0 when n > 2^31 or not finite.
inline std::uint64_t divisions(const Vec3d& a, const Vec3d& b, const Vec3d& c, double voxel) {
  const double ab = squared_length(b.x() - a.x(), b.y() - a.y(), b.z() - a.z());
  const double bc = squared_length(c.x() - b.x(), c.y() - b.y(), c.z() - b.z());
  const double ca = squared_length(a.x() - c.x(), a.y() - c.y(), a.z() - c.z());
  const double longest = std::sqrt(std::max(ab, std::max(bc, ca)));
  const double n = std::ceil(longest / (voxel / 2));
  if (!(n <= 2147483648.0)) return 0;  // also rejects NaN
  return n < 1 ? 1 : std::uint64_t(n);
}

/// Calls f(x, y, z) for p = (a + u·(b − a)) + v·(c − a), u = i/n, v = j/n, i + j <= n, with j
/// in the outer loop. `u_table` caches i/n for i = 0..n (resized and filled when n changes).
template <typename F>
inline void for_each_lattice_point(const Vec3d& a, const Vec3d& b, const Vec3d& c, std::uint64_t n,
                                   std::vector<double>& u_table, std::uint64_t& table_n, F&& f) {
  if (table_n != n) {
    u_table.resize(std::size_t(n) + 1);
    for (std::uint64_t i = 0; i <= n; ++i) u_table[std::size_t(i)] = double(i) / double(n);
    table_n = n;
  }
  const double e1x = b.x() - a.x(), e1y = b.y() - a.y(), e1z = b.z() - a.z();
  const double e2x = c.x() - a.x(), e2y = c.y() - a.y(), e2z = c.z() - a.z();
  for (std::uint64_t j = 0; j <= n; ++j) {
    const double v = u_table[std::size_t(j)];
    const double rx = v * e2x, ry = v * e2y, rz = v * e2z;
    for (std::uint64_t i = 0; i + j <= n; ++i) {
      const double u = u_table[std::size_t(i)];
      f((a.x() + u * e1x) + rx, (a.y() + u * e1y) + ry, (a.z() + u * e1z) + rz);
    }
  }
}

/// floor((p − origin) / voxel) of one coordinate; false when outside ±2^22 or not finite.
inline bool voxel_coord(double p, double origin, double voxel, std::int64_t& out) {
  const double t = (p - origin) / voxel;
  if (!(t >= -double(kMetricMaxVoxelCoord) && t < double(kMetricMaxVoxelCoord))) return false;
  std::int64_t k = std::int64_t(t);  // truncates toward zero
  k -= (double(k) > t);              // floor for negative non-integers
  out = k;
  return true;
}

}  // namespace t3dv::quality_detail
