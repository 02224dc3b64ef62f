// The augmented multiresolution Reeb graph (spec/topology.md "aMRG"). μN is linear on every
// triangle; each triangle is cut into one convex piece per μN interval it spans, pieces of the
// same interval that share an edge segment are joined, and a region's area, centroid and second
// moments are integrated exactly over its pieces. Coarser levels merge interval pairs.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "t3dv/internal/disjoint_sets.h"
#include "t3dv/internal/topology.h"

namespace t3dv {
namespace {

// Integrals of one region (or of a coarser node, as sums).
struct Accum {
  double area = 0;
  Vec3d m1 = Vec3d::Zero();
  Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
  Vec3d point_sum = Vec3d::Zero();  // fallback centroid for zero-area regions
  double point_count = 0;
  float mu_min = 2, mu_max = -1;
  std::uint32_t component = 0, interval = 0;
  std::uint32_t un = 0, dn = 0, ue = 0, de = 0;
  std::uint32_t first_seen = 0;  // deterministic tie-break: order of creation
  void add(const Accum& o) {
    area += o.area;
    m1 += o.m1;
    m2 += o.m2;
    point_sum += o.point_sum;
    point_count += o.point_count;
    mu_min = std::min(mu_min, o.mu_min);
    mu_max = std::max(mu_max, o.mu_max);
    un += o.un;
    dn += o.dn;
    ue += o.ue;
    de += o.de;
  }
};

struct PolyVertex {
  Vec3d p;
  double mu;
};

// Clips a convex polygon against mu >= bound (keep_above) or mu <= bound.
int clip(const PolyVertex* in, int n, PolyVertex* out, double bound, bool keep_above) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const PolyVertex& a = in[i];
    const PolyVertex& b = in[(i + 1) % n];
    const bool ia = keep_above ? a.mu >= bound : a.mu <= bound;
    const bool ib = keep_above ? b.mu >= bound : b.mu <= bound;
    if (ia) out[m++] = a;
    if (ia != ib) {
      const double t = (bound - a.mu) / (b.mu - a.mu);
      out[m++] = {a.p + t * (b.p - a.p), bound};
    }
  }
  return m;
}

void integrate(const PolyVertex* poly, int n, Accum& acc) {
  for (int i = 0; i < n; ++i) {
    acc.point_sum += poly[i].p;
    acc.mu_min = std::min(acc.mu_min, float(poly[i].mu));
    acc.mu_max = std::max(acc.mu_max, float(poly[i].mu));
  }
  acc.point_count += n;
  for (int i = 1; i + 1 < n; ++i) {
    const Vec3d& a = poly[0].p;
    const Vec3d& b = poly[i].p;
    const Vec3d& c = poly[i + 1].p;
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Vec3d s = a + b + c;
    acc.area += area;
    acc.m1 += area / 3.0 * s;
    acc.m2 += area / 12.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
}

std::uint32_t interval_of(float mu, int intervals) {
  const auto k = std::int64_t(std::floor(double(mu) * intervals));
  return std::uint32_t(std::clamp<std::int64_t>(k, 0, intervals - 1));
}

void finish_geometry(const Accum& acc, ReebNode& node) {
  Vec3d c;
  if (acc.area > 0) {
    c = acc.m1 / acc.area;
    Eigen::Matrix3d cov = acc.m2 / acc.area - c * c.transpose();
    cov = 0.5 * (cov + cov.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    for (int i = 0; i < 3; ++i) {
      Vec3d axis = es.eigenvectors().col(2 - i).normalized();  // decreasing eigenvalue
      // Sign convention: the largest-magnitude coordinate is positive.
      Eigen::Index big = 0;
      axis.cwiseAbs().maxCoeff(&big);
      if (axis[big] < 0) axis = -axis;
      if (!axis.allFinite()) axis = Vec3d::Unit(i);
      node.axes[std::size_t(i)] = axis.cast<float>();
      node.axis_sigma[i] = float(std::sqrt(std::max(0.0, es.eigenvalues()[2 - i])));
    }
  } else {
    c = acc.point_count > 0 ? Vec3d(acc.point_sum / acc.point_count) : Vec3d::Zero();
  }
  node.centroid = c.cast<float>();
}

/// A kept triangle (welded corners) with the μN intervals [klo, khi] it spans; its pieces, one
/// per interval, are numbered piece, piece + 1, ... .
struct KeptTriangle {
  Triangle v;
  std::uint32_t klo, khi, piece;
};

/// The triangles cut into pieces (spec/topology.md §3): the triangles of kept components whose
/// welded corners are distinct.
struct Pieces {
  std::vector<KeptTriangle> tris;
  std::uint32_t count = 0;
  std::uint32_t of(const KeptTriangle& t, std::uint32_t k) const { return t.piece + k - t.klo; }
};

Pieces cut_pieces(const Mesh& mesh, const MorseFunction& morse, int intervals) {
  Pieces p;
  p.tris.reserve(mesh.triangles.size());
  for (const Triangle& in : mesh.triangles) {
    const Triangle w{morse.weld[in[0]], morse.weld[in[1]], morse.weld[in[2]]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
    if (morse.component[w[0]] < 0) continue;
    const float a = morse.mu[w[0]], b = morse.mu[w[1]], c = morse.mu[w[2]];
    const std::uint32_t klo = interval_of(std::min({a, b, c}), intervals);
    const std::uint32_t khi = interval_of(std::max({a, b, c}), intervals);
    p.tris.push_back({w, klo, khi, p.count});
    p.count += khi - klo + 1;
  }
  return p;
}

/// Vertex -> incident kept triangles, as offsets into one list.
struct Incidence {
  std::vector<std::uint32_t> offset, tris;
  std::uint32_t count(std::size_t v) const { return offset[v + 1] - offset[v]; }
};

Incidence incident_triangles(const std::vector<KeptTriangle>& tris, std::size_t nv) {
  Incidence inc;
  inc.offset.assign(nv + 1, 0);
  for (const KeptTriangle& t : tris)
    for (std::uint32_t v : t.v) ++inc.offset[v + 1];
  for (std::size_t v = 0; v < nv; ++v) inc.offset[v + 1] += inc.offset[v];
  inc.tris.resize(inc.offset[nv]);
  std::vector<std::uint32_t> fill(inc.offset.begin(), inc.offset.end() - 1);
  for (std::uint32_t t = 0; t < tris.size(); ++t)
    for (std::uint32_t v : tris[t].v) inc.tris[fill[v]++] = t;
  return inc;
}

/// The connected pieces: same-interval pieces across shared edges (any number of triangles per
/// edge), and pieces touching at a vertex (non-manifold "bow-tie" vertices), so that every
/// component is connected at level 0.
detail::DisjointSets join_pieces(const Pieces& p, const Incidence& inc, const MorseFunction& morse,
                                 int intervals) {
  detail::DisjointSets uf(p.count);
  const auto& tris = p.tris;
  for (std::uint32_t t = 0; t < tris.size(); ++t) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = tris[t].v[std::size_t(e)], v = tris[t].v[std::size_t((e + 1) % 3)];
      const float mu_u = morse.mu[u], mu_v = morse.mu[v];
      const std::uint32_t elo = interval_of(std::min(mu_u, mu_v), intervals);
      const std::uint32_t ehi = interval_of(std::max(mu_u, mu_v), intervals);
      for (std::uint32_t i = inc.offset[u]; i < inc.offset[u + 1]; ++i) {
        const std::uint32_t t2 = inc.tris[i];
        if (t2 <= t) continue;
        const Triangle& o = tris[t2].v;
        if (o[0] != v && o[1] != v && o[2] != v) continue;
        for (std::uint32_t k = elo; k <= ehi; ++k) uf.unite(p.of(tris[t], k), p.of(tris[t2], k));
      }
    }
  }
  for (std::size_t w = 0; w < inc.offset.size() - 1; ++w) {
    if (inc.count(w) < 2) continue;
    const std::uint32_t k = interval_of(morse.mu[w], intervals);
    const KeptTriangle& t0 = tris[inc.tris[inc.offset[w]]];
    for (std::uint32_t i = inc.offset[w] + 1; i < inc.offset[w + 1]; ++i)
      uf.unite(p.of(t0, k), p.of(tris[inc.tris[i]], k));
  }
  return uf;
}

/// The finest level's regions: one per set of joined pieces, numbered in order of first
/// appearance, integrated exactly over their pieces, with their edges (lower interval first)
/// and edge counts.
struct Regions {
  std::vector<std::uint32_t> of_piece;
  std::vector<Accum> nodes;
  std::vector<std::uint64_t> edges;  ///< (lower region << 32) | upper region, sorted
};

Regions finest_regions(const Mesh& mesh, const MorseFunction& morse, const Pieces& p,
                       detail::DisjointSets& uf, int intervals) {
  Regions out;
  out.of_piece.assign(p.count, 0);
  std::vector<std::uint32_t> root_region(p.count, 0xffffffffu);
  for (const KeptTriangle& t : p.tris) {
    for (std::uint32_t k = t.klo; k <= t.khi; ++k) {
      const std::uint32_t piece = p.of(t, k);
      const std::uint32_t root = uf.find(piece);
      if (root_region[root] == 0xffffffffu) {
        root_region[root] = std::uint32_t(out.nodes.size());
        Accum a;
        a.component = std::uint32_t(morse.component[t.v[0]]);
        a.interval = k;
        a.first_seen = std::uint32_t(out.nodes.size());
        out.nodes.push_back(a);
      }
      out.of_piece[piece] = root_region[root];
    }
  }
  for (const KeptTriangle& t : p.tris) {
    PolyVertex tri[3];
    for (int i = 0; i < 3; ++i) {
      tri[i] = {mesh.positions[t.v[std::size_t(i)]].cast<double>(),
                double(morse.mu[t.v[std::size_t(i)]])};
    }
    for (std::uint32_t k = t.klo; k <= t.khi; ++k) {
      PolyVertex a[8], b[8];
      int n = 3;
      std::copy(tri, tri + 3, a);
      if (k > t.klo) {
        n = clip(a, n, b, double(k) / intervals, true);
        std::copy(b, b + n, a);
      }
      if (k < t.khi) {
        n = clip(a, n, b, double(k + 1) / intervals, false);
        std::copy(b, b + n, a);
      }
      const std::uint32_t region = out.of_piece[p.of(t, k)];
      if (n >= 1) integrate(a, n, out.nodes[region]);
      if (k < t.khi)
        out.edges.push_back((std::uint64_t(region) << 32) | out.of_piece[p.of(t, k + 1)]);
    }
  }
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  for (std::uint64_t key : out.edges) {
    ++out.nodes[key >> 32].un;
    ++out.nodes[key & 0xffffffffu].dn;
  }
  for (Accum& r : out.nodes) {
    r.ue = r.un == 0;
    r.de = r.dn == 0;
  }
  return out;
}

/// Every level from fine to coarse: nodes[r], edges[r] (lower-interval node first) and
/// parent_of[r][i], the index of node i's parent at level r-1.
struct Levels {
  std::vector<std::vector<Accum>> nodes;
  std::vector<std::vector<std::uint64_t>> edges;
  std::vector<std::vector<std::uint32_t>> parent_of;
};

/// Coarser levels merge interval pairs: connected nodes of intervals 2j and 2j+1 at level r+1
/// are one node of interval j at level r.
Levels coarsen(int levels, std::vector<Accum> finest, std::vector<std::uint64_t> finest_edges) {
  Levels L;
  L.nodes.resize(std::size_t(levels) + 1);
  L.edges.resize(std::size_t(levels) + 1);
  L.parent_of.resize(std::size_t(levels) + 1);
  L.nodes[std::size_t(levels)] = std::move(finest);
  L.edges[std::size_t(levels)] = std::move(finest_edges);
  for (int r = levels - 1; r >= 0; --r) {
    const auto& fine = L.nodes[std::size_t(r) + 1];
    const auto& fine_edges = L.edges[std::size_t(r) + 1];
    detail::DisjointSets luf(fine.size());
    for (std::uint64_t key : fine_edges) {
      const auto m = std::uint32_t(key >> 32), n = std::uint32_t(key & 0xffffffffu);
      if (fine[m].interval / 2 == fine[n].interval / 2) luf.unite(m, n);
    }
    auto& coarse = L.nodes[std::size_t(r)];
    auto& parents = L.parent_of[std::size_t(r) + 1];
    parents.assign(fine.size(), 0);
    std::vector<std::uint32_t> root_node(fine.size(), 0xffffffffu);
    for (std::uint32_t i = 0; i < fine.size(); ++i) {
      const std::uint32_t root = luf.find(i);
      if (root_node[root] == 0xffffffffu) {
        root_node[root] = std::uint32_t(coarse.size());
        Accum a;
        a.component = fine[i].component;
        a.interval = fine[i].interval / 2;
        a.first_seen = std::uint32_t(coarse.size());
        coarse.push_back(a);
      }
      parents[i] = root_node[root];
      coarse[parents[i]].add(fine[i]);
    }
    auto& edges = L.edges[std::size_t(r)];
    for (std::uint64_t key : fine_edges) {
      const auto m = std::uint32_t(key >> 32), n = std::uint32_t(key & 0xffffffffu);
      if (parents[m] != parents[n]) edges.push_back((std::uint64_t(parents[m]) << 32) | parents[n]);
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  }
  return L;
}

/// The graph's nodes in their final order: level by level; level 0 by (component, interval,
/// -area), finer levels by (parent's final index, interval, -area); creation order breaks exact
/// ties. Returns each level's final index of its nodes.
std::vector<std::vector<std::uint32_t>> add_nodes(const Levels& L, int levels, double kept,
                                                  ReebGraph& g) {
  std::vector<std::vector<std::uint32_t>> final_index(std::size_t(levels) + 1);
  g.level_offset.push_back(0);
  for (int r = 0; r <= levels; ++r) {
    const auto& nodes = L.nodes[std::size_t(r)];
    std::vector<std::uint32_t> order(nodes.size());
    std::iota(order.begin(), order.end(), 0u);
    std::vector<std::uint32_t> parent_final(nodes.size(), 0);
    if (r > 0) {
      for (std::uint32_t i = 0; i < nodes.size(); ++i) {
        parent_final[i] = final_index[std::size_t(r) - 1][L.parent_of[std::size_t(r)][i]];
      }
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
      const Accum& a = nodes[x];
      const Accum& b = nodes[y];
      if (r > 0 && parent_final[x] != parent_final[y]) return parent_final[x] < parent_final[y];
      if (a.component != b.component) return a.component < b.component;
      if (a.interval != b.interval) return a.interval < b.interval;
      if (a.area != b.area) return a.area > b.area;
      return a.first_seen < b.first_seen;
    });
    auto& fi = final_index[std::size_t(r)];
    fi.assign(nodes.size(), 0);
    const auto base = std::uint32_t(g.nodes.size());
    double len_sum = 0;
    for (const Accum& a : nodes) len_sum += double(a.mu_max - a.mu_min);
    for (std::uint32_t j = 0; j < order.size(); ++j) {
      const Accum& a = nodes[order[j]];
      fi[order[j]] = base + j;
      ReebNode n;
      n.level = std::uint8_t(r);
      n.interval = std::uint16_t(a.interval);
      n.component = std::uint16_t(a.component);
      n.parent = r > 0 ? NodeIndex(parent_final[order[j]]) : NodeIndex::invalid();
      n.area = kept > 0 ? float(a.area / kept) : 0.0f;
      n.mu_min = a.mu_min;
      n.mu_max = a.mu_max;
      n.length = len_sum > 0 ? float(double(a.mu_max - a.mu_min) / len_sum) : 0.0f;
      n.un = std::uint16_t(std::min<std::uint32_t>(a.un, 0xffff));
      n.dn = std::uint16_t(std::min<std::uint32_t>(a.dn, 0xffff));
      n.ue = std::uint16_t(std::min<std::uint32_t>(a.ue, 0xffff));
      n.de = std::uint16_t(std::min<std::uint32_t>(a.de, 0xffff));
      finish_geometry(a, n);
      g.nodes.push_back(n);
    }
    g.level_offset.push_back(std::uint32_t(g.nodes.size()));
  }
  return final_index;
}

/// Children ranges (contiguous thanks to the parent-major order), the components (their level-0
/// node: one per component, as a component is connected) and each node's cord.
void link_nodes(double kept, ReebGraph& g) {
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
    const NodeIndex p = g.nodes[i].parent;
    if (!p.valid()) continue;
    ReebNode& pn = g.nodes[p.value()];
    if (pn.child_count == 0) pn.first_child = i;
    ++pn.child_count;
  }
  for (std::uint32_t i = g.level_offset[0]; i < g.level_offset[1]; ++i) {
    ReebComponent c;
    c.area = g.nodes[i].area;
    c.centroid = g.nodes[i].centroid;
    c.root = NodeIndex(i);
    g.components.push_back(c);
  }
  for (ReebNode& n : g.nodes) {
    const double comp_area = double(g.components[n.component].area) * kept;
    n.cord =
        comp_area > 0
            ? float((n.centroid - g.components[n.component].centroid).norm() / std::sqrt(comp_area))
            : 0.0f;
  }
}

/// Every level's edges in final node indices, sorted.
void add_edges(const Levels& L, int levels,
               const std::vector<std::vector<std::uint32_t>>& final_index, ReebGraph& g) {
  g.edge_level_offset.push_back(0);
  for (int r = 0; r <= levels; ++r) {
    std::vector<ReebEdge> es;
    for (std::uint64_t key : L.edges[std::size_t(r)]) {
      std::uint32_t a = final_index[std::size_t(r)][key >> 32];
      std::uint32_t b = final_index[std::size_t(r)][key & 0xffffffffu];
      if (a > b) std::swap(a, b);
      es.push_back({NodeIndex(a), NodeIndex(b)});
    }
    std::sort(es.begin(), es.end(), [](const ReebEdge& x, const ReebEdge& y) {
      return x.a != y.a ? x.a < y.a : x.b < y.b;
    });
    g.edges.insert(g.edges.end(), es.begin(), es.end());
    g.edge_level_offset.push_back(std::uint32_t(g.edges.size()));
  }
}

}  // namespace

Result<ReebGraph> build_reeb_graph(const Mesh& mesh, const MorseFunction& morse,
                                   const TopologyOptions& options) {
  const int R = options.levels;
  if (R < kMinReebLevels || R > kMaxReebLevels) {
    return invalid_argument("Reeb graph levels must be in [1, 5], got " + std::to_string(R));
  }
  const std::size_t nv = mesh.positions.size();
  if (morse.mu.size() != nv || morse.weld.size() != nv || morse.component.size() != nv) {
    return invalid_argument("Morse function does not belong to this mesh");
  }
  const int M = 1 << R;
  const Pieces pieces = cut_pieces(mesh, morse, M);
  const Incidence inc = incident_triangles(pieces.tris, nv);
  detail::DisjointSets joined = join_pieces(pieces, inc, morse, M);
  Regions regions = finest_regions(mesh, morse, pieces, joined, M);
  const std::vector<std::uint32_t> piece_region = std::move(regions.of_piece);
  const Levels levels = coarsen(R, std::move(regions.nodes), std::move(regions.edges));

  ReebGraph g;
  g.levels = R;
  g.island_area = morse.island_area;
  g.island_count = morse.island_count;
  double kept = 0;
  for (const Accum& a : levels.nodes[0]) kept += a.area;
  g.kept_area = kept;
  const auto final_index = add_nodes(levels, R, kept, g);
  link_nodes(kept, g);
  add_edges(levels, R, final_index, g);
  // Vertex -> finest node: the region of its interval in any incident triangle.
  g.vertex_node.assign(nv, NodeIndex::invalid());
  g.vertex_mu.assign(nv, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t w = morse.weld[v];
    if (inc.count(w) == 0) continue;
    const KeptTriangle& t = pieces.tris[inc.tris[inc.offset[w]]];
    const std::uint32_t k = std::clamp(interval_of(morse.mu[w], M), t.klo, t.khi);
    g.vertex_node[v] = NodeIndex(final_index[std::size_t(R)][piece_region[pieces.of(t, k)]]);
    g.vertex_mu[v] = morse.mu[w];
  }
  compute_extrinsic_attributes(g);
  return g;
}

void compute_extrinsic_attributes(ReebGraph& g) {
  // From the stored float fields only, so a reader recomputes bit-identical values.
  for (ReebNode& n : g.nodes) {
    const ReebComponent& c = g.components[n.component];
    const double comp_area = double(c.area) * g.kept_area;
    if (!(comp_area > 0)) {
      n.axial = n.radial = 0;
      continue;
    }
    const Vec3d e1 = g.nodes[c.root.value()].axes[0].cast<double>();
    const Vec3d d = (n.centroid - c.centroid).cast<double>() / std::sqrt(comp_area);
    const double h = d.dot(e1);
    n.axial = float(std::abs(h));
    n.radial = float((d - h * e1).norm());
    if (!std::isfinite(n.axial) || !std::isfinite(n.radial)) n.axial = n.radial = 0;
  }
}

Result<ReebGraph> analyze_mesh(const Mesh& mesh, const TopologyOptions& options) {
  T3DV_ASSIGN_OR_RETURN(MorseFunction morse, compute_morse_function(mesh, options));
  return build_reeb_graph(mesh, morse, options);
}

}  // namespace t3dv
