// Components, Euler characteristic, genus and manifoldness of a triangle mesh.
#include <algorithm>
#include <numeric>

#include "t3dv/internal/disjoint_sets.h"
#include "t3dv/mesh.h"

namespace t3dv {
namespace {

// A vertex is manifold when the edges opposite to it in its triangles form one path or cycle.
bool vertex_link_is_single_fan(std::uint32_t v, const std::vector<std::uint32_t>& tris,
                               const std::vector<Triangle>& triangles,
                               std::vector<std::pair<std::uint32_t, std::uint32_t>>& scratch) {
  scratch.clear();
  for (std::uint32_t t : tris) {
    const Triangle& tri = triangles[t];
    std::uint32_t a = 0, b = 0;
    int k = 0;
    for (std::uint32_t i : tri) {
      if (i == v) continue;
      (k++ == 0 ? a : b) = i;
    }
    if (k != 2) return false;  // degenerate triangle touching v twice
    scratch.emplace_back(a, b);
  }
  // Link vertices with their degree; a single fan has all degrees <= 2 and is connected.
  std::vector<std::uint32_t> ends;
  ends.reserve(scratch.size() * 2);
  for (auto [a, b] : scratch) {
    ends.push_back(a);
    ends.push_back(b);
  }
  std::sort(ends.begin(), ends.end());
  for (std::size_t i = 0; i + 2 < ends.size(); ++i) {
    if (ends[i] == ends[i + 2]) return false;  // degree > 2
  }
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  detail::DisjointSets ds(ends.size());
  auto index = [&](std::uint32_t x) {
    return std::uint32_t(std::lower_bound(ends.begin(), ends.end(), x) - ends.begin());
  };
  std::size_t groups = ends.size();
  for (auto [a, b] : scratch) {
    const std::uint32_t ia = ds.find(index(a)), ib = ds.find(index(b));
    if (ia != ib) {
      ds.unite(ia, ib);
      --groups;
    }
  }
  return groups == 1;
}

}  // namespace

long MeshTopology::total_genus() const {
  long g = 0;
  for (const ComponentTopology& c : components) {
    if (c.closed()) g += c.genus();
  }
  return g;
}

bool MeshTopology::closed_manifold() const {
  if (non_manifold_vertices != 0) return false;
  return std::all_of(components.begin(), components.end(), [](const ComponentTopology& c) {
    return c.closed() && c.consistently_oriented();
  });
}

MeshTopology analyse_topology(const Mesh& mesh) {
  const std::size_t nv = mesh.positions.size();
  MeshTopology out;
  detail::DisjointSets ds(nv);
  for (const Triangle& t : mesh.triangles) {
    ds.unite(t[0], t[1]);
    ds.unite(t[1], t[2]);
  }
  // Number components by root, then order them largest first.
  std::vector<std::uint32_t> root_id(nv, UINT32_MAX);
  std::vector<std::uint32_t> raw_component(mesh.triangles.size());
  std::vector<ComponentTopology> comps;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::uint32_t r = ds.find(mesh.triangles[t][0]);
    if (root_id[r] == UINT32_MAX) {
      root_id[r] = std::uint32_t(comps.size());
      comps.emplace_back();
    }
    raw_component[t] = root_id[r];
    ++comps[root_id[r]].triangles;
  }
  std::vector<char> referenced(nv, 0);
  for (const Triangle& t : mesh.triangles) {
    for (std::uint32_t i : t) referenced[i] = 1;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (referenced[v]) {
      ++comps[root_id[ds.find(std::uint32_t(v))]].vertices;
    } else {
      ++out.unreferenced_vertices;
    }
  }
  std::vector<std::uint64_t> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      // The lowest bit records the direction; the rest is the undirected edge.
      const std::uint64_t forward = a < b ? 1 : 0;
      if (a > b) std::swap(a, b);
      edges.push_back((((std::uint64_t(a) << 32) | b) << 1) | forward);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && (edges[j] >> 1) == (edges[i] >> 1)) ++j;
    ComponentTopology& c = comps[root_id[ds.find(std::uint32_t(edges[i] >> 33))]];
    ++c.edges;
    if (j - i == 1) ++c.boundary_edges;
    if (j - i > 2) ++c.non_manifold_edges;
    if (j - i == 2 && (edges[i] & 1) == (edges[i + 1] & 1)) ++c.misoriented_edges;
    i = j;
  }
  // Vertex -> triangles (CSR) for the manifold-vertex test.
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const Triangle& t : mesh.triangles) {
    for (std::uint32_t i : t) ++start[i + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> fan(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (std::uint32_t i : mesh.triangles[t]) fan[fill[i]++] = std::uint32_t(t);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> scratch;
  std::vector<std::uint32_t> tris;
  for (std::size_t v = 0; v < nv; ++v) {
    if (start[v] == start[v + 1]) continue;
    tris.assign(fan.begin() + start[v], fan.begin() + start[v + 1]);
    tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
    if (!vertex_link_is_single_fan(std::uint32_t(v), tris, mesh.triangles, scratch)) {
      ++out.non_manifold_vertices;
    }
  }
  // Largest component first; stable so equal sizes keep first-seen order.
  std::vector<std::uint32_t> order(comps.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return comps[a].triangles > comps[b].triangles;
  });
  std::vector<std::uint32_t> rank(comps.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = std::uint32_t(i);
    out.components.push_back(comps[order[i]]);
  }
  out.triangle_component.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < raw_component.size(); ++t) {
    out.triangle_component[t] = rank[raw_component[t]];
  }
  return out;
}

}  // namespace t3dv
