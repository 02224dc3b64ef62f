#include "t3dv/residual.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace t3dv {

std::vector<std::uint32_t> weld_classes(std::span<const Vec3f> rest) {
  // Open addressing on the three bit patterns, vertices visited in increasing order, so the
  // first vertex seen with a key is its smallest index (linear, where a sort is n log n: this
  // runs on every keyframe load).
  const std::size_t n = rest.size();
  std::vector<std::uint32_t> weld(n);
  if (n == 0) return weld;
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  std::vector<std::uint32_t> table(capacity, kEmpty);
  auto bits = [&](std::uint32_t v, std::uint32_t out[3]) { std::memcpy(out, rest[v].data(), 12); };
  for (std::uint32_t v = 0; v < n; ++v) {
    std::uint32_t k[3];
    bits(v, k);
    std::uint64_t h = (std::uint64_t(k[0]) * 0x9E3779B97F4A7C15ull) ^
                      (std::uint64_t(k[1]) * 0xC2B2AE3D27D4EB4Full) ^
                      (std::uint64_t(k[2]) * 0x165667B19E3779F9ull);
    h ^= h >> 29;
    std::size_t slot = std::size_t(h) & (capacity - 1);
    while (true) {
      const std::uint32_t u = table[slot];
      if (u == kEmpty) {
        table[slot] = v;
        weld[v] = v;
        break;
      }
      std::uint32_t ku[3];
      bits(u, ku);
      if (ku[0] == k[0] && ku[1] == k[1] && ku[2] == k[2]) {
        weld[v] = u;
        break;
      }
      slot = (slot + 1) & (capacity - 1);
    }
  }
  return weld;
}

WeldTopology weld_topology(std::span<const Triangle> triangles,
                           std::span<const std::uint32_t> weld) {
  WeldTopology t;
  t.targets.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) t.targets[i][k] = weld[triangles[i][k]];
  for (std::uint32_t v = 0; v < weld.size(); ++v) {
    if (weld[v] == v)
      t.roots.push_back(v);
    else
      t.copies.push_back({v, weld[v]});
  }
  return t;
}

namespace {
// cross(p_b − p_a, p_c − p_a), per component in the spec's order (§4).
inline void face_normal(std::span<const Vec3f> p, const Triangle& t, float* n) {
  const float* a = p[t[0]].data();
  const float* b = p[t[1]].data();
  const float* c = p[t[2]].data();
  const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
  const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
  n[0] = e1y * e2z - e1z * e2y;
  n[1] = e1z * e2x - e1x * e2z;
  n[2] = e1x * e2y - e1y * e2x;
}

void normalise(float* q) {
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
}  // namespace

void weld_normals(std::span<const Vec3f> p, std::span<const Triangle> triangles,
                  const WeldTopology& topology, std::span<Vec3f> out) {
  // The reference's additions in the reference's order, with the weld lookups done once per
  // keyframe instead of once per corner and frame.
  for (std::uint32_t v : topology.roots) out[v] = Vec3f::Zero();
  const std::size_t nt = triangles.size();
  for (std::size_t i = 0; i < nt; ++i) {
    const Triangle& t = triangles[i];
    float n[3];
    face_normal(p, t, n);
    const Triangle& w = topology.targets[i];
    for (int k = 0; k < 3; ++k) {
      float* acc = out[w[k]].data();
      acc[0] = acc[0] + n[0];
      acc[1] = acc[1] + n[1];
      acc[2] = acc[2] + n[2];
    }
  }
  for (std::uint32_t v : topology.roots) normalise(out[v].data());
  for (const auto& [copy, root] : topology.copies) out[copy] = out[root];
}

void weld_normals(std::span<const Vec3f> p, std::span<const Triangle> triangles,
                  std::span<const std::uint32_t> weld, std::span<Vec3f> out) {
  const std::size_t n = p.size();
  for (std::size_t v = 0; v < n; ++v) out[v] = Vec3f::Zero();
  for (const Triangle& t : triangles) {
    float n[3];
    face_normal(p, t, n);
    for (int k = 0; k < 3; ++k) {
      float* acc = out[weld[t[k]]].data();
      acc[0] = acc[0] + n[0];
      acc[1] = acc[1] + n[1];
      acc[2] = acc[2] + n[2];
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (weld[v] != v) continue;
    normalise(out[v].data());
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
