// Shapes for the fitting tests: an elongated ellipsoid (a "limb") and a rigidly bent copy.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "shapes.h"

namespace t3dv::test {

/// A 1 m long boxy limb along y: a superellipsoid with half-extents 0.12, 0.5, 0.06 whose flat
/// sides and rounded edges pin down twist and sliding (a surface of revolution would not).
inline Mesh make_limb(int stacks = 80, int slices = 32) {
  Mesh m = make_sphere(stacks, slices, 1.0f);
  auto boxy = [](float c) { return std::copysign(std::pow(std::fabs(c), 0.4f), c); };
  for (Vec3f& p : m.positions) {
    p = Vec3f(0.12f * boxy(p.x()), 0.5f * boxy(p.y()), 0.06f * boxy(p.z()));
  }
  return m;
}

/// Rotation by `degrees` about the z axis through (0, joint_y, 0).
inline Eigen::Matrix3f bend_rotation(float degrees) {
  return Eigen::AngleAxisf(degrees * 3.14159265f / 180.0f, Vec3f::UnitZ()).toRotationMatrix();
}

/// The part of `m` above y = joint_y rotated rigidly by `degrees` about the z axis through
/// (0, joint_y, 0): a kinked limb.
inline Mesh bend(const Mesh& m, float joint_y, float degrees) {
  Mesh out = m;
  const Eigen::Matrix3f R = bend_rotation(degrees);
  const Vec3f j(0, joint_y, 0);
  for (Vec3f& p : out.positions) {
    if (p.y() > joint_y) p = R * (p - j) + j;
  }
  return out;
}

/// What a Draco round trip does to positions, roughly: a permutation, duplicated (seam)
/// vertices and quantisation to `step`. `origin[i]` is the source vertex of decoded vertex i.
struct FakeDecoded {
  std::vector<Vec3f> positions;
  std::vector<std::uint32_t> origin;
  Mesh mesh;  ///< positions with the source's triangles on each vertex's first copy
};
inline FakeDecoded fake_decode(const Mesh& m, float step = 0.0005f, unsigned seed = 7) {
  FakeDecoded d;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    d.origin.push_back(v);
    if (v % 20 == 3) d.origin.push_back(v);  // a seam copy
  }
  std::mt19937 rng(seed);
  std::shuffle(d.origin.begin(), d.origin.end(), rng);
  for (std::uint32_t v : d.origin) {
    const Vec3f& p = m.positions[v];
    d.positions.emplace_back(std::round(p.x() / step) * step, std::round(p.y() / step) * step,
                             std::round(p.z() / step) * step);
  }
  std::vector<std::uint32_t> first(m.vertex_count(), UINT32_MAX);
  for (std::uint32_t i = 0; i < d.origin.size(); ++i) {
    if (first[d.origin[i]] == UINT32_MAX) first[d.origin[i]] = i;
  }
  d.mesh.positions = d.positions;
  for (const Triangle& t : m.triangles)
    d.mesh.triangles.push_back({first[t[0]], first[t[1]], first[t[2]]});
  return d;
}

}  // namespace t3dv::test
