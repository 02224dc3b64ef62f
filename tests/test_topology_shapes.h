// Procedural test shapes for the topology tests: signed-distance figures (a stick figure made
// of capsules, in several poses) meshed by marching tetrahedra on a grid whose offset and
// vertex noise can change, which re-meshes the same pose the way a capture does.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <unordered_map>
#include <vector>

#include "t3dv/mesh.h"

namespace t3dv::test {

using Sdf = std::function<float(const Vec3f&)>;

inline float capsule(const Vec3f& p, const Vec3f& a, const Vec3f& b, float r) {
  const Vec3f ab = b - a;
  const float t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
  return (p - (a + t * ab)).norm() - r;
}

/// Marching tetrahedra of {sdf < 0} over [lo, hi] with cell size h, grid shifted by `offset`
/// (in cells); vertices on the same grid edge are shared, so the mesh is closed and manifold.
/// `noise` (metres) jitters every vertex with the given seed.
inline Mesh mesh_sdf(const Sdf& sdf, Vec3f lo, Vec3f hi, float h, Vec3f offset = Vec3f::Zero(),
                     float noise = 0, unsigned seed = 1) {
  lo -= offset * h;
  const int nx = int(std::ceil((hi.x() - lo.x()) / h)) + 2;
  const int ny = int(std::ceil((hi.y() - lo.y()) / h)) + 2;
  const int nz = int(std::ceil((hi.z() - lo.z()) / h)) + 2;
  auto gid = [&](int i, int j, int k) { return (std::int64_t(k) * ny + j) * nx + i; };
  std::vector<float> val(std::size_t(nx) * ny * nz);
  auto gpos = [&](int i, int j, int k) {
    return Vec3f(lo.x() + i * h, lo.y() + j * h, lo.z() + k * h);
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        float v = sdf(gpos(i, j, k));
        if (v == 0) v = 1e-7f;  // no vertex exactly on the surface
        val[std::size_t(gid(i, j, k))] = v;
      }
  Mesh m;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;
  auto get = [&](std::int64_t a, std::int64_t b, const Vec3f& pa, const Vec3f& pb) {
    const std::int64_t x = std::min(a, b), y = std::max(a, b);
    const std::uint64_t key = std::uint64_t(x) * std::uint64_t(val.size()) + std::uint64_t(y);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const float va = val[std::size_t(a)], vb = val[std::size_t(b)];
    const float t = va / (va - vb);
    const auto id = std::uint32_t(m.positions.size());
    m.positions.push_back(pa + t * (pb - pa));
    edge_vertex.emplace(key, id);
    return id;
  };
  // Six tetrahedra per cube around the main diagonal 0-7.
  static const int tets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                 {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::int64_t c[8];
        Vec3f p[8];
        for (int q = 0; q < 8; ++q) {
          const int di = q & 1, dj = (q >> 1) & 1, dk = (q >> 2) & 1;
          c[q] = gid(i + di, j + dj, k + dk);
          p[q] = gpos(i + di, j + dj, k + dk);
        }
        for (const auto& t : tets) {
          int in[4], out[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) {
            if (val[std::size_t(c[t[q]])] < 0)
              in[ni++] = t[q];
            else
              out[no++] = t[q];
          }
          auto V = [&](int a, int b) { return get(c[a], c[b], p[a], p[b]); };
          if (ni == 1) {
            m.triangles.push_back({V(in[0], out[0]), V(in[0], out[1]), V(in[0], out[2])});
          } else if (ni == 3) {
            m.triangles.push_back({V(out[0], in[0]), V(out[0], in[1]), V(out[0], in[2])});
          } else if (ni == 2) {
            const std::uint32_t a = V(in[0], out[0]), b = V(in[0], out[1]);
            const std::uint32_t d = V(in[1], out[0]), e = V(in[1], out[1]);
            m.triangles.push_back({a, b, e});
            m.triangles.push_back({a, e, d});
          }
        }
      }
  if (noise > 0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-noise, noise);
    for (Vec3f& q : m.positions) q += Vec3f(u(rng), u(rng), u(rng));
  }
  return m;
}

enum class Pose { kStand, kArmsUp, kHandsOnHips, kSquat, kBow };

/// A 1.8 m stick figure (y up) in a pose; `x0` shifts it along x.
inline Sdf figure(Pose pose, float x0 = 0) {
  return [pose, x0](const Vec3f& q) {
    const Vec3f p = q - Vec3f(x0, 0, 0);
    const Vec3f hip(0, 0.95f, 0), neck(0, 1.45f, 0);
    Vec3f chest = neck, head(0, 1.62f, 0);
    Vec3f knee_l(-0.1f, 0.5f, 0), knee_r(0.1f, 0.5f, 0), foot_l(-0.12f, 0.05f, 0),
        foot_r(0.12f, 0.05f, 0);
    Vec3f hip_c = hip;
    if (pose == Pose::kSquat) {
      hip_c = Vec3f(0, 0.55f, -0.2f);
      chest = Vec3f(0, 1.05f, -0.05f);
      head = Vec3f(0, 1.22f, 0);
      knee_l = Vec3f(-0.15f, 0.5f, 0.25f);
      knee_r = Vec3f(0.15f, 0.5f, 0.25f);
    } else if (pose == Pose::kBow) {
      chest = Vec3f(0, 1.3f, 0.45f);
      head = Vec3f(0, 1.2f, 0.62f);
    }
    const Vec3f sh_l = chest + Vec3f(-0.2f, -0.03f, 0), sh_r = chest + Vec3f(0.2f, -0.03f, 0);
    Vec3f el_l, el_r, ha_l, ha_r;
    switch (pose) {
      case Pose::kArmsUp:
        el_l = sh_l + Vec3f(-0.05f, 0.3f, 0);
        ha_l = el_l + Vec3f(-0.02f, 0.3f, 0);
        el_r = sh_r + Vec3f(0.05f, 0.3f, 0);
        ha_r = el_r + Vec3f(0.02f, 0.3f, 0);
        break;
      case Pose::kHandsOnHips:
        el_l = sh_l + Vec3f(-0.22f, -0.22f, 0);
        ha_l = hip_c + Vec3f(-0.17f, 0.05f, 0);
        el_r = sh_r + Vec3f(0.22f, -0.22f, 0);
        ha_r = hip_c + Vec3f(0.17f, 0.05f, 0);
        break;
      case Pose::kBow:
        el_l = sh_l + Vec3f(0, -0.3f, 0.05f);
        ha_l = el_l + Vec3f(0, -0.3f, 0);
        el_r = sh_r + Vec3f(0, -0.3f, 0.05f);
        ha_r = el_r + Vec3f(0, -0.3f, 0);
        break;
      default:
        el_l = sh_l + Vec3f(-0.12f, -0.28f, 0);
        ha_l = el_l + Vec3f(-0.08f, -0.28f, 0);
        el_r = sh_r + Vec3f(0.12f, -0.28f, 0);
        ha_r = el_r + Vec3f(0.08f, -0.28f, 0);
    }
    if (pose == Pose::kSquat) {
      el_l = sh_l + Vec3f(-0.05f, -0.1f, 0.28f);
      ha_l = el_l + Vec3f(0, 0, 0.3f);
      el_r = sh_r + Vec3f(0.05f, -0.1f, 0.28f);
      ha_r = el_r + Vec3f(0, 0, 0.3f);
    }
    float d = capsule(p, hip_c, chest, 0.14f);
    d = std::min(d, (p - head).norm() - 0.11f);
    d = std::min(d, capsule(p, chest, head, 0.05f));
    d = std::min(d, capsule(p, sh_l, sh_r, 0.06f));
    d = std::min(d, capsule(p, sh_l, el_l, 0.045f));
    d = std::min(d, capsule(p, el_l, ha_l, 0.04f));
    d = std::min(d, capsule(p, sh_r, el_r, 0.045f));
    d = std::min(d, capsule(p, el_r, ha_r, 0.04f));
    d = std::min(d, capsule(p, hip_c + Vec3f(-0.1f, 0, 0), knee_l, 0.07f));
    d = std::min(d, capsule(p, knee_l, foot_l, 0.055f));
    d = std::min(d, capsule(p, hip_c + Vec3f(0.1f, 0, 0), knee_r, 0.07f));
    d = std::min(d, capsule(p, knee_r, foot_r, 0.055f));
    return d;
  };
}

/// The figure meshed with cell size h (grid offset and noise make re-meshings of one pose).
inline Mesh figure_mesh(Pose pose, float h, Vec3f offset = Vec3f::Zero(), float noise = 0,
                        unsigned seed = 1, float x0 = 0) {
  return mesh_sdf(figure(pose, x0), Vec3f(x0 - 0.8f, -0.05f, -0.6f), Vec3f(x0 + 0.8f, 2.3f, 1.0f),
                  h, offset, noise, seed);
}

}  // namespace t3dv::test
