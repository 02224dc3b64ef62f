// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Topology analysis of one frame (paper §3): the Morse function μ (integral geodesic distance,
// after Hilaga et al. 2001), the augmented multiresolution Reeb graph (aMRG) built from it, and
// SIM, the coarse-to-fine dissimilarity of two aMRGs with its matched node pairs.
//
// Normative definitions (island rule, interval membership, node attributes, the SIM formula and
// its calibration) are in spec/topology.md; the comments below summarise them.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "t3dv/index.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// Finest resolution levels accepted by the analysis (2^R intervals of μN at level R).
inline constexpr int kMinReebLevels = 1;
inline constexpr int kMaxReebLevels = 5;
inline constexpr int kDefaultReebLevels = 4;

/// Options of the per-frame analysis. The defaults are the ones the codec and the tests use.
struct TopologyOptions {
  int levels = kDefaultReebLevels;  ///< R: finest level, 2^R intervals
  /// Components whose area is below this fraction of the frame's total area are islands: they
  /// get no Reeb node (the codec binds them to their nearest node).
  double island_fraction = 0.005;
  /// Target vertex count of the coarse geodesic graph, for the whole frame (spread over the
  /// components by area). Components with fewer vertices keep their full graph.
  std::uint32_t coarse_vertices = 2000;
  /// Number of geodesic sources (base vertices) for the whole frame, spread over the kept
  /// components by area, at least `min_sources_per_component` each.
  std::uint32_t sources = 64;
  std::uint32_t min_sources_per_component = 8;
  /// Gauss-Seidel sweeps that interpolate μ from the coarse graph onto the full mesh.
  int smoothing_sweeps = 8;
  /// Reference mode for accuracy tests: every vertex of the full-resolution edge graph is a
  /// source weighted by its area (O(V² log V): small meshes only).
  bool exact = false;
};

/// The Morse function on a mesh's vertices.
struct MorseFunction {
  /// μN ∈ [0,1] per input vertex (normalised per component); NaN for vertices that belong to no
  /// kept component (islands, unreferenced vertices).
  std::vector<float> mu;
  /// Kept component of each input vertex (index into the analysis' components), or -1.
  std::vector<std::int32_t> component;
  /// Per input vertex: the smallest input vertex index with bit-identical position (welding).
  std::vector<std::uint32_t> weld;
  /// Per kept component: its area in the mesh's units² and the vertex holding the minimum of μ.
  struct Component {
    double area = 0;
    std::uint32_t min_vertex = 0;
    std::uint32_t max_vertex = 0;
  };
  std::vector<Component> components;  ///< largest area first
  double total_area = 0;              ///< all non-degenerate triangles, islands included
  double island_area = 0;             ///< area of the dropped islands
  std::uint32_t island_count = 0;
};

/// Computes μN on every vertex of `mesh`. Vertices with identical positions are welded, and
/// triangles with repeated (welded) vertices are ignored; non-manifold edges are fine.
/// A mesh with no positive-area triangle gives a MorseFunction with no component (not an error).
/// Errors: kInvalidArgument for bad options or non-finite positions (validate_mesh's checks).
Result<MorseFunction> compute_morse_function(const Mesh& mesh, const TopologyOptions& options = {});

/// One node of the aMRG: a connected region of one μN interval at one level.
struct ReebNode {
  std::uint8_t level = 0;         ///< r ∈ [0, R]
  std::uint16_t interval = 0;     ///< k ∈ [0, 2^r): the region lies in μN ∈ [k/2^r, (k+1)/2^r]
  std::uint16_t component = 0;    ///< index into ReebGraph::components
  NodeIndex parent;               ///< node at level r-1 containing this one; invalid at level 0
  std::uint32_t first_child = 0;  ///< children (level r+1) are nodes [first_child, +child_count)
  std::uint32_t child_count = 0;
  float area = 0;    ///< relative area: region area / area of all kept components
  float length = 0;  ///< relative μ-span: (mu_max - mu_min) / Σ over the level's nodes
  float mu_min = 0;  ///< μN range covered by the region
  float mu_max = 0;
  /// Topological attributes (summed over children at coarser levels). At the finest level:
  /// un/dn = number of adjacent nodes with a higher/lower interval; ue = 1 iff no higher
  /// neighbour (an upper end: a tip), de = 1 iff no lower neighbour (a lower end).
  std::uint16_t un = 0, dn = 0, ue = 0, de = 0;
  /// Extrinsic "cord": distance from the region centroid to its component's centroid divided by
  /// sqrt(component area) — invariant to rotation, translation and uniform scale.
  float cord = 0;
  /// Extrinsic position in the component's principal frame (SIM's position term): with C, A and
  /// e1 the component's centroid, area and first principal axis (its level-0 node's axes[0]) and
  /// d = (centroid − C) / sqrt(A): axial = |d·e1|, radial = |d − (d·e1)·e1|. Invariant to
  /// rotation, translation and uniform scale, and to the sign of e1. Derived from the fields
  /// below (compute_extrinsic_attributes), so files need not store it.
  float axial = 0;
  float radial = 0;
  Vec3f centroid = Vec3f::Zero();  ///< area-weighted centroid of the region (mesh units)
  /// Principal axes (unit, columns by decreasing extent) and the standard deviations along them.
  std::array<Vec3f, 3> axes{Vec3f::UnitX(), Vec3f::UnitY(), Vec3f::UnitZ()};
  Vec3f axis_sigma = Vec3f::Zero();
};

/// An undirected edge between two adjacent regions of the same level (a < b).
struct ReebEdge {
  NodeIndex a;
  NodeIndex b;
};

/// A kept connected component of the frame.
struct ReebComponent {
  float area = 0;  ///< relative to the kept area (Σ over components = 1)
  Vec3f centroid = Vec3f::Zero();
  NodeIndex root;  ///< its level-0 node
};

/// The aMRG of one frame. Nodes are ordered by level, then by parent (so children are
/// contiguous), then by (component, interval, -area).
struct ReebGraph {
  int levels = 0;  ///< R
  std::vector<ReebComponent> components;
  std::vector<ReebNode> nodes;
  std::vector<std::uint32_t>
      level_offset;  ///< nodes of level r: [level_offset[r], [r+1]), R+2 entries
  std::vector<ReebEdge> edges;
  std::vector<std::uint32_t> edge_level_offset;  ///< R+2 entries
  /// Per input vertex: its finest-level node, or invalid() for island / unused vertices.
  std::vector<NodeIndex> vertex_node;
  /// Per input vertex: μN (NaN where vertex_node is invalid).
  std::vector<float> vertex_mu;
  double kept_area = 0;    ///< absolute area of the kept components
  double island_area = 0;  ///< absolute area of the dropped islands
  std::uint32_t island_count = 0;

  std::size_t node_count(int level) const { return level_offset[level + 1] - level_offset[level]; }
  const ReebNode& node(NodeIndex n) const { return nodes[n.value()]; }
};

/// Builds the aMRG of a mesh from its Morse function. Triangles are cut along the interval
/// boundaries (μ is linear on each triangle), so region areas, centroids and axes are exact
/// integrals and a region straddling a boundary splits continuously.
/// Precondition: `morse` was computed on `mesh`. Errors: kInvalidArgument (levels out of range).
Result<ReebGraph> build_reeb_graph(const Mesh& mesh, const MorseFunction& morse,
                                   const TopologyOptions& options = {});

/// Recomputes every node's `axial` and `radial` from the centroids, the level-0 nodes' axes,
/// the component areas and kept_area (build_reeb_graph does it; a reader of a format that does
/// not store them calls it). Precondition: `graph` passes validate_reeb_graph.
void compute_extrinsic_attributes(ReebGraph& graph);

/// compute_morse_function then build_reeb_graph.
Result<ReebGraph> analyze_mesh(const Mesh& mesh, const TopologyOptions& options = {});

/// Checks the structural invariants of a graph (from a file or a caller): level offsets, parent
/// and child ranges, edges within a level, components, finite attributes. Errors: kCorrupt.
Status validate_reeb_graph(const ReebGraph& graph);

/// Weights of the per-node similarity (spec/topology.md "SIM"); they sum to 1.
struct SimWeights {
  float area = 0.1f;
  float length = 0.0f;
  float cord = 0.9f;
  /// Cords differing by this much (in sqrt(component area) units) score 0.
  float cord_scale = 0.2f;
};

/// A matched pair of finest-level nodes: `a` in the first graph, `b` in the second, with the
/// similarity it contributed to the finest level (its share of [0,1]).
struct SimPair {
  NodeIndex a;
  NodeIndex b;
  float similarity = 0;
};

/// The result of comparing two aMRGs.
struct SimResult {
  /// Calibrated dissimilarity ∈ [0,1]: 0 for identical graphs; < τ = 0.1 means "same class".
  double dissimilarity = 0;
  /// Uncalibrated 1 - mean level similarity, ∈ [0,1].
  double raw = 0;
  /// Per level r = 0..R: that level's similarity ∈ [0,1] (its contribution to the sum).
  std::vector<double> levels;
  /// Finest-level matched pairs, by decreasing similarity.
  std::vector<SimPair> pairs;
};

/// The calibration of SIM (spec/topology.md §5): piecewise linear through (0, 0),
/// (kSimCalibrationLow, 0.01), (kSimCalibrationMid, 0.035), (kSimCalibrationKnee, τ = 0.1) and
/// (1, 1). Monotone, so it changes no order.
inline constexpr double kSimCalibrationLow = 0.025;
inline constexpr double kSimCalibrationMid = 0.05;
inline constexpr double kSimCalibrationKnee = 0.075;
double calibrate_dissimilarity(double raw);

/// Full comparison with per-level contributions and the matched pairs. Symmetric exactly:
/// sim(A,B).dissimilarity == sim(B,A).dissimilarity. Graphs with different R are compared on
/// their common levels. Precondition: both graphs pass validate_reeb_graph.
SimResult compare_reeb_graphs(const ReebGraph& a, const ReebGraph& b, const SimWeights& w = {});

/// The calibrated dissimilarity alone; allocation-free after the first call on a thread.
double reeb_dissimilarity(const ReebGraph& a, const ReebGraph& b, const SimWeights& w = {});

/// A lower bound of reeb_dissimilarity(a, b, w), proven for every pair of valid graphs and
/// non-negative weights (spec/topology.md §4 "Lower bound"): level r's similarity is at most
/// (w.area + w.cord)·Σ_k min(A_k, B_k) + w.length·Σ_k min(L_k, M_k), with A_k, B_k (L_k, M_k)
/// the summed areas (lengths) of the level-r nodes of interval k, since flows join only nodes
/// of one interval and never exceed a node's capacity. O(nodes), no sorting, no allocation:
/// a caller (the dictionary's leader rule) can skip an exact comparison when the bound is
/// already >= τ. Returns 0 for identical descriptors; with a negative weight, 0.
double reeb_dissimilarity_lower_bound(const ReebGraph& a, const ReebGraph& b,
                                      const SimWeights& w = {});

}  // namespace t3dv
