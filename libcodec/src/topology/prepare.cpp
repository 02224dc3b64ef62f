#include "prepare.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "t3dv/internal/disjoint_sets.h"

namespace t3dv::topology_detail {
namespace {

std::vector<std::uint32_t> weld_positions(const std::vector<Vec3f>& p) {
  // Sort vertex ids by the bit pattern of their position; equal patterns weld to the smallest
  // id. +0 and -0 are made equal first.
  struct Key {
    std::uint32_t x, y, z, id;
  };
  std::vector<Key> keys(p.size());
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    std::uint32_t b[3];
    for (int k = 0; k < 3; ++k) {
      const float f = p[i][k] == 0.0f ? 0.0f : p[i][k];
      std::memcpy(&b[k], &f, 4);
    }
    keys[i] = {b[0], b[1], b[2], i};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.id < b.id;
  });
  std::vector<std::uint32_t> weld(p.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const bool same = i > 0 && keys[i].x == keys[i - 1].x && keys[i].y == keys[i - 1].y &&
                      keys[i].z == keys[i - 1].z;
    weld[keys[i].id] = same ? weld[keys[i - 1].id] : keys[i].id;
  }
  return weld;
}

}  // namespace

PreparedMesh prepare_mesh(const Mesh& mesh, double island_fraction) {
  PreparedMesh pm;
  pm.weld = weld_positions(mesh.positions);
  const std::size_t nv = mesh.positions.size();
  pm.triangles.reserve(mesh.triangles.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& in = mesh.triangles[t];
    const Triangle w{pm.weld[in[0]], pm.weld[in[1]], pm.weld[in[2]]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
    const Vec3d a = mesh.positions[w[0]].cast<double>();
    const Vec3d e1 = mesh.positions[w[1]].cast<double>() - a;
    const Vec3d e2 = mesh.positions[w[2]].cast<double>() - a;
    pm.triangles.push_back(w);
    pm.source_triangle.push_back(t);
    pm.triangle_area.push_back(0.5 * e1.cross(e2).norm());
  }
  detail::DisjointSets uf(nv);
  for (const Triangle& t : pm.triangles) {
    uf.unite(t[0], t[1]);
    uf.unite(t[1], t[2]);
  }
  // Area per root, then kept components ordered by decreasing area (ties: smaller root).
  std::vector<double> root_area(nv, 0.0);
  std::vector<char> used(nv, 0);
  for (std::size_t i = 0; i < pm.triangles.size(); ++i) {
    const std::uint32_t r = uf.find(pm.triangles[i][0]);
    root_area[r] += pm.triangle_area[i];
    used[r] = 1;
    pm.total_area += pm.triangle_area[i];
  }
  std::vector<std::uint32_t> kept_roots;
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    // A component is kept when its area reaches the island fraction of the frame's area;
    // components of zero area are always islands.
    if (root_area[v] > 0 && root_area[v] >= island_fraction * pm.total_area) {
      kept_roots.push_back(v);
    } else {
      pm.island_area += root_area[v];
      ++pm.island_count;
    }
  }
  std::sort(kept_roots.begin(), kept_roots.end(), [&](std::uint32_t a, std::uint32_t b) {
    return root_area[a] != root_area[b] ? root_area[a] > root_area[b] : a < b;
  });
  std::vector<std::int32_t> root_component(nv, -1);
  for (std::size_t c = 0; c < kept_roots.size(); ++c) {
    root_component[kept_roots[c]] = std::int32_t(c);
    pm.component_area.push_back(root_area[kept_roots[c]]);
  }
  pm.triangle_component.resize(pm.triangles.size());
  for (std::size_t i = 0; i < pm.triangles.size(); ++i) {
    pm.triangle_component[i] = root_component[uf.find(pm.triangles[i][0])];
  }
  pm.vertex_component.assign(nv, -1);
  for (std::size_t i = 0; i < pm.triangles.size(); ++i) {
    if (pm.triangle_component[i] < 0) continue;
    for (std::uint32_t v : pm.triangles[i]) pm.vertex_component[v] = pm.triangle_component[i];
  }
  // Duplicates take their representative's component.
  for (std::size_t v = 0; v < nv; ++v) pm.vertex_component[v] = pm.vertex_component[pm.weld[v]];
  return pm;
}

}  // namespace t3dv::topology_detail
