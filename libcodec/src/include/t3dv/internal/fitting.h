// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Encoder-side geometry of the codec (not part of the decoder): closest-point queries against a
// frame's surface, the skin binding of a keyframe to its Reeb nodes (bones), the starting node
// transforms from SIM's matched node pairs, and the per-frame fit of node transforms.
//
// Every function here is deterministic and single-threaded: the encoder runs them for several
// frames in parallel, and results do not depend on the number of threads. The fit evaluates its
// error exactly as the decoder reconstructs (quantised rotations, bone_matrix, skin_positions).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "t3dv/internal/rigid_transform.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/internal/topology.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

// --- closest points ------------------------------------------------------------------------

/// The closest point on a target surface.
struct SurfaceHit {
  Vec3f point = Vec3f::Zero();    ///< on a triangle of the target
  Vec3f normal = Vec3f::UnitZ();  ///< that triangle's unit normal (outward for a CCW mesh)
  float distance = 0;             ///< |point − query|
  TriangleIndex triangle;         ///< the triangle the point lies on
};

/// One target frame's surface, prepared for many closest-point and line queries: an Embree BVH
/// over its triangles, area-weighted vertex normals and unit triangle normals. Immutable after
/// build; queries are thread-safe and exact (the true closest point over every triangle, the
/// true nearest crossing), so they do not depend on how the mesh is triangulated or on the
/// order of its triangles beyond ties, which go to the lower triangle index. Copies share the
/// (read-only) data.
class SurfaceTarget {
 public:
  /// Builds the target of `mesh` (copied). Errors: kInvalidArgument when the mesh has no
  /// vertex or no triangle, a non-finite position or an out-of-range index; kInternal when
  /// Embree cannot make its device or scene.
  static Result<SurfaceTarget> build(const Mesh& mesh);

  /// Closest point on the surface to `p` (ties: the lowest triangle index). About a µs near
  /// the surface. `hint`, a triangle the answer is likely on or near (e.g. the previous answer
  /// for a point that moved a little), only speeds the search up: the result is the same for
  /// any hint, valid or not. Precondition: `p` finite.
  SurfaceHit closest(const Vec3f& p, TriangleIndex hint = {}) const;

  /// The signed offset s, |s| ≤ max_s, of the surface crossing of the line p + s·dir nearest
  /// to p (smallest |s|); nullopt if the line meets no triangle within max_s. The residual
  /// layer displaces skinned vertices along their normal with it. Preconditions: p finite,
  /// dir unit, max_s ≥ 0.
  std::optional<float> along(const Vec3f& p, const Vec3f& dir, float max_s) const;

  std::size_t vertex_count() const;
  /// Heap bytes the target holds (for caches bounded in bytes).
  std::size_t memory_bytes() const;
  /// Area-weighted unit vertex normals (zero for a vertex without a non-degenerate triangle).
  std::span<const Vec3f> vertex_normals() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// Area-weighted unit vertex normals of a mesh (zero where a vertex has no non-degenerate
/// triangle). Precondition: validate_mesh(mesh) succeeded.
std::vector<Vec3f> vertex_normals(const Mesh& mesh);

// --- skin binding --------------------------------------------------------------------------

/// Options of build_skin_binding.
struct SkinBuildOptions {
  /// Blending band: a vertex within this fraction of a finest-level μ interval from a boundary
  /// its node shares with adjacent nodes blends linearly toward them, reaching 50/50 on the
  /// boundary (0 = hard segmentation; at most 0.5 so that bands of one node never overlap).
  float blend_band = 0.5f;
  /// Weights are multiples of 2^weight_step_bits (0 ... 14) except the vertex's own node's
  /// (the largest), which takes the remainder so that every vertex sums to exactly
  /// kSkinWeightSum. Coarser weights compress better; 9 gives 64 levels.
  int weight_step_bits = 9;
  /// Most bones per keyframe.
  std::uint32_t max_bones = format::BaselineProfile::max_bones;
};

/// Bone b of a keyframe binding is the finest-level node graph.level_offset[R] + b.
inline NodeIndex bone_node(const ReebGraph& graph, std::uint32_t bone) {
  return NodeIndex(graph.level_offset[std::size_t(graph.levels)] + bone);
}

/// Per bone, its adjacent bones (ascending ids, no duplicates).
using BoneAdjacency = std::vector<std::vector<std::uint16_t>>;

/// The bones' adjacency from the finest-level Reeb edges of `graph`.
/// Precondition: validate_reeb_graph(graph) succeeded and it has ≤ 65536 finest nodes.
BoneAdjacency bone_adjacency(const ReebGraph& graph);

/// Binds the decoded vertices of a keyframe to the finest-level Reeb nodes of its source frame.
///
/// `decoded` are the keyframe's vertex positions after the Draco round trip (reordered,
/// seam-split, quantised; decode_keyframe_mesh gives them), `source` the original frame mesh and
/// `graph` its aMRG (graph.vertex_node / vertex_mu index source's vertices). Each decoded vertex
/// takes the node and μ of its nearest source vertex (so seam copies get identical weights).
/// Bones are the finest-level nodes, pivots their centroids. Weights: its own node, blended
/// inside `blend_band` of an interval boundary toward the adjacent nodes across it (up to three,
/// shared by inverse squared distance to their common border, so the field stays continuous at
/// junctions, up to the discreteness of the vertices), 50/50 on the boundary; weights other
/// than the own node's are multiples of 2^weight_step_bits, the own node takes the remainder
/// (it is the largest); slots sorted by decreasing weight (ties: lower bone id).
/// Vertices of islands (no node) bind 100 % to the node whose centroid is nearest to their
/// island's centroid, so an island moves rigidly.
/// The result passes validate_skin_binding(·, decoded.size()).
/// Errors: kInvalidArgument (empty or non-finite `decoded`, graph and source disagree in vertex
/// count, invalid graph, graph without finest-level nodes, bad options), kLimitExceeded (more
/// than `max_bones` finest-level nodes).
Result<SkinBinding> build_skin_binding(std::span<const Vec3f> decoded, const Mesh& source,
                                       const ReebGraph& graph,
                                       const SkinBuildOptions& options = {});

// --- node transforms -------------------------------------------------------------------------

/// Options of initial_transforms.
struct InitialTransformOptions {
  /// A pair is kept only if its component's rigid motion carries the key node's centroid within
  /// match_radius × sqrt(component area) of its match's (left and right limbs look alike to SIM).
  float match_radius = 0.08f;
  /// Major-axis swing for matched, clearly elongated nodes (sigma_0 ≥ elongation · sigma_1 in
  /// both); off by default (a limb segment's region is often wider than long).
  bool use_axes = false;
  float elongation = 1.8f;
};

/// The starting transforms of a keyframe's bones for one frame, from SIM's matched pairs
/// (compare_reeb_graphs(key, frame).pairs: a = keyframe node, b = frame node, finest level).
/// Each key component's rigid motion is fitted to its pairs' centroids (Kabsch, trimmed; a
/// translation with fewer than six pairs; the component-centroid offset — frame component of
/// the same index, else the largest — with fewer than three). A bone whose pair this motion
/// confirms (see match_radius) gets the component's rotation and translation
/// centroid_b − centroid_a. Other bones inherit the rigid motion of the nearest confirmed bone
/// by breadth-first search over the finest-level edges (sources in ascending bone order, so
/// ties go to the lower id); bones no search reaches take their component's motion. Pairs
/// naming nodes outside the finest levels are ignored; a keyframe node listed twice keeps its
/// first pair. Preconditions: both graphs pass validate_reeb_graph.
std::vector<RigidTransform> initial_transforms(const ReebGraph& key, const ReebGraph& frame,
                                               std::span<const SimPair> pairs,
                                               const InitialTransformOptions& options = {});

/// Options of fit_node_transforms. Lengths in mesh units (metres).
struct FitOptions {
  /// Vertices used by the fit per frame (spread over the bones by vertex count, at least
  /// `min_samples_per_bone` each when the bone has them).
  std::uint32_t sample_budget = 1500;
  std::uint32_t min_samples_per_bone = 24;
  /// Before the ICP, each bone keeps the best (on a few samples) of its start, its neighbours'
  /// mean start and the bones' median translation: one wrong SIM match does not derail it.
  bool robust_start = true;
  /// The per-bone ICP also uses every other sample of the bone's neighbours (half weight), so a
  /// short limb segment is fitted as a piece of limb (tilt and large motions converge).
  bool neighbour_window = true;
  /// Per-bone rigid ICP iterations (point-to-plane, on the vertices the bone dominates), then
  /// joint iterations under the real blended skinning.
  int bone_iterations = 4;
  int joint_iterations = 2;
  /// Correspondences farther than outlier_factor × median (and than min_outlier_distance)
  /// are rejected, as are those farther than max_distance.
  float outlier_factor = 3.0f;
  float min_outlier_distance = 0.004f;
  float max_distance = 0.15f;
  /// With rest_normals: correspondences whose target normal makes more than acos(this) with
  /// the moved vertex normal are rejected (keeps an arm from snapping onto the torso).
  float normal_agreement = 0.3f;
  /// Unit normals of `rest` (e.g. vertex_normals of the decoded keyframe); empty = no normal
  /// test; a zero normal skips the test for its vertex. Size must match `rest` when given.
  std::span<const Vec3f> rest_normals;
  /// Damping of each step toward the current transform (relative to the data term), and the
  /// extra damping of a limb's twist about its axis (the line through its neighbours' pivots),
  /// which point-to-plane data barely constrain.
  float damping = 1e-3f;
  float twist_damping = 0.05f;
  /// Pull of each bone's rotation toward its neighbours' mean rotation, relative to its data
  /// term's rotational stiffness (both phases): it fixes what the surface leaves free (the
  /// tilt and twist of a short limb segment, the turn of a rounded tip). Bones with too few
  /// accepted correspondences simply take their neighbours' mean motion.
  float neighbour_weight = 0.2f;
  /// Bone adjacency (bone_adjacency(graph)); empty = bones sharing a vertex are adjacent.
  std::span<const std::vector<std::uint16_t>> adjacency;
  /// Translation step of the stored transforms (0 = evaluate unquantised translations).
  float translation_step = 0;
  /// Vertices over which the reported errors (and the never-worse-than-the-start guard) are
  /// measured: 0 = all, else an even stride subset of this many (a closest-point query costs
  /// ~1 µs; 4000 keeps the two evaluations under 10 ms on a 15k-vertex keyframe).
  std::uint32_t error_vertices = 4000;
  /// Measure the start's error over all error_vertices (FrameFit::initial_mean_error exact).
  /// When false, its measurement stops once the start is known to be worse than the fit: the
  /// result is the same, initial_mean_error is then only a lower bound, and the queries saved
  /// are most of that measurement's (a fitted frame is usually several times nearer).
  bool exact_start_error = true;
};

/// One frame's fitted transforms and how well the skinned keyframe matches the frame.
struct FrameFit {
  std::vector<RigidTransform> transforms;  ///< one per bone; unit quaternions
  /// Distances (mesh units) from the vertices skinned exactly as the decoder does to the target
  /// surface (SurfaceTarget::closest): mean, root mean square, maximum.
  double mean_error = 0, rms_error = 0, max_error = 0;
  /// The same mean for `initial` (the fit never returns worse than its start: if the refined
  /// transforms measure worse, `initial` is returned); a lower bound of it when
  /// FitOptions::exact_start_error is false and the start measured worse.
  double initial_mean_error = 0;
  int iterations = 0;  ///< outer iterations run (closest-point passes)
};

/// Fits the bones' rigid transforms so that the keyframe `rest` (its decoded positions) skinned by
/// `binding` matches the target frame's surface. `initial` is the start (the previous frame's
/// fit when it used the same keyframe, else initial_transforms).
/// Method: a robust start (see robust_start); per-bone point-to-plane ICP (damped linearised
/// 6-DoF Gauss-Newton, Eigen, steps limited to ~17° and 6 cm) on a subsample of the vertices
/// each bone dominates plus some of its neighbours', with outlier rejection, a pull toward the
/// neighbours' rotation and a pass-by-pass check that reverts a bone whose score got worse;
/// bones with too few correspondences take their neighbours' motion; then a joint refinement
/// under the blended skinning (block Gauss-Seidel in bone order), checked the same way.
/// Known weakness: from a poor start, a long straight limb segment may slide along the surface
/// instead of tilting (surface error stays low; the rotation is then off by degrees).
/// Errors: kInvalidArgument (sizes disagree, empty input, non-finite positions, normals or
/// transforms, a binding failing validate_skin_binding, bad options).
Result<FrameFit> fit_node_transforms(std::span<const Vec3f> rest, const SkinBinding& binding,
                                     const SurfaceTarget& target,
                                     std::span<const RigidTransform> initial,
                                     const FitOptions& options = {});

/// The decoder's positions of `rest` under `transforms`: rotations through
/// quantize_rotation / dequantize_rotation, translations rounded to `translation_step` when it
/// is > 0, bone_matrix, skin_positions. Preconditions: sizes agree, binding valid.
std::vector<Vec3f> skin_as_decoded(std::span<const Vec3f> rest, const SkinBinding& binding,
                                   std::span<const RigidTransform> transforms,
                                   float translation_step = 0);

}  // namespace t3dv
