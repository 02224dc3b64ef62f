#include <cmath>

#include "t3dv/mesh.h"

namespace t3dv {
namespace {

Status check_corner_table(const std::vector<Triangle>& corners, std::size_t triangle_count,
                          std::size_t table_size, const char* what, const std::string& name) {
  if (corners.empty()) return {};
  if (corners.size() != triangle_count) {
    return corrupt(name + ": " + what + " corner table has " + std::to_string(corners.size()) +
                   " entries for " + std::to_string(triangle_count) + " triangles");
  }
  for (std::size_t t = 0; t < corners.size(); ++t) {
    for (std::uint32_t i : corners[t]) {
      if (i >= table_size) {
        return corrupt(name + ": triangle " + std::to_string(t) + ": " + what + " index " +
                       std::to_string(i) + " out of range (" + std::to_string(table_size) + " " +
                       what + "s)");
      }
    }
  }
  return {};
}

}  // namespace

Result<MeshValidation> validate_mesh(const Mesh& mesh, const std::string& name) {
  MeshValidation report;
  const std::size_t nv = mesh.positions.size();
  for (std::size_t v = 0; v < nv; ++v) {
    if (!mesh.positions[v].allFinite()) {
      return corrupt(name + ": vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    for (std::uint32_t i : tri) {
      if (i >= nv) {
        return corrupt(name + ": triangle " + std::to_string(t) + ": vertex index " +
                       std::to_string(i) + " out of range (" + std::to_string(nv) + " vertices)");
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      ++report.degenerate_triangles;
      continue;
    }
    const Vec3f e1 = mesh.positions[tri[1]] - mesh.positions[tri[0]];
    const Vec3f e2 = mesh.positions[tri[2]] - mesh.positions[tri[0]];
    if (e1.cross(e2).squaredNorm() == 0.0f) ++report.degenerate_triangles;
  }
  T3DV_RETURN_IF_ERROR(
      check_corner_table(mesh.uv_triangles, mesh.triangles.size(), mesh.uvs.size(), "uv", name));
  T3DV_RETURN_IF_ERROR(check_corner_table(mesh.normal_triangles, mesh.triangles.size(),
                                          mesh.normals.size(), "normal", name));
  for (std::size_t i = 0; i < mesh.uvs.size(); ++i) {
    if (!mesh.uvs[i].allFinite()) {
      return corrupt(name + ": uv " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    if (!mesh.normals[i].allFinite()) {
      return corrupt(name + ": normal " + std::to_string(i) + " is not finite");
    }
  }
  std::uint64_t next = 0;
  for (std::size_t s = 0; s < mesh.submeshes.size(); ++s) {
    const Submesh& sm = mesh.submeshes[s];
    if (sm.first_triangle != next) {
      return corrupt(name + ": submesh " + std::to_string(s) + " starts at triangle " +
                     std::to_string(sm.first_triangle) + ", expected " + std::to_string(next));
    }
    next += sm.triangle_count;
    if (sm.material.valid() && sm.material.value() >= mesh.materials.size()) {
      return corrupt(name + ": submesh " + std::to_string(s) + " references material " +
                     std::to_string(sm.material.value()) + " of " +
                     std::to_string(mesh.materials.size()));
    }
  }
  if (!mesh.submeshes.empty() && next != mesh.triangles.size()) {
    return corrupt(name + ": submeshes cover " + std::to_string(next) + " of " +
                   std::to_string(mesh.triangles.size()) + " triangles");
  }
  return report;
}

Bounds bounding_box(const Mesh& mesh) {
  const float inf = std::numeric_limits<float>::infinity();
  Bounds b{Vec3f::Constant(inf), Vec3f::Constant(-inf)};
  for (const Vec3f& p : mesh.positions) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

}  // namespace t3dv
