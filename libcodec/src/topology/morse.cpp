// The Morse function μ (spec/topology.md "μ"): per kept component, a coarse geodesic graph from
// meshoptimizer's simplifier, farthest-point geodesic sources weighted by the area of their
// geodesic Voronoi cells, Dijkstra from each, and interpolation back onto the full mesh.
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "graph.h"
#include "prepare.h"
#include "t3dv/topology.h"

namespace t3dv {
namespace td = topology_detail;
namespace {

struct LocalComponent {
  std::vector<std::uint32_t> vertices;  // input (welded) vertex ids
  std::vector<std::uint32_t> indices;   // local triangle corners
  std::vector<double> vertex_area;      // 1/3 of incident triangle areas
};

td::CsrGraph edge_graph(const std::vector<Vec3f>& pos, const std::vector<std::uint32_t>& local,
                        std::uint32_t n, const std::vector<std::uint32_t>& indices) {
  std::vector<std::pair<std::uint64_t, float>> edges;
  edges.reserve(indices.size());
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    for (int k = 0; k < 3; ++k) {
      std::uint32_t u = indices[i + k], v = indices[i + (k + 1) % 3];
      if (u == v) continue;
      if (u > v) std::swap(u, v);
      const float w = (pos[local[u]] - pos[local[v]]).norm();
      edges.emplace_back((std::uint64_t(u) << 32) | v, w);
    }
  }
  return td::make_csr(n, edges);
}

bool connected(const td::CsrGraph& g) {
  if (g.vertex_count() == 0) return true;
  std::vector<char> seen(g.vertex_count(), 0);
  std::vector<std::uint32_t> stack{0};
  seen[0] = 1;
  std::size_t count = 1;
  while (!stack.empty()) {
    const std::uint32_t v = stack.back();
    stack.pop_back();
    for (std::uint32_t e = g.offset[v]; e < g.offset[v + 1]; ++e) {
      if (!seen[g.target[e]]) {
        seen[g.target[e]] = 1;
        ++count;
        stack.push_back(g.target[e]);
      }
    }
  }
  return count == g.vertex_count();
}

// μ on the vertices of one component (local indexing), unnormalised.
std::vector<double> component_mu(const std::vector<Vec3f>& pos, const LocalComponent& lc,
                                 std::uint32_t coarse_target, std::uint32_t sources, int sweeps,
                                 bool exact) {
  const auto n = std::uint32_t(lc.vertices.size());
  const td::CsrGraph fine = edge_graph(pos, lc.vertices, n, lc.indices);
  td::Dijkstra dijkstra;
  std::vector<float> dist;
  std::vector<double> mu(n, 0.0);
  if (exact) {
    for (std::uint32_t s = 0; s < n; ++s) {
      if (lc.vertex_area[s] == 0) continue;
      dijkstra.run(fine, s, dist);
      for (std::uint32_t v = 0; v < n; ++v) mu[v] += lc.vertex_area[s] * double(dist[v]);
    }
    return mu;
  }

  // Coarse graph: simplified triangles (their vertices are a subset of the local vertices).
  std::vector<std::uint32_t> coarse_of;  // coarse id -> local id
  td::CsrGraph coarse;
  bool simplified = false;
  if (n > coarse_target + coarse_target / 2) {
    std::vector<float> local_pos(std::size_t(n) * 3);
    for (std::uint32_t v = 0; v < n; ++v) {
      for (int k = 0; k < 3; ++k) local_pos[std::size_t(v) * 3 + k] = pos[lc.vertices[v]][k];
    }
    std::vector<std::uint32_t> out(lc.indices.size());
    const std::size_t target_indices = std::size_t(coarse_target) * 2 * 3;
    const std::size_t count =
        meshopt_simplify(out.data(), lc.indices.data(), lc.indices.size(), local_pos.data(), n,
                         sizeof(float) * 3, target_indices, 1.0f, 0, nullptr);
    out.resize(count);
    std::vector<std::uint32_t> coarse_id(n, 0xffffffffu);
    for (std::uint32_t& v : out) {
      if (coarse_id[v] == 0xffffffffu) {
        coarse_id[v] = std::uint32_t(coarse_of.size());
        coarse_of.push_back(v);
      }
      v = coarse_id[v];
    }
    std::vector<std::uint32_t> coarse_global(coarse_of.size());
    for (std::size_t i = 0; i < coarse_of.size(); ++i) coarse_global[i] = lc.vertices[coarse_of[i]];
    coarse = edge_graph(pos, coarse_global, std::uint32_t(coarse_of.size()), out);
    // The simplifier keeps connectivity in practice; if it ever does not, use the full graph.
    simplified = coarse_of.size() >= 4 && connected(coarse);
  }
  if (!simplified) {
    coarse_of.resize(n);
    std::iota(coarse_of.begin(), coarse_of.end(), 0u);
    coarse = fine;
  }
  const auto nc = std::uint32_t(coarse_of.size());

  // Assign every fine vertex to its geodesically nearest coarse vertex; coarse areas.
  std::vector<float> fine_dist;
  std::vector<std::uint32_t> nearest;
  if (simplified) {
    dijkstra.run_multi(fine, coarse_of, fine_dist, nearest);
  } else {
    nearest.resize(n);
    std::iota(nearest.begin(), nearest.end(), 0u);
  }
  std::vector<double> coarse_area(nc, 0.0);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (nearest[v] < nc) coarse_area[nearest[v]] += lc.vertex_area[v];
  }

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
  for (std::uint32_t v = 0; v < nc; ++v) weight[cell[v]] += coarse_area[v];
  std::vector<double> mu_c(nc, 0.0);
  for (std::uint32_t i = 0; i < k; ++i) {
    const float* d = all_dist.data() + std::size_t(i) * nc;
    for (std::uint32_t v = 0; v < nc; ++v) mu_c[v] += weight[i] * double(d[v]);
  }
  if (!simplified) return mu_c;

  // Back to the full mesh: nearest coarse value, then Gauss-Seidel sweeps of the uniform
  // Laplacian with the coarse vertices fixed (a harmonic interpolation between them).
  std::vector<char> fixed(n, 0);
  for (std::uint32_t c = 0; c < nc; ++c) fixed[coarse_of[c]] = 1;
  for (std::uint32_t v = 0; v < n; ++v) mu[v] = mu_c[nearest[v]];
  for (std::uint32_t c = 0; c < nc; ++c) mu[coarse_of[c]] = mu_c[c];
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
