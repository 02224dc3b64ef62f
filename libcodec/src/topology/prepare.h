// Internal: the clean-up every analysis starts with — weld identical positions, drop triangles
// with repeated vertices, split into connected components and separate the islands.
#pragma once

#include <cstdint>
#include <vector>

#include "t3dv/mesh.h"

namespace t3dv::topology_detail {

struct PreparedMesh {
  std::vector<std::uint32_t> weld;             ///< per input vertex: representative input vertex
  std::vector<Triangle> triangles;             ///< welded, no repeated vertex (input order kept)
  std::vector<std::uint32_t> source_triangle;  ///< index of each kept triangle in the input
  std::vector<double> triangle_area;
  std::vector<std::int32_t> triangle_component;  ///< kept component or -1 (island)
  std::vector<std::int32_t> vertex_component;    ///< per input vertex, kept component or -1
  std::vector<double> component_area;            ///< kept components, largest first
  double total_area = 0;
  double island_area = 0;
  std::uint32_t island_count = 0;
};

/// Precondition: positions finite, indices in range (validate_mesh).
PreparedMesh prepare_mesh(const Mesh& mesh, double island_fraction);

}  // namespace t3dv::topology_detail
