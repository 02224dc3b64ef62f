// build_skin_binding: the decoded keyframe vertices bound to the finest-level Reeb nodes, with
// weights blended across μ-interval boundaries so that the weight field is continuous.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "geometry.h"
#include "kdtree.h"
#include "t3dv/internal/disjoint_sets.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {

using fitting_detail::finite;
using fitting_detail::PointTree;

BoneAdjacency bone_adjacency(const ReebGraph& graph) {
  const int r = graph.levels;
  const std::uint32_t first = graph.level_offset[std::size_t(r)];
  BoneAdjacency adj(graph.node_count(r));
  for (std::uint32_t e = graph.edge_level_offset[std::size_t(r)];
       e < graph.edge_level_offset[std::size_t(r) + 1]; ++e) {
    const auto a = std::uint16_t(graph.edges[e].a.value() - first);
    const auto b = std::uint16_t(graph.edges[e].b.value() - first);
    if (a == b) continue;
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  for (auto& v : adj) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return adj;
}

namespace {

/// Key of an ordered (node, neighbour) pair of bones.
std::uint32_t pair_key(std::uint32_t a, std::uint32_t b) {
  return (a << 16) | b;
}

struct Candidate {
  std::uint16_t bone;
  double share;
};

/// The preconditions of build_skin_binding that do not need the finest level.
Status check_binding_inputs(std::span<const Vec3f> decoded, const Mesh& source,
                            const ReebGraph& graph, const SkinBuildOptions& options) {
  if (!(options.blend_band >= 0 && options.blend_band <= 0.5f)) {
    return invalid_argument("build_skin_binding: blend_band must be in [0, 0.5]");
  }
  if (options.weight_step_bits < 0 || options.weight_step_bits > 14) {
    return invalid_argument("build_skin_binding: weight_step_bits must be in 0..14");
  }
  if (decoded.empty()) return invalid_argument("build_skin_binding: no decoded vertex");
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    if (!finite(decoded[i])) {
      return invalid_argument("build_skin_binding: decoded vertex " + std::to_string(i) +
                              " is not finite");
    }
  }
  if (source.positions.empty() || graph.vertex_node.size() != source.vertex_count() ||
      graph.vertex_mu.size() != source.vertex_count()) {
    return invalid_argument("build_skin_binding: the graph does not index the source's " +
                            std::to_string(source.vertex_count()) + " vertices");
  }
  for (std::size_t i = 0; i < source.positions.size(); ++i) {
    if (!finite(source.positions[i])) {
      return invalid_argument("build_skin_binding: source vertex " + std::to_string(i) +
                              " is not finite");
    }
  }
  if (Status s = validate_reeb_graph(graph); !s.ok()) {
    return invalid_argument("build_skin_binding: invalid graph: " + s.message());
  }
  return {};
}

/// The graph's finest level as bones: bone b is node first + b.
struct FinestLevel {
  const ReebGraph& graph;
  std::uint32_t first = 0;
  std::size_t bones = 0;
  double h = 0;  ///< the width of a μ interval

  explicit FinestLevel(const ReebGraph& g)
      : graph(g),
        first(g.level_offset[std::size_t(g.levels)]),
        bones(g.node_count(g.levels)),
        h(1.0 / double(1u << g.levels)) {}
  /// The bone of a source vertex, -1 for a vertex of no node (an island).
  int bone_of(std::size_t v) const {
    const NodeIndex n = graph.vertex_node[v];
    return n.valid() ? int(n.value() - first) : -1;
  }
  const ReebNode& node(std::size_t bone) const { return graph.nodes[first + bone]; }
};

/// The preconditions that need the finest level: its size, and source vertices and triangles
/// that index it.
Status check_finest_level(const Mesh& source, const FinestLevel& level,
                          const SkinBuildOptions& options) {
  const std::size_t bones = level.bones;
  if (bones == 0) return invalid_argument("build_skin_binding: the graph has no finest-level node");
  if (bones > options.max_bones || bones > 65536) {
    return limit_exceeded("build_skin_binding: " + std::to_string(bones) +
                          " finest-level nodes, more than the " +
                          std::to_string(options.max_bones) + " bones allowed");
  }
  for (std::size_t v = 0; v < source.vertex_count(); ++v) {
    const NodeIndex n = level.graph.vertex_node[v];
    if (n.valid() && (n.value() < level.first || n.value() >= level.first + bones)) {
      return invalid_argument("build_skin_binding: source vertex " + std::to_string(v) +
                              " names a node outside the finest level");
    }
  }
  for (const Triangle& t : source.triangles) {
    for (std::uint32_t v : t) {
      if (v >= source.vertex_count()) {
        return invalid_argument("build_skin_binding: a source triangle indexes a missing vertex");
      }
    }
  }
  return {};
}

/// Borders between adjacent regions: where μ crosses their common boundary on a source edge
/// (the edge's midpoint when μ does not straddle it). Used to share a vertex's blend among
/// several neighbours across one boundary. `eps` is a quarter of the mean edge length.
struct RegionBorders {
  std::map<std::uint32_t, std::vector<Vec3f>> points;  // by pair_key(bone, neighbour)
  double eps = 1e-3;
};

RegionBorders region_borders(const Mesh& source, const FinestLevel& level) {
  RegionBorders out;
  const ReebGraph& graph = level.graph;
  double edge_sum = 0;
  std::size_t edge_count = 0;
  for (const Triangle& t : source.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = t[k], w = t[(k + 1) % 3];
      edge_sum += double((source.positions[u] - source.positions[w]).norm());
      ++edge_count;
      const int bu = level.bone_of(u), bw = level.bone_of(w);
      if (bu < 0 || bw < 0 || bu == bw) continue;
      const ReebNode& nu = level.node(std::size_t(bu));
      const ReebNode& nw = level.node(std::size_t(bw));
      if (std::abs(int(nu.interval) - int(nw.interval)) != 1) continue;
      const double beta = double(std::max(nu.interval, nw.interval)) * level.h;
      const double mu = graph.vertex_mu[u], mw = graph.vertex_mu[w];
      double f = 0.5;
      if ((mu - beta) * (mw - beta) <= 0 && mu != mw)
        f = std::clamp((beta - mu) / (mw - mu), 0.0, 1.0);
      const Vec3f p = source.positions[u] + float(f) * (source.positions[w] - source.positions[u]);
      out.points[pair_key(std::uint32_t(bu), std::uint32_t(bw))].push_back(p);
      out.points[pair_key(std::uint32_t(bw), std::uint32_t(bu))].push_back(p);
    }
  }
  if (edge_count) out.eps = 0.25 * edge_sum / double(edge_count);
  return out;
}

/// Islands: the source's components without a node, each bound whole to the bone whose pivot
/// is nearest to the island's centroid (found on first use).
class IslandBones {
 public:
  IslandBones(const Mesh& source, const FinestLevel& level, const std::vector<Vec3f>& pivots)
      : source_(source), level_(level), pivots_(pivots), sets_(source.vertex_count()) {
    for (const Triangle& t : source.triangles) {
      if (level.bone_of(t[0]) < 0 && level.bone_of(t[1]) < 0 && level.bone_of(t[2]) < 0) {
        sets_.unite(t[0], t[1]);
        sets_.unite(t[0], t[2]);
      }
    }
  }

  int bone_of(std::uint32_t v) {
    const std::uint32_t root = sets_.find(v);
    if (auto it = island_bone_.find(root); it != island_bone_.end()) return it->second;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (std::uint32_t u = 0; u < source_.vertex_count(); ++u) {
      if (level_.bone_of(u) < 0 && sets_.find(u) == root) {
        c += source_.positions[u].cast<double>();
        ++n;
      }
    }
    c /= double(std::max<std::size_t>(n, 1));
    int best = 0;
    double best_d = INFINITY;
    for (std::size_t b = 0; b < pivots_.size(); ++b) {
      const double d = (pivots_[b].cast<double>() - c).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = int(b);
      }
    }
    island_bone_.emplace(root, best);
    return best;
  }

 private:
  const Mesh& source_;
  const FinestLevel& level_;
  const std::vector<Vec3f>& pivots_;
  detail::DisjointSets sets_;
  std::map<std::uint32_t, int> island_bone_;  // island root → bone
};

/// One vertex's bones and weights before ordering: its own bone, and within the blend band of
/// a boundary its neighbours across it.
struct VertexSlots {
  std::array<std::uint16_t, kMaxBonesPerVertex> bone{};
  std::array<std::uint32_t, kMaxBonesPerVertex> weight{};
  int used = 1;
};

/// The slots of a decoded vertex at `p` whose nearest source vertex `s` lies in bone `own`.
VertexSlots blend_slots(const Vec3f& p, std::uint32_t s, int own, const FinestLevel& level,
                        const BoneAdjacency& adj, const RegionBorders& borders,
                        const std::vector<Vec3f>& pivots, const SkinBuildOptions& options,
                        std::vector<Candidate>& cands) {
  const double h = level.h;
  const std::uint32_t step = 1u << options.weight_step_bits;
  const double band = double(options.blend_band) * h;
  const double eps = borders.eps;
  VertexSlots out;
  const ReebNode& node = level.node(std::size_t(own));
  const double mu = level.graph.vertex_mu[s];
  const double lo = double(node.interval) * h;
  const double d_lo = std::max(0.0, mu - lo), d_hi = std::max(0.0, lo + h - mu);
  // The boundary within the band (at most one: the bands are ≤ h/2 wide) with neighbours.
  double alpha = 0;
  cands.clear();
  for (int side = 0; side < 2 && cands.empty(); ++side) {
    const double d = side == 0 ? d_lo : d_hi;
    if (!(d < band)) continue;
    const int want = int(node.interval) + (side == 0 ? -1 : 1);
    for (std::uint16_t j : adj[std::size_t(own)]) {
      if (int(level.node(j).interval) == want) cands.push_back({j, 0.0});
    }
    alpha = 0.5 * (1.0 - d / band);
  }
  if (!cands.empty() && alpha > 0) {
    if (cands.size() == 1) {
      cands[0].share = 1;
    } else {
      // Inverse squared distance to each common border: 1 on one border, even between.
      double total = 0;
      for (Candidate& c : cands) {
        double d2 = INFINITY;
        if (auto it = borders.points.find(pair_key(std::uint32_t(own), c.bone));
            it != borders.points.end()) {
          for (const Vec3f& q : it->second) d2 = std::min(d2, double((q - p).squaredNorm()));
        } else {
          d2 = double((pivots[c.bone] - p).squaredNorm());
        }
        c.share = 1.0 / (d2 + eps * eps);
        total += c.share;
      }
      for (Candidate& c : cands) c.share /= total;
      std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
        return a.share != b.share ? a.share > b.share : a.bone < b.bone;
      });
      if (cands.size() > kMaxBonesPerVertex - 1) {
        cands.resize(kMaxBonesPerVertex - 1);
        double t = 0;
        for (const Candidate& c : cands) t += c.share;
        for (Candidate& c : cands) c.share /= t;
      }
    }
    std::uint32_t given = 0;
    for (const Candidate& c : cands) {
      const auto w =
          std::uint32_t(std::lround(alpha * c.share * double(kSkinWeightSum) / double(step))) *
          step;
      if (w == 0) continue;
      out.bone[std::size_t(out.used)] = c.bone;
      out.weight[std::size_t(out.used)] = w;
      given += w;
      ++out.used;
    }
    out.weight[0] = kSkinWeightSum - given;  // own weight ≥ 1/2 − rounding: the largest
  } else {
    out.weight[0] = kSkinWeightSum;
  }
  out.bone[0] = std::uint16_t(own);
  return out;
}

/// Stores the slots by decreasing weight, ties by bone id; unused slots repeat slot 0's bone.
void store_slots(const VertexSlots& s, std::array<std::uint16_t, kMaxBonesPerVertex>& bones,
                 std::array<std::uint16_t, kMaxBonesPerVertex>& weights) {
  auto before = [&](int a, int b) {
    return s.weight[std::size_t(a)] != s.weight[std::size_t(b)]
               ? s.weight[std::size_t(a)] > s.weight[std::size_t(b)]
               : s.bone[std::size_t(a)] < s.bone[std::size_t(b)];
  };
  std::array<int, kMaxBonesPerVertex> order{0, 1, 2, 3};
  for (int a = 1; a < s.used; ++a) {  // insertion sort of ≤ 4 slots
    for (int b = a; b > 0 && before(order[std::size_t(b)], order[std::size_t(b - 1)]); --b) {
      std::swap(order[std::size_t(b)], order[std::size_t(b - 1)]);
    }
  }
  for (int k = 0; k < kMaxBonesPerVertex; ++k) {
    if (k < s.used) {
      bones[std::size_t(k)] = s.bone[std::size_t(order[std::size_t(k)])];
      weights[std::size_t(k)] = std::uint16_t(s.weight[std::size_t(order[std::size_t(k)])]);
    } else {
      bones[std::size_t(k)] = bones[0];
      weights[std::size_t(k)] = 0;
    }
  }
}

}  // namespace

Result<SkinBinding> build_skin_binding(std::span<const Vec3f> decoded, const Mesh& source,
                                       const ReebGraph& graph, const SkinBuildOptions& options) {
  T3DV_RETURN_IF_ERROR(check_binding_inputs(decoded, source, graph, options));
  const FinestLevel level(graph);
  T3DV_RETURN_IF_ERROR(check_finest_level(source, level, options));
  SkinBinding out;
  out.bone_pivots.resize(level.bones);
  for (std::size_t b = 0; b < level.bones; ++b) out.bone_pivots[b] = level.node(b).centroid;
  const BoneAdjacency adj = bone_adjacency(graph);
  const RegionBorders borders = region_borders(source, level);
  IslandBones islands(source, level, out.bone_pivots);
  const PointTree tree(source.positions);
  out.bones.resize(decoded.size());
  out.weights.resize(decoded.size());
  std::vector<Candidate> cands;
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    const std::uint32_t s = tree.nearest(decoded[i]);
    const int own = level.bone_of(s);
    VertexSlots slots;
    if (own < 0) {
      slots.bone[0] = std::uint16_t(islands.bone_of(s));
      slots.weight[0] = kSkinWeightSum;
    } else {
      slots = blend_slots(decoded[i], s, own, level, adj, borders, out.bone_pivots, options, cands);
    }
    store_slots(slots, out.bones[i], out.weights[i]);
  }
  if (Status s = validate_skin_binding(out, decoded.size()); !s.ok()) {
    return internal_error("build_skin_binding: " + s.message());
  }
  return out;
}

}  // namespace t3dv
