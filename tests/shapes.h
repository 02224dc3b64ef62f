// Small procedural meshes for tests: closed, consistently oriented, exactly known topology.
#pragma once

#include <cmath>

#include "t3dv/mesh.h"

namespace t3dv::test {

/// Torus around the y axis (genus 1): `major` ring radius, `minor` tube radius.
inline Mesh make_torus(int rings, int sides, float major, float minor,
                       const Vec3f& center = Vec3f::Zero()) {
  Mesh m;
  const float pi = 3.14159265358979f;
  for (int i = 0; i < rings; ++i) {
    const float a = 2 * pi * float(i) / float(rings);
    for (int j = 0; j < sides; ++j) {
      const float b = 2 * pi * float(j) / float(sides);
      const float r = major + minor * std::cos(b);
      m.positions.push_back(center + Vec3f(r * std::cos(a), minor * std::sin(b), r * std::sin(a)));
    }
  }
  auto id = [&](int i, int j) {
    return std::uint32_t(((i + rings) % rings) * sides + (j + sides) % sides);
  };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.triangles.push_back({id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  }
  return m;
}

/// UV sphere (genus 0) with poles on the y axis; UVs are per-corner with a seam.
inline Mesh make_sphere(int stacks, int slices, float radius, const Vec3f& center = Vec3f::Zero()) {
  Mesh m;
  const float pi = 3.14159265358979f;
  m.positions.push_back(center + Vec3f(0, radius, 0));
  for (int i = 1; i < stacks; ++i) {
    const float phi = pi * float(i) / float(stacks);
    for (int j = 0; j < slices; ++j) {
      const float th = 2 * pi * float(j) / float(slices);
      m.positions.push_back(center + radius * Vec3f(std::sin(phi) * std::cos(th), std::cos(phi),
                                                    std::sin(phi) * std::sin(th)));
    }
  }
  m.positions.push_back(center + Vec3f(0, -radius, 0));
  const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
  auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * slices + (j % slices)); };
  for (int j = 0; j < slices; ++j) m.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i + 1 < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j)});
      m.triangles.push_back({ring(i + 1, j), ring(i, j + 1), ring(i + 1, j + 1)});
    }
  }
  for (int j = 0; j < slices; ++j) {
    m.triangles.push_back({south, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
  }
  // Per-corner UVs from the spherical angles, unwrapped per triangle.
  for (const Triangle& t : m.triangles) {
    Triangle uvt;
    float u0 = -1;
    for (int k = 0; k < 3; ++k) {
      const Vec3f d = (m.positions[t[k]] - center) / radius;
      float u = (std::atan2(d.z(), d.x()) + pi) / (2 * pi);
      if (u0 >= 0 && u - u0 > 0.5f) u -= 1;
      if (u0 >= 0 && u0 - u > 0.5f) u += 1;
      if (k == 0) u0 = u;
      const float v = 1 - std::acos(std::clamp(d.y(), -1.0f, 1.0f)) / pi;
      uvt[k] = std::uint32_t(m.uvs.size());
      m.uvs.emplace_back(u, v);
    }
    m.uv_triangles.push_back(uvt);
  }
  return m;
}

/// Axis-aligned box (genus 0), 12 triangles, outward orientation.
inline Mesh make_box(const Vec3f& lo, const Vec3f& hi) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                             i & 4 ? hi.z() : lo.z());
  }
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                 {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

/// Appends `b` to `a` as a separate component.
inline void append_mesh(Mesh& a, const Mesh& b) {
  const auto base = std::uint32_t(a.positions.size());
  const auto uv_base = std::uint32_t(a.uvs.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (Triangle t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  if (a.has_uvs() == b.has_uvs()) {
    a.uvs.insert(a.uvs.end(), b.uvs.begin(), b.uvs.end());
    for (Triangle t : b.uv_triangles) {
      a.uv_triangles.push_back({t[0] + uv_base, t[1] + uv_base, t[2] + uv_base});
    }
  } else {
    a.uvs.clear();
    a.uv_triangles.clear();
  }
}

}  // namespace t3dv::test
