// SIM (spec/topology.md "SIM"): coarse-to-fine matching of topologically consistent node pairs
// with area/length "capacities", scored fine-to-coarse (a coarse pair's position agreement may
// come from its children's), summed over levels, normalised to [0,1] and calibrated.
#include <algorithm>
#include <cmath>

#include "t3dv/internal/topology.h"

namespace t3dv {
namespace {

struct Candidate {
  float potential;   // the most this pair can contribute
  float difference;  // attribute difference: smaller wins ties
  std::uint32_t m, n;
  std::uint32_t parent;  // index of the parents' flow on the previous level
};

struct Flow {
  std::uint32_t m, n;
  float fa, fl;  // area and length flows
  float kappa;   // position agreement of the pair itself
  std::uint32_t parent;
  double child_flow, child_kappa;  // Σ f_a and Σ f_a·κ' over the children's flows
  float contribution;
};

// Per-thread scratch space: after warm-up, a comparison allocates nothing.
struct Workspace {
  std::vector<Candidate> candidates;
  std::vector<Flow> level[kMaxReebLevels + 1];
  std::vector<Flow> finest;
  std::vector<float> cap_a[2], cap_l[2];
  std::vector<std::uint32_t> stamp[2];
  std::uint32_t epoch = 0;
};

Workspace& workspace() {
  thread_local Workspace ws;
  return ws;
}

// Position agreement κ ∈ [0,1] of two regions, from their place in their component's
// principal frame (axial, radial): 1 when equal, 0 from cord_scale apart.
inline float kappa(const ReebNode& m, const ReebNode& n, const SimWeights& w) {
  const float da = m.axial - n.axial, dr = m.radial - n.radial;  // small: no overflow
  return std::max(0.0f, 1.0f - std::sqrt(da * da + dr * dr) / w.cord_scale);
}

inline float topo_difference(const ReebNode& m, const ReebNode& n) {
  return float(std::abs(int(m.un) - int(n.un)) + std::abs(int(m.dn) - int(n.dn)) +
               std::abs(int(m.ue) - int(n.ue)) + std::abs(int(m.de) - int(n.de)));
}

void touch(Workspace& ws, int side, const ReebGraph& g, std::uint32_t i) {
  if (ws.stamp[side][i] != ws.epoch) {
    ws.stamp[side][i] = ws.epoch;
    ws.cap_a[side][i] = g.nodes[i].area;
    ws.cap_l[side][i] = g.nodes[i].length;
  }
}

void add_candidate(Workspace& ws, const ReebGraph& a, const ReebGraph& b, std::uint32_t m,
                   std::uint32_t n, std::uint32_t parent, const SimWeights& w) {
  const ReebNode& x = a.nodes[m];
  const ReebNode& y = b.nodes[n];
  if (x.interval != y.interval) return;
  if (std::max(x.mu_min, y.mu_min) > std::min(x.mu_max, y.mu_max)) return;
  const float min_a = std::min(x.area, y.area);
  const float pot =
      w.area * min_a + w.length * std::min(x.length, y.length) + w.cord * min_a * kappa(x, y, w);
  const float diff = topo_difference(x, y) + std::abs(x.area - y.area) +
                     std::abs(x.length - y.length) + std::abs(x.axial - y.axial) +
                     std::abs(x.radial - y.radial);
  ws.candidates.push_back({pot, diff, m, n, parent});
}

// Similarity per level of component ca of `a` with component cb of `b`, levels 0..R.
// Matching runs coarse to fine (children of matched parents only); scoring runs fine to coarse:
// a pair's agreement is κ' = max(κ, Σ f·κ' of its children's flows / Σ f). A saddle lying near
// an interval boundary merges two regions of one frame that stay apart in the other; the
// merged region's centroid agrees with neither part, while the finer pieces still agree.
// With `record`, the finest level's flows are appended to ws.finest.
void match_components(const ReebGraph& a, const ReebGraph& b, std::uint32_t ca, std::uint32_t cb,
                      int R, const SimWeights& w, Workspace& ws, double* level_sim, bool record) {
  ++ws.epoch;
  if (ws.epoch == 0) {  // wrapped: clear the stamps
    for (auto& s : ws.stamp) std::fill(s.begin(), s.end(), 0u);
    ws.epoch = 1;
  }
  int last = R;  // finest level with a matched pair
  for (int r = 0; r <= R; ++r) {
    std::vector<Flow>& flows = ws.level[r];
    flows.clear();
    ws.candidates.clear();
    if (r == 0) {
      add_candidate(ws, a, b, a.components[ca].root.value(), b.components[cb].root.value(), 0, w);
    } else {
      const std::vector<Flow>& parents = ws.level[r - 1];
      for (std::uint32_t pi = 0; pi < parents.size(); ++pi) {
        const ReebNode& p = a.nodes[parents[pi].m];
        const ReebNode& q = b.nodes[parents[pi].n];
        for (std::uint32_t m = p.first_child; m < p.first_child + p.child_count; ++m) {
          for (std::uint32_t n = q.first_child; n < q.first_child + q.child_count; ++n) {
            add_candidate(ws, a, b, m, n, pi, w);
          }
        }
      }
    }
    std::sort(ws.candidates.begin(), ws.candidates.end(),
              [](const Candidate& x, const Candidate& y) {
                if (x.potential != y.potential) return x.potential > y.potential;
                if (x.difference != y.difference) return x.difference < y.difference;
                if (x.m != y.m) return x.m < y.m;
                return x.n < y.n;
              });
    for (const Candidate& c : ws.candidates) {
      touch(ws, 0, a, c.m);
      touch(ws, 1, b, c.n);
      const float fa = std::min(ws.cap_a[0][c.m], ws.cap_a[1][c.n]);
      const float fl = std::min(ws.cap_l[0][c.m], ws.cap_l[1][c.n]);
      // Matched iff a flow with a positive weight is positive: a length-only match with
      // w.length = 0 would admit its children as candidates without scoring anything.
      if (!(fa > 0) && !(w.length > 0 && fl > 0)) continue;
      ws.cap_a[0][c.m] -= fa;
      ws.cap_a[1][c.n] -= fa;
      ws.cap_l[0][c.m] -= fl;
      ws.cap_l[1][c.n] -= fl;
      flows.push_back(
          {c.m, c.n, fa, fl, kappa(a.nodes[c.m], b.nodes[c.n], w), c.parent, 0.0, 0.0, 0.0f});
    }
    if (flows.empty()) {
      last = r - 1;
      break;
    }
  }
  for (int r = 0; r <= R; ++r) level_sim[r] = 0;
  for (int r = last; r >= 0; --r) {
    double sum = 0;
    for (Flow& f : ws.level[r]) {
      float k = f.kappa;
      if (f.child_flow > 0) k = std::max(k, std::min(1.0f, float(f.child_kappa / f.child_flow)));
      f.contribution = w.area * f.fa + w.length * f.fl + w.cord * f.fa * k;
      sum += f.contribution;
      if (r > 0) {
        Flow& p = ws.level[r - 1][f.parent];
        p.child_flow += double(f.fa);
        p.child_kappa += double(f.fa) * double(k);
      }
    }
    level_sim[r] = sum;
  }
  if (record && last == R) {
    ws.finest.insert(ws.finest.end(), ws.level[R].begin(), ws.level[R].end());
  }
}

// Total order on descriptors (the attributes SIM reads), to put the arguments in a canonical
// order: then sim(A,B) and sim(B,A) run the very same computation.
int canonical_compare(const ReebGraph& a, const ReebGraph& b, int R) {
  const std::uint32_t na = a.level_offset[std::size_t(R) + 1];
  const std::uint32_t nb = b.level_offset[std::size_t(R) + 1];
  if (a.components.size() != b.components.size()) {
    return a.components.size() < b.components.size() ? -1 : 1;
  }
  if (na != nb) return na < nb ? -1 : 1;
  for (int r = 0; r <= R + 1; ++r) {
    if (a.level_offset[std::size_t(r)] != b.level_offset[std::size_t(r)]) {
      return a.level_offset[std::size_t(r)] < b.level_offset[std::size_t(r)] ? -1 : 1;
    }
  }
  auto cmp = [](auto x, auto y) { return x < y ? -1 : (y < x ? 1 : 0); };
  for (std::uint32_t i = 0; i < na; ++i) {
    const ReebNode& x = a.nodes[i];
    const ReebNode& y = b.nodes[i];
    int c = 0;
    if ((c = cmp(x.area, y.area)) || (c = cmp(x.length, y.length)) || (c = cmp(x.cord, y.cord)) ||
        (c = cmp(x.axial, y.axial)) || (c = cmp(x.radial, y.radial)) ||
        (c = cmp(x.mu_min, y.mu_min)) || (c = cmp(x.mu_max, y.mu_max)) ||
        (c = cmp(x.interval, y.interval)) || (c = cmp(x.component, y.component)) ||
        (c = cmp(x.first_child, y.first_child)) || (c = cmp(x.child_count, y.child_count)) ||
        (c = cmp(x.un, y.un)) || (c = cmp(x.dn, y.dn)) || (c = cmp(x.ue, y.ue)) ||
        (c = cmp(x.de, y.de))) {
      return c;
    }
  }
  return 0;
}

struct Core {
  double levels[kMaxReebLevels + 1] = {};
  int R = 0;
  bool swapped = false;
  bool identical = false;
};

Core compare_core(const ReebGraph& a0, const ReebGraph& b0, const SimWeights& w, bool record) {
  Core core;
  core.R = std::min(a0.levels, b0.levels);
  const int R = core.R;
  const int order = canonical_compare(a0, b0, R);
  core.swapped = order > 0;
  core.identical = order == 0;
  const ReebGraph& a = core.swapped ? b0 : a0;
  const ReebGraph& b = core.swapped ? a0 : b0;
  Workspace& ws = workspace();
  ws.finest.clear();
  for (int side = 0; side < 2; ++side) {
    const std::size_t n = (side == 0 ? a : b).nodes.size();
    if (ws.stamp[side].size() < n) {
      ws.stamp[side].resize(n, 0);
      ws.cap_a[side].resize(n);
      ws.cap_l[side].resize(n);
    }
  }
  const auto ca = std::uint32_t(a.components.size());
  const auto cb = std::uint32_t(b.components.size());
  if (ca == 0 || cb == 0) {
    if (ca == cb) core.identical = true;
    return core;
  }
  double pair_levels[kMaxReebLevels + 1];
  if (ca == 1 && cb == 1) {
    match_components(a, b, 0, 0, R, w, ws, core.levels, record);
    return core;
  }
  // Several components: pair them greedily by their summed similarity (ties: smaller indices,
  // i.e. larger areas), or by area order when there are too many to try all pairs.
  struct CompPair {
    double total;
    std::uint32_t i, j;
  };
  std::vector<CompPair> pairs;
  if (std::size_t(ca) * cb <= 64) {
    for (std::uint32_t i = 0; i < ca; ++i) {
      for (std::uint32_t j = 0; j < cb; ++j) {
        match_components(a, b, i, j, R, w, ws, pair_levels, false);
        double total = 0;
        for (int r = 0; r <= R; ++r) total += pair_levels[r];
        pairs.push_back({total, i, j});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const CompPair& x, const CompPair& y) {
      if (x.total != y.total) return x.total > y.total;
      if (x.i != y.i) return x.i < y.i;
      return x.j < y.j;
    });
  } else {
    for (std::uint32_t i = 0; i < std::min(ca, cb); ++i) pairs.push_back({0, i, i});
  }
  std::vector<char> used_a(ca, 0), used_b(cb, 0);
  for (const CompPair& p : pairs) {
    if (used_a[p.i] || used_b[p.j]) continue;
    used_a[p.i] = used_b[p.j] = 1;
    match_components(a, b, p.i, p.j, R, w, ws, pair_levels, record);
    for (int r = 0; r <= R; ++r) core.levels[r] += pair_levels[r];
  }
  return core;
}

double raw_from_levels(const Core& core) {
  if (core.identical) return 0.0;
  double s = 0;
  for (int r = 0; r <= core.R; ++r) s += std::clamp(core.levels[r], 0.0, 1.0);
  return std::clamp(1.0 - s / double(core.R + 1), 0.0, 1.0);
}

}  // namespace

double calibrate_dissimilarity(double raw) {
  raw = std::clamp(raw, 0.0, 1.0);
  constexpr double lo = kSimCalibrationLow, mid = kSimCalibrationMid, knee = kSimCalibrationKnee;
  if (raw <= lo) return 0.01 * raw / lo;
  if (raw <= mid) return 0.01 + 0.025 * (raw - lo) / (mid - lo);
  if (raw <= knee) return 0.035 + 0.065 * (raw - mid) / (knee - mid);
  return 0.1 + 0.9 * (raw - knee) / (1.0 - knee);
}

SimResult compare_reeb_graphs(const ReebGraph& a, const ReebGraph& b, const SimWeights& w) {
  const Core core = compare_core(a, b, w, true);
  SimResult res;
  res.raw = raw_from_levels(core);
  res.dissimilarity = calibrate_dissimilarity(res.raw);
  for (int r = 0; r <= core.R; ++r) {
    res.levels.push_back(core.identical ? 1.0 : std::clamp(core.levels[r], 0.0, 1.0));
  }
  for (const Flow& f : workspace().finest) {
    SimPair p;
    p.a = NodeIndex(core.swapped ? f.n : f.m);
    p.b = NodeIndex(core.swapped ? f.m : f.n);
    p.similarity = f.contribution;
    res.pairs.push_back(p);
  }
  std::sort(res.pairs.begin(), res.pairs.end(), [](const SimPair& x, const SimPair& y) {
    if (x.similarity != y.similarity) return x.similarity > y.similarity;
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return res;
}

double reeb_dissimilarity(const ReebGraph& a, const ReebGraph& b, const SimWeights& w) {
  return calibrate_dissimilarity(raw_from_levels(compare_core(a, b, w, false)));
}

double reeb_dissimilarity_lower_bound(const ReebGraph& a, const ReebGraph& b, const SimWeights& w) {
  if (!(w.area >= 0 && w.length >= 0 && w.cord >= 0 && w.cord_scale > 0)) return 0.0;
  if (a.components.empty() || b.components.empty()) {
    return a.components.empty() && b.components.empty() ? 0.0 : 1.0;  // SIM's exact value
  }
  const int R = std::min(a.levels, b.levels);
  // U(m): the most κ' (the scored agreement, spec §4) can be for node m with any node of the
  // other graph: the largest κ with a node it could be matched to (same level and interval,
  // overlapping μ ranges), or the largest U of its children (κ' takes their mean), fine to
  // coarse.
  thread_local std::vector<float> upper[2];
  const ReebGraph* g[2] = {&a, &b};
  for (int side = 0; side < 2; ++side) upper[side].assign(g[side]->nodes.size(), 0.0f);
  // Nodes of a level bucketed by interval (a counting sort), so only same-interval pairs are
  // looked at.
  constexpr int kBins = 1 << kMaxReebLevels;
  thread_local std::vector<std::uint32_t> bucket[2];
  for (int r = R; r >= 0; --r) {
    std::uint32_t start[2][kBins + 1];
    for (int side = 0; side < 2; ++side) {
      const ReebGraph& x = *g[side];
      const std::uint32_t lo = x.level_offset[std::size_t(r)];
      const std::uint32_t hi = x.level_offset[std::size_t(r) + 1];
      std::uint32_t count[kBins + 1] = {};
      for (std::uint32_t i = lo; i < hi; ++i) ++count[x.nodes[i].interval + 1];
      for (int k = 0; k < kBins; ++k) count[k + 1] += count[k];
      std::copy(count, count + kBins + 1, start[side]);
      bucket[side].resize(hi - lo);
      for (std::uint32_t i = lo; i < hi; ++i) bucket[side][count[x.nodes[i].interval]++] = i;
    }
    // Plain pointers: the thread_local vectors would otherwise be reloaded in the inner loop.
    float* const ua = upper[0].data();
    float* const ub = upper[1].data();
    const std::uint32_t* const ba = bucket[0].data();
    const std::uint32_t* const bb = bucket[1].data();
    for (int k = 0; k < (1 << r); ++k) {
      for (std::uint32_t p = start[0][k]; p < start[0][k + 1]; ++p) {
        const std::uint32_t m = ba[p];
        const ReebNode& x = a.nodes[m];
        float best = ua[m];
        for (std::uint32_t q = start[1][k]; q < start[1][k + 1]; ++q) {
          const std::uint32_t n = bb[q];
          const ReebNode& y = b.nodes[n];
          if (std::max(x.mu_min, y.mu_min) > std::min(x.mu_max, y.mu_max)) continue;
          const float kap = kappa(x, y, w);
          best = std::max(best, kap);
          ub[n] = std::max(ub[n], kap);
        }
        ua[m] = best;
      }
    }
    if (r < R) {
      for (int side = 0; side < 2; ++side) {
        const ReebGraph& x = *g[side];
        for (std::uint32_t i = x.level_offset[std::size_t(r)];
             i < x.level_offset[std::size_t(r) + 1]; ++i) {
          const ReebNode& n = x.nodes[i];
          for (std::uint32_t c = n.first_child; c < n.first_child + n.child_count; ++c) {
            upper[side][i] = std::max(upper[side][i], upper[side][c]);
          }
        }
      }
    }
  }
  // Level r's similarity: flows join nodes of one interval only and never exceed a node's
  // capacity (a component is paired at most once), so per interval k the area flow is at most
  // min(A_k, B_k), the length flow min(L_k, M_k), and Σ f·κ' at most Σ_m a(m)·U(m) on either
  // side.
  double upper_sum = 0;
  for (int r = 0; r <= R; ++r) {
    double ha[2][kBins] = {}, hl[2][kBins] = {}, hk[2][kBins] = {};
    for (int side = 0; side < 2; ++side) {
      const ReebGraph& x = *g[side];
      for (std::uint32_t i = x.level_offset[std::size_t(r)]; i < x.level_offset[std::size_t(r) + 1];
           ++i) {
        const ReebNode& n = x.nodes[i];
        ha[side][n.interval] += double(n.area);
        hl[side][n.interval] += double(n.length);
        hk[side][n.interval] += double(n.area) * double(upper[side][i]);
      }
    }
    double area_bound = 0, length_bound = 0, position_bound = 0;
    for (int k = 0; k < (1 << r); ++k) {
      const double area_k = std::min(ha[0][k], ha[1][k]);
      area_bound += area_k;
      length_bound += std::min(hl[0][k], hl[1][k]);
      position_bound += std::min({area_k, hk[0][k], hk[1][k]});
    }
    // Flows are float: each capacity decrement rounds (relative 2^-24, a few hundred times at
    // most) and each contribution is a float expression; the margin covers both.
    const double upper_r = double(w.area) * area_bound + double(w.length) * length_bound +
                           double(w.cord) * position_bound;
    upper_sum += std::min(1.0, upper_r * (1 + 1e-4) + 1e-6);
  }
  const double raw = 1.0 - upper_sum / double(R + 1);
  if (!(raw > 0)) return 0.0;
  // SIM is 0 for identical descriptors whatever the weights (its shortcut).
  if (canonical_compare(a, b, R) == 0) return 0.0;
  return calibrate_dissimilarity(raw);
}

}  // namespace t3dv
