// The Morse function μ (spec/topology.md "μ"): per kept component, a coarse geodesic graph by
// connected grid clustering, farthest-point geodesic sources weighted by the area of their
// geodesic Voronoi cells, Dijkstra from each, and smoothing back onto the full mesh.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "graph.h"
#include "prepare.h"
#include "t3dv/internal/topology.h"

namespace t3dv {
namespace td = topology_detail;
namespace {

struct LocalComponent {
  std::vector<std::uint32_t> vertices;  // input (welded) vertex ids
  std::vector<std::uint32_t> indices;   // local triangle corners
  std::vector<double> vertex_area;      // 1/3 of incident triangle areas
};

// The edge graph of a triangle list, built per vertex from its incident triangles (no global
// sort); weights are Euclidean edge lengths.
td::CsrGraph edge_graph(const std::vector<Vec3f>& pos, const std::vector<std::uint32_t>& local,
                        std::uint32_t n, const std::vector<std::uint32_t>& indices) {
  std::vector<std::uint32_t> off(std::size_t(n) + 1, 0), tri(indices.size());
  for (std::uint32_t v : indices) ++off[v + 1];
  for (std::uint32_t v = 0; v < n; ++v) off[v + 1] += off[v];
  {
    std::vector<std::uint32_t> fill(off.begin(), off.end() - 1);
    for (std::size_t i = 0; i < indices.size(); ++i) tri[fill[indices[i]]++] = std::uint32_t(i / 3);
  }
  td::CsrGraph g;
  g.offset.assign(std::size_t(n) + 1, 0);
  g.target.reserve(indices.size() * 2);
  g.weight.reserve(indices.size() * 2);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::size_t begin = g.target.size();
    for (std::uint32_t i = off[v]; i < off[v + 1]; ++i) {
      const std::uint32_t* c = &indices[std::size_t(tri[i]) * 3];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = c[k];
        if (u == v) continue;
        bool seen = false;
        for (std::size_t j = begin; j < g.target.size(); ++j) seen = seen || g.target[j] == u;
        if (!seen) {
          g.target.push_back(u);
          g.weight.push_back((pos[local[u]] - pos[local[v]]).norm());
        }
      }
    }
    g.offset[v + 1] = std::uint32_t(g.target.size());
  }
  return g;
}

// Coarse geodesic graph by geodesic clustering: seeds are picked greedily in vertex order, each
// covering the vertices within graph distance `radius`; every vertex joins its geodesically
// nearest seed (one multi-source Dijkstra), so clusters are connected on the surface (parts close
// in space but not on the surface, e.g. a hand near the hip, never merge) and the result does
// not depend on the mesh's placement. Coarse edges join adjacent clusters, weighted by the
// distance between the clusters' area centroids: on a thin limb a cluster is a ring whose
// centroid lies on the limb's axis, so paths do not zigzag from side to side (seed-to-seed
// weights overestimate limb lengths by their width; measured max |ΔμN| 0.064 vs 0.043).
struct CoarseGraph {
  td::CsrGraph graph;
  std::vector<std::uint32_t> seeds;    // local vertex of each cluster
  std::vector<std::uint32_t> cluster;  // per local vertex
  std::vector<double> area;            // per cluster
};

CoarseGraph cluster_graph(const std::vector<Vec3f>& pos, const td::CsrGraph& fine,
                          const LocalComponent& lc, float radius, td::Dijkstra& dijkstra) {
  const std::uint32_t n = fine.vertex_count();
  CoarseGraph cg;
  // Greedy covering with a bounded Dijkstra per seed.
  std::vector<float> reach(n, td::kInfinity);
  std::vector<std::uint32_t> touched;
  std::vector<char> covered(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (covered[v]) continue;
    cg.seeds.push_back(v);
    dijkstra.run_bounded(fine, v, radius, reach, touched);
    for (std::uint32_t t : touched) {
      covered[t] = 1;
      reach[t] = td::kInfinity;
    }
  }
  std::vector<float> dist;
  dijkstra.run_multi(fine, cg.seeds, dist, cg.cluster);
  const auto nc = std::uint32_t(cg.seeds.size());
  cg.area.assign(nc, 0.0);
  for (std::uint32_t v = 0; v < n; ++v) cg.area[cg.cluster[v]] += lc.vertex_area[v];
  std::vector<Vec3d> centroid(nc, Vec3d::Zero());
  for (std::uint32_t v = 0; v < n; ++v)
    centroid[cg.cluster[v]] += lc.vertex_area[v] * pos[lc.vertices[v]].cast<double>();
  for (std::uint32_t c = 0; c < nc; ++c) centroid[c] /= std::max(cg.area[c], 1e-300);
  std::vector<std::pair<std::uint64_t, float>> edges;
  for (std::uint32_t u = 0; u < n; ++u) {
    for (std::uint32_t e = fine.offset[u]; e < fine.offset[u + 1]; ++e) {
      const std::uint32_t v = fine.target[e];
      std::uint32_t a = cg.cluster[u], b = cg.cluster[v];
      if (a >= b) continue;  // each boundary edge once (from the smaller cluster's side)
      edges.emplace_back((std::uint64_t(a) << 32) | b, float((centroid[a] - centroid[b]).norm()));
    }
  }
  cg.graph = td::make_csr(nc, edges);
  return cg;
}

// μ on the vertices of one component (local indexing), unnormalised.
std::vector<double> component_mu(const std::vector<Vec3f>& pos, const LocalComponent& lc,
                                 std::uint32_t coarse_target, std::uint32_t sources, int sweeps,
                                 bool exact) {
  const auto n = std::uint32_t(lc.vertices.size());
  td::Dijkstra dijkstra;
  std::vector<float> dist;
  std::vector<double> mu(n, 0.0);
  if (exact) {
    const td::CsrGraph fine = edge_graph(pos, lc.vertices, n, lc.indices);
    for (std::uint32_t s = 0; s < n; ++s) {
      if (lc.vertex_area[s] == 0) continue;
      dijkstra.run(fine, s, dist);
      for (std::uint32_t v = 0; v < n; ++v) mu[v] += lc.vertex_area[s] * double(dist[v]);
    }
    return mu;
  }

  const td::CsrGraph fine = edge_graph(pos, lc.vertices, n, lc.indices);
  CoarseGraph cg;
  const bool clustered = n > coarse_target + coarse_target / 2;
  if (clustered) {
    double area = 0;
    for (double a : lc.vertex_area) area += a;
    // Seeds cover discs of this radius; packing leaves about one seed per 2.2 r² of area.
    cg = cluster_graph(pos, fine, lc, float(std::sqrt(area / (2.2 * double(coarse_target)))),
                       dijkstra);
  } else {
    cg.graph = fine;
    cg.cluster.resize(n);
    std::iota(cg.cluster.begin(), cg.cluster.end(), 0u);
    cg.area = lc.vertex_area;
  }
  const td::CsrGraph& coarse = cg.graph;
  const auto nc = coarse.vertex_count();

  // Farthest-point sources on the coarse graph, starting from the vertex farthest from
  // coarse vertex 0 (so the start does not depend on vertex order much).
  const std::uint32_t k = std::max<std::uint32_t>(1, std::min(sources, nc));
  std::vector<float> mind(nc, td::kInfinity);
  std::vector<std::uint32_t> cell(nc, 0);
  std::vector<float> all_dist(std::size_t(k) * nc);
  dijkstra.run(coarse, 0, dist);
  std::uint32_t next = std::uint32_t(std::max_element(dist.begin(), dist.end()) - dist.begin());
  for (std::uint32_t i = 0; i < k; ++i) {
    dijkstra.run(coarse, next, dist);
    std::copy(dist.begin(), dist.end(), all_dist.begin() + std::ptrdiff_t(i) * nc);
    float best = -1;
    std::uint32_t arg = 0;
    for (std::uint32_t v = 0; v < nc; ++v) {
      if (dist[v] < mind[v]) {
        mind[v] = dist[v];
        cell[v] = i;
      }
      if (mind[v] > best) {
        best = mind[v];
        arg = v;
      }
    }
    next = arg;
  }
  std::vector<double> weight(k, 0.0);
  for (std::uint32_t v = 0; v < nc; ++v) weight[cell[v]] += cg.area[v];
  std::vector<double> mu_c(nc, 0.0);
  for (std::uint32_t i = 0; i < k; ++i) {
    const float* d = all_dist.data() + std::size_t(i) * nc;
    for (std::uint32_t v = 0; v < nc; ++v) mu_c[v] += weight[i] * double(d[v]);
  }
  for (std::uint32_t v = 0; v < n; ++v) mu[v] = mu_c[cg.cluster[v]];
  if (!clustered) return mu;

  // Back to the full mesh: the cluster's value, then Gauss-Seidel sweeps of the uniform
  // Laplacian with the seeds fixed (a harmonic interpolation between them).
  std::vector<char> fixed(n, 0);
  for (std::uint32_t v : cg.seeds) fixed[v] = 1;
  for (int s = 0; s < sweeps; ++s) {
    for (std::uint32_t v = 0; v < n; ++v) {
      if (fixed[v] || fine.offset[v] == fine.offset[v + 1]) continue;
      double sum = 0;
      for (std::uint32_t e = fine.offset[v]; e < fine.offset[v + 1]; ++e) sum += mu[fine.target[e]];
      mu[v] = sum / double(fine.offset[v + 1] - fine.offset[v]);
    }
  }
  return mu;
}

}  // namespace

Result<MorseFunction> compute_morse_function(const Mesh& mesh, const TopologyOptions& options) {
  if (options.levels < kMinReebLevels || options.levels > kMaxReebLevels) {
    return invalid_argument("Reeb graph levels must be in [" + std::to_string(kMinReebLevels) +
                            ", " + std::to_string(kMaxReebLevels) + "], got " +
                            std::to_string(options.levels));
  }
  if (!(options.island_fraction >= 0 && options.island_fraction < 1) || options.sources == 0 ||
      options.coarse_vertices < 16 || options.smoothing_sweeps < 0) {
    return invalid_argument("topology options out of range");
  }
  T3DV_RETURN_IF_ERROR(validate_mesh(mesh, "mesh").status());
  if (mesh.positions.size() >= 0xffffffffu) return limit_exceeded("mesh has too many vertices");

  td::PreparedMesh pm = td::prepare_mesh(mesh, options.island_fraction);
  MorseFunction mf;
  const std::size_t nv = mesh.positions.size();
  mf.mu.assign(nv, std::numeric_limits<float>::quiet_NaN());
  mf.component = pm.vertex_component;
  mf.weld = pm.weld;
  mf.total_area = pm.total_area;
  mf.island_area = pm.island_area;
  mf.island_count = pm.island_count;
  const std::size_t nc = pm.component_area.size();
  double kept = 0;
  for (double a : pm.component_area) kept += a;

  // Local vertex lists and triangles of each kept component.
  std::vector<LocalComponent> comps(nc);
  std::vector<std::uint32_t> local(nv, 0xffffffffu);
  for (std::size_t t = 0; t < pm.triangles.size(); ++t) {
    const std::int32_t c = pm.triangle_component[t];
    if (c < 0) continue;
    LocalComponent& lc = comps[std::size_t(c)];
    for (std::uint32_t v : pm.triangles[t]) {
      if (local[v] == 0xffffffffu) {
        local[v] = std::uint32_t(lc.vertices.size());
        lc.vertices.push_back(v);
        lc.vertex_area.push_back(0);
      }
      lc.indices.push_back(local[v]);
      lc.vertex_area[local[v]] += pm.triangle_area[t] / 3.0;
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    const LocalComponent& lc = comps[c];
    const double share = pm.component_area[c] / kept;
    const auto coarse_target =
        std::max<std::uint32_t>(64, std::uint32_t(std::lround(options.coarse_vertices * share)));
    const auto sources = std::max<std::uint32_t>(
        options.min_sources_per_component, std::uint32_t(std::lround(options.sources * share)));
    const std::vector<double> mu = component_mu(mesh.positions, lc, coarse_target, sources,
                                                options.smoothing_sweeps, options.exact);
    // Normalise to [0,1]; a constant μ (e.g. one equilateral triangle) normalises to 0.
    const auto [lo, hi] = std::minmax_element(mu.begin(), mu.end());
    const double range = *hi - *lo;
    MorseFunction::Component mc;
    mc.area = pm.component_area[c];
    mc.min_vertex = lc.vertices[std::size_t(lo - mu.begin())];
    mc.max_vertex = lc.vertices[std::size_t(hi - mu.begin())];
    mf.components.push_back(mc);
    for (std::size_t i = 0; i < lc.vertices.size(); ++i) {
      float x = range > 1e-12 * std::abs(*hi) ? float((mu[i] - *lo) / range) : 0.0f;
      x = std::clamp(x, 0.0f, 1.0f);
      // No vertex may sit exactly on an interior interval boundary (k / 2^kMaxReebLevels),
      // so every triangle's pieces have positive area: nudge such values upward.
      const float scaled = x * float(1 << kMaxReebLevels);
      if (x > 0 && x < 1 && scaled == std::floor(scaled)) x = std::nextafter(x, 2.0f);
      mf.mu[lc.vertices[i]] = x;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) mf.mu[v] = mf.mu[pm.weld[v]];
  return mf;
}

}  // namespace t3dv
