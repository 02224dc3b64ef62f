#include "t3dv/subdivision.h"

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

/// First-appearance numbering of unordered vertex pairs without hashing: each pair lives in the
/// bucket of its smaller vertex (buckets sized by a counting pass), found by a linear scan
/// (a vertex has a handful of edges).
class PairTable {
 public:
  PairTable(std::span<const Triangle> triangles, std::span<const std::uint32_t> map,
            std::size_t vertices)
      : start_(vertices + 1, 0) {
    for (const Triangle& t : triangles)
      for (int k = 0; k < 3; ++k) ++start_[lo(map, t[k], t[(k + 1) % 3]) + 1];
    for (std::size_t v = 0; v < vertices; ++v) start_[v + 1] += start_[v];
    fill_ = std::vector<std::uint32_t>(start_.begin(), start_.end() - 1);
    entries_.resize(start_.back());
  }
  /// The pair's id and whether it was new (ids count up from 0 in order of first appearance).
  std::pair<std::uint32_t, bool> find_or_add(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t l = std::min(a, b), h = std::max(a, b);
    for (std::uint32_t i = start_[l]; i < fill_[l]; ++i)
      if (entries_[i].other == h) return {entries_[i].id, false};
    entries_[fill_[l]++] = {h, next_};
    return {next_++, true};
  }

 private:
  static std::uint32_t lo(std::span<const std::uint32_t> map, std::uint32_t a, std::uint32_t b) {
    return map.empty() ? std::min(a, b) : std::min(map[a], map[b]);
  }
  struct Entry {
    std::uint32_t other, id;
  };
  std::vector<std::uint32_t> start_, fill_;
  std::vector<Entry> entries_;
  std::uint32_t next_ = 0;
};

}  // namespace

SubdivisionTopology subdivision_topology(std::span<const Triangle> triangles,
                                         std::span<const std::uint32_t> weld) {
  SubdivisionTopology t;
  const std::uint32_t nv = std::uint32_t(weld.size());
  t.base_vertices = nv;
  PairTable edge_ids(triangles, {}, nv), weld_ids(triangles, weld, nv);
  auto vertex_of_edge = [&](std::uint32_t a, std::uint32_t b) {
    const auto [j, fresh] = edge_ids.find_or_add(a, b);
    if (fresh) {
      const auto [e, wfresh] = weld_ids.find_or_add(weld[a], weld[b]);
      if (wfresh) {
        t.weld_edges.push_back({std::min(weld[a], weld[b]), std::max(weld[a], weld[b])});
        t.midpoint_vertex.push_back(nv + j);
      }
      t.edges.push_back({std::min(a, b), std::max(a, b)});
      t.midpoint_of.push_back(e);
    }
    return nv + j;
  };
  t.triangles.reserve(4 * triangles.size());
  for (const Triangle& tri : triangles) {
    const std::uint32_t a = tri[0], b = tri[1], c = tri[2];
    const std::uint32_t ab = vertex_of_edge(a, b);
    const std::uint32_t bc = vertex_of_edge(b, c);
    const std::uint32_t ca = vertex_of_edge(c, a);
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
