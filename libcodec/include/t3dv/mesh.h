// The mesh data model shared by every t3dv module: one textured triangle mesh (one frame of a
// capture, or one keyframe). Several connected components are allowed.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: Mesh is a value; the free functions
// only read their arguments and are reentrant.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv {

using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;
/// Three indices, counter-clockwise seen from outside.
using Triangle = std::array<std::uint32_t, 3>;

/// A surface material. Only the diffuse texture matters to t3dv.
struct Material {
  std::string name;
  /// Path of the diffuse texture image as referenced by the mesh file (relative paths are
  /// relative to the mesh file's directory); empty when the material has no texture.
  std::string texture;
  Vec3f diffuse{1.0f, 1.0f, 1.0f};
};

/// A contiguous range of triangles drawn with one material.
struct Submesh {
  std::uint32_t first_triangle = 0;
  std::uint32_t triangle_count = 0;
  MaterialIndex material;  ///< invalid() when the range has no material
};

/// A triangle mesh with optional per-corner UVs and normals.
///
/// Invariants (checked by validate_mesh, which readers call):
/// - every index in `triangles` is < positions.size(); positions are finite (metres);
/// - `uv_triangles` is empty or has one entry per triangle, indexing `uvs`;
/// - `normal_triangles` is empty or has one entry per triangle, indexing `normals`;
/// - `submeshes` is empty (one implicit range without material) or covers the triangles in
///   order without gaps or overlap; every material index is < materials.size().
struct Mesh {
  std::vector<Vec3f> positions;
  std::vector<Triangle> triangles;
  std::vector<Vec2f> uvs;                  ///< texture coordinates, (0,0) = bottom-left
  std::vector<Triangle> uv_triangles;      ///< per-corner indices into uvs
  std::vector<Vec3f> normals;              ///< unit normals
  std::vector<Triangle> normal_triangles;  ///< per-corner indices into normals
  std::vector<Submesh> submeshes;
  std::vector<Material> materials;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
  bool has_uvs() const { return !uv_triangles.empty(); }
  bool has_normals() const { return !normal_triangles.empty(); }
  const Vec3f& position(VertexIndex v) const { return positions[v.value()]; }
  const Triangle& triangle(TriangleIndex t) const { return triangles[t.value()]; }
};

/// What validate_mesh found that is allowed but worth reporting.
struct MeshValidation {
  std::size_t degenerate_triangles = 0;  ///< repeated vertex index or zero area
};

/// Checks the Mesh invariants. `name` (usually the file path) prefixes error messages.
/// Errors: kCorrupt naming the first offending triangle, vertex or submesh.
Result<MeshValidation> validate_mesh(const Mesh& mesh, const std::string& name);

/// Axis-aligned bounding box. For an empty mesh min > max (both infinite).
struct Bounds {
  Vec3f min;
  Vec3f max;
  bool empty() const { return !(min.x() <= max.x()); }
  Vec3f center() const { return (min + max) * 0.5f; }
  Vec3f extent() const { return max - min; }
};
/// The box of mesh.positions (every vertex, referenced or not); an empty mesh gives an empty box.
Bounds bounding_box(const Mesh& mesh);

/// Per connected component (triangles sharing vertices) topology.
struct ComponentTopology {
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t triangles = 0;
  std::size_t boundary_edges = 0;      ///< edges used by one triangle
  std::size_t non_manifold_edges = 0;  ///< edges used by more than two triangles
  /// Edges used by two triangles that traverse them in the same direction (inconsistent
  /// winding: one of the two faces is flipped).
  std::size_t misoriented_edges = 0;
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  bool consistently_oriented() const { return misoriented_edges == 0; }
  long euler() const { return long(vertices) - long(edges) + long(triangles); }
  /// Genus of a closed component, (2 - χ) / 2; -1 when the component is not closed.
  long genus() const { return closed() ? (2 - euler()) / 2 : -1; }
};

/// Connectivity summary of a mesh.
struct MeshTopology {
  std::vector<ComponentTopology> components;  ///< largest (by triangles) first
  /// Component of each triangle (index into `components`).
  std::vector<std::uint32_t> triangle_component;
  std::size_t non_manifold_vertices = 0;  ///< vertices whose triangle fan is not one disc/half-disc
  std::size_t unreferenced_vertices = 0;
  /// Sum of the genus of the closed components.
  long total_genus() const;
  /// Every component closed and consistently oriented, and every vertex manifold.
  bool closed_manifold() const;
};

/// Computes components, edges, boundary, genus and manifoldness.
/// Precondition: validate_mesh(mesh) succeeded.
MeshTopology analyse_topology(const Mesh& mesh);

}  // namespace t3dv
