#include "keyframe_simplify.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace t3dv::encoder_detail {

namespace {
constexpr std::uint32_t kUnset = ~0u;
}  // namespace

Mesh simplify_keyframe_mesh(const Mesh& mesh, double max_error) {
  if (!(max_error > 0) || mesh.triangles.empty()) return mesh;
  // meshoptimizer indexes one attribute set per vertex: a vertex per (position, UV) pair. A
  // position with several UVs becomes several vertices at one place, which meshoptimizer
  // recognises as a seam and keeps.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> vertex_of;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> corners;
  std::vector<float> xyz;
  std::vector<unsigned> indices;
  indices.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::pair<std::uint32_t, std::uint32_t> key{
          mesh.triangles[t][k], mesh.has_uvs() ? mesh.uv_triangles[t][k] : 0u};
      auto [it, added] = vertex_of.emplace(key, std::uint32_t(corners.size()));
      if (added) {
        corners.push_back(key);
        const Vec3f& p = mesh.positions[key.first];
        xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      }
      indices.push_back(it->second);
    }
  }
  const float scale = meshopt_simplifyScale(xyz.data(), corners.size(), 3 * sizeof(float));
  if (!(scale > 0)) return mesh;
  std::vector<unsigned> kept(indices.size());
  float reached = 0;
  // Target 0 triangles: the error bound alone decides how far to go.
  const std::size_t n = meshopt_simplify(
      kept.data(), indices.data(), indices.size(), xyz.data(), corners.size(), 3 * sizeof(float), 0,
      float(max_error / double(scale)), meshopt_SimplifyLockBorder, &reached);
  if (n == 0 || n == indices.size()) return mesh;
  kept.resize(n);
  Mesh out;
  out.materials = mesh.materials;
  std::vector<std::uint32_t> position_map(mesh.positions.size(), kUnset),
      uv_map(mesh.uvs.size(), kUnset);
  for (std::size_t i = 0; i < n; i += 3) {
    Triangle tri{}, uvt{};
    for (int k = 0; k < 3; ++k) {
      const auto [p, uv] = corners[kept[i + std::size_t(k)]];
      if (position_map[p] == kUnset) {
        position_map[p] = std::uint32_t(out.positions.size());
        out.positions.push_back(mesh.positions[p]);
      }
      tri[k] = position_map[p];
      if (mesh.has_uvs()) {
        if (uv_map[uv] == kUnset) {
          uv_map[uv] = std::uint32_t(out.uvs.size());
          out.uvs.push_back(mesh.uvs[uv]);
        }
        uvt[k] = uv_map[uv];
      }
    }
    out.triangles.push_back(tri);
    if (mesh.has_uvs()) out.uv_triangles.push_back(uvt);
  }
  for (const Submesh& s : mesh.submeshes)
    out.submeshes.push_back({0, std::uint32_t(out.triangles.size()), s.material});
  return out;
}

}  // namespace t3dv::encoder_detail
