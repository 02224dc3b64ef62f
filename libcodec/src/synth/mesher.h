// Meshing of the implicit body: marching tetrahedra on a narrow band of a regular grid.
//
// Why marching tetrahedra (a consistent 6-tetrahedra Kuhn/Freudenthal split of every cube,
// all tetrahedra sharing the cube's main diagonal) rather than marching cubes: the triangles
// are pieces of the zero set of the piecewise-linear interpolant of the grid values, which is a
// closed 2-manifold whenever no grid value is exactly 0 — there are no ambiguous cases to
// resolve, so every frame is watertight and manifold by construction, whatever the pose.
// Edge vertices are welded through a map keyed by (grid vertex, edge direction).
// Values are snapped away from zero (|f| >= 0.08 h, sign kept): the topology is unchanged and
// no vertex lands within ~h/20 of a grid vertex, which avoids near-zero-area slivers.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "body.h"

namespace t3dv::synth {

struct MesherOptions {
  double spacing = 0.02;       ///< grid step, metres
  Vec3 offset = Vec3::Zero();  ///< sub-voxel grid offset, in [0, 1)^3 steps
  double blend = 0.035;        ///< smooth-union width k, metres
};

struct RawMesh {
  std::vector<Vec3> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise from outside
  std::vector<std::uint8_t> vertex_part;                ///< nearest primitive's Part
};

/// The field: sorted-order polynomial smooth minimum of the primitives' distances (see cpp).
double body_field(const std::vector<Primitive>& prims, const Vec3& p, double blend);

RawMesh mesh_body(const std::vector<Primitive>& prims, const MesherOptions& options);

}  // namespace t3dv::synth
