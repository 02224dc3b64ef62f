#include "t3dv/internal/subdivision.h"

#include <algorithm>
#include <cmath>

namespace t3dv {

namespace {

// The midpoint of weld edge (a, b) and its direction, in the spec's order.
inline void predict(const float* pa, const float* pb, const float* na, const float* nb, float* m,
                    float* n) {
  for (int c = 0; c < 3; ++c) m[c] = (pa[c] + pb[c]) * 0.5f;
  const float s0 = na[0] + nb[0], s1 = na[1] + nb[1], s2 = na[2] + nb[2];
  const float l = (s0 * s0 + s1 * s1) + s2 * s2;
  if (l > 0.0f && std::isfinite(l)) {
    const float r = std::sqrt(l);
    n[0] = s0 / r;
    n[1] = s1 / r;
    n[2] = s2 / r;
  } else {
    n[0] = n[1] = n[2] = 0.0f;
  }
}

}  // namespace

std::uint64_t SubdivisionTopology::bytes() const {
  return weld_edges.size() * 12 + edges.size() * 12 + triangles.size() * 12 + weld.size() * 4 +
         weld_topology.targets.size() * 12 + weld_topology.roots.size() * 4 +
         weld_topology.copies.size() * 8;
}

namespace {

/// First-appearance numbering of the unordered vertex pairs of the triangles' half-edges
/// (half-edge p = 3·t + k joins corners k and k+1 of triangle t, through `map` when given),
/// without hashing: pairs are bucketed by their smaller vertex (counting pass), each bucket is
/// sorted by (other vertex, half-edge), so a vertex of any degree costs O(d log d) — a fan
/// around one vertex in a hostile file stays O(T log T).
class PairTable {
 public:
  PairTable(std::span<const Triangle> triangles, std::span<const std::uint32_t> map,
            std::size_t vertices)
      : id_(3 * triangles.size()), first_(3 * triangles.size()) {
    const std::size_t n = id_.size();
    std::vector<std::uint32_t> start(vertices + 1, 0);
    auto pair_of = [&](std::size_t p) {
      const Triangle& t = triangles[p / 3];
      std::uint32_t a = t[p % 3], b = t[(p % 3 + 1) % 3];
      if (!map.empty()) a = map[a], b = map[b];
      return std::pair(std::min(a, b), std::max(a, b));
    };
    for (std::size_t p = 0; p < n; ++p) ++start[pair_of(p).first + 1];
    for (std::size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
    struct Entry {
      std::uint32_t other, half_edge;
    };
    std::vector<Entry> entries(n);
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t p = 0; p < n; ++p) {
        const auto [lo, hi] = pair_of(p);
        entries[fill[lo]++] = {hi, std::uint32_t(p)};
      }
    }
    // first_[p]: the first half-edge with p's pair.
    for (std::size_t v = 0; v < vertices; ++v) {
      const auto begin = entries.begin() + start[v], end = entries.begin() + start[v + 1];
      std::sort(begin, end, [](const Entry& x, const Entry& y) {
        return x.other != y.other ? x.other < y.other : x.half_edge < y.half_edge;
      });
      for (auto it = begin; it != end; ++it)
        first_[it->half_edge] = it != begin && (it - 1)->other == it->other
                                    ? first_[(it - 1)->half_edge]
                                    : it->half_edge;
    }
    std::uint32_t next = 0;
    for (std::size_t p = 0; p < n; ++p) id_[p] = first_[p] == p ? next++ : id_[first_[p]];
  }
  /// Half-edge p's pair id (ids count up from 0 in order of first appearance).
  std::uint32_t id(std::size_t p) const { return id_[p]; }
  /// Whether half-edge p is its pair's first appearance.
  bool fresh(std::size_t p) const { return first_[p] == p; }

 private:
  std::vector<std::uint32_t> id_, first_;
};

}  // namespace

SubdivisionTopology subdivision_topology(std::span<const Triangle> triangles,
                                         std::span<const std::uint32_t> weld) {
  SubdivisionTopology t;
  const std::uint32_t nv = std::uint32_t(weld.size());
  t.base_vertices = nv;
  PairTable edge_ids(triangles, {}, nv), weld_ids(triangles, weld, nv);
  // The first half-edge of a weld pair is always the first of its own vertex pair (the same
  // vertex pair has the same weld pair), so weld edges are numbered in order of first
  // appearance among the new edges.
  auto vertex_of_edge = [&](std::size_t p, std::uint32_t a, std::uint32_t b) {
    const std::uint32_t j = edge_ids.id(p);
    if (edge_ids.fresh(p)) {
      const std::uint32_t e = weld_ids.id(p);
      if (weld_ids.fresh(p)) {
        t.weld_edges.push_back({std::min(weld[a], weld[b]), std::max(weld[a], weld[b])});
        t.midpoint_vertex.push_back(nv + j);
      }
      t.edges.push_back({std::min(a, b), std::max(a, b)});
      t.midpoint_of.push_back(e);
    }
    return nv + j;
  };
  t.triangles.reserve(4 * triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Triangle& tri = triangles[i];
    const std::uint32_t a = tri[0], b = tri[1], c = tri[2];
    const std::uint32_t ab = vertex_of_edge(3 * i, a, b);
    const std::uint32_t bc = vertex_of_edge(3 * i + 1, b, c);
    const std::uint32_t ca = vertex_of_edge(3 * i + 2, c, a);
    t.triangles.push_back({a, ab, ca});
    t.triangles.push_back({ab, b, bc});
    t.triangles.push_back({ca, bc, c});
    t.triangles.push_back({ab, bc, ca});
  }
  t.weld.assign(weld.begin(), weld.end());
  t.weld.reserve(t.vertex_count());
  for (std::uint32_t j = 0; j < t.edges.size(); ++j)
    t.weld.push_back(t.midpoint_vertex[t.midpoint_of[j]]);
  t.weld_topology = weld_topology(t.triangles, t.weld);
  return t;
}

void midpoint_predictions(const SubdivisionTopology& t, std::span<const Vec3f> positions,
                          std::span<const Vec3f> normals, std::vector<Vec3f>& midpoints,
                          std::vector<Vec3f>& directions) {
  midpoints.resize(t.midpoint_count());
  directions.resize(t.midpoint_count());
  for (std::uint32_t e = 0; e < t.midpoint_count(); ++e) {
    const auto [a, b] = t.weld_edges[e];
    predict(positions[a].data(), positions[b].data(), normals[a].data(), normals[b].data(),
            midpoints[e].data(), directions[e].data());
  }
}

void subdivide_positions(const SubdivisionTopology& t, std::span<const Vec3f> positions,
                         std::span<const Vec3f> normals, std::span<const std::int32_t> values,
                         float step, std::span<Vec3f> out) {
  const std::uint32_t nv = t.base_vertices;
  for (std::uint32_t v = 0; v < nv; ++v) out[v] = positions[v];
  for (std::uint32_t e = 0; e < t.midpoint_count(); ++e) {
    const auto [a, b] = t.weld_edges[e];
    float m[3], n[3];
    predict(positions[a].data(), positions[b].data(), normals[a].data(), normals[b].data(), m, n);
    const float d = float(values[e]) * step;
    float* q = out[t.midpoint_vertex[e]].data();
    q[0] = m[0] + d * n[0];
    q[1] = m[1] + d * n[1];
    q[2] = m[2] + d * n[2];
  }
  // The other new vertices of a weld edge (copies at UV seams) take its position.
  for (std::uint32_t j = 0; j < t.edges.size(); ++j) {
    const std::uint32_t first = t.midpoint_vertex[t.midpoint_of[j]];
    if (first != nv + j) out[nv + j] = out[first];
  }
}

void subdivide_uvs(const SubdivisionTopology& t, std::span<const Vec2f> uvs,
                   std::vector<Vec2f>& out) {
  out.resize(t.vertex_count());
  const std::uint32_t nv = t.base_vertices;
  for (std::uint32_t v = 0; v < nv; ++v) out[v] = uvs[v];
  for (std::uint32_t j = 0; j < t.edges.size(); ++j) {
    const auto [a, b] = t.edges[j];
    out[nv + j] = Vec2f((uvs[a].x() + uvs[b].x()) * 0.5f, (uvs[a].y() + uvs[b].y()) * 0.5f);
  }
}

}  // namespace t3dv
