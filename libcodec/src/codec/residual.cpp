#include "t3dv/residual.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace t3dv {

std::vector<std::uint32_t> weld_classes(std::span<const Vec3f> rest) {
  const std::size_t n = rest.size();
  auto key = [&](std::uint32_t v) {
    std::array<std::uint32_t, 3> k;
    std::memcpy(k.data(), rest[v].data(), 12);
    return k;
  };
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const auto ka = key(a), kb = key(b);
    return ka != kb ? ka < kb : a < b;
  });
  std::vector<std::uint32_t> weld(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    const auto k = key(order[i]);
    while (j < n && key(order[j]) == k) weld[order[j++]] = order[i];
    i = j;
  }
  return weld;
}

void weld_normals(std::span<const Vec3f> p, std::span<const Triangle> triangles,
                  std::span<const std::uint32_t> weld, std::span<Vec3f> out) {
  const std::size_t n = p.size();
  for (std::size_t v = 0; v < n; ++v) out[v] = Vec3f::Zero();
  for (const Triangle& t : triangles) {
    const float* a = p[t[0]].data();
    const float* b = p[t[1]].data();
    const float* c = p[t[2]].data();
    const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
    const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
    const float nx = e1y * e2z - e1z * e2y;
    const float ny = e1z * e2x - e1x * e2z;
    const float nz = e1x * e2y - e1y * e2x;
    for (int k = 0; k < 3; ++k) {
      float* acc = out[weld[t[k]]].data();
      acc[0] = acc[0] + nx;
      acc[1] = acc[1] + ny;
      acc[2] = acc[2] + nz;
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (weld[v] != v) continue;
    float* q = out[v].data();
    const float l = (q[0] * q[0] + q[1] * q[1]) + q[2] * q[2];
    if (l > 0.0f && std::isfinite(l)) {
      const float s = std::sqrt(l);
      q[0] = q[0] / s;
      q[1] = q[1] / s;
      q[2] = q[2] / s;
    } else {
      q[0] = q[1] = q[2] = 0.0f;
    }
  }
  for (std::size_t v = 0; v < n; ++v)
    if (weld[v] != v) out[v] = out[weld[v]];
}

void apply_residual(std::span<Vec3f> positions, std::span<const Vec3f> normals,
                    std::span<const std::int32_t> values, float step) {
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const float d = float(values[v]) * step;
    float* q = positions[v].data();
    const float* nn = normals[v].data();
    q[0] = q[0] + d * nn[0];
    q[1] = q[1] + d * nn[1];
    q[2] = q[2] + d * nn[2];
  }
}

}  // namespace t3dv
