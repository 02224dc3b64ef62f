// The conformance quality metric (spec/conformance.md, "The voxel-grid metric"): both meshes
// are sampled exactly the same way on a 400³ grid of 5 mm voxels centred on the reference's
// bounding box, and the two sets of occupied voxels are compared by nearest-voxel distances.
//
// Everything here is deterministic: the same meshes give bit-identical numbers on every run,
// thread count and machine (IEEE double arithmetic, no fused multiply-add, integer sums).
// Every function is single-threaded and reentrant; compare frames in parallel at the caller.
//
// Public API (installed with t3dv::codec; stable within a major version, docs/architecture.md
// "Public API and internals"). (threading: see above).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// The grid constants (normative): 400 voxels per axis spanning 2 m, so a voxel is 5 mm.
inline constexpr int kMetricGridVoxels = 400;
inline constexpr double kMetricGridExtent = 2.0;                                   ///< metres
inline constexpr double kMetricVoxelSize = kMetricGridExtent / kMetricGridVoxels;  ///< 0.005 m
/// Voxel coordinates must lie in [-kMetricMaxVoxelCoord, kMetricMaxVoxelCoord) on every axis
/// (about ±20.97 km from the grid origin); samples beyond are kLimitExceeded.
inline constexpr std::int64_t kMetricMaxVoxelCoord = std::int64_t(1) << 22;

/// Where the voxel grid lies. Voxel (x, y, z) is the half-open box
/// [origin + voxel·(x, y, z), origin + voxel·(x+1, y+1, z+1)); indices outside [0, 400) are
/// valid (nothing is clamped).
struct MetricGrid {
  Vec3d origin = Vec3d::Zero();
  double voxel = kMetricVoxelSize;  ///< edge length in metres, > 0
};

/// The reference's grid: centre = (min + max) / 2 of the float positions (all vertices,
/// referenced or not) converted to double, origin = centre - 1 m per axis, voxel 5 mm.
/// Errors: kInvalidArgument when the mesh has no vertices or a non-finite coordinate.
Result<MetricGrid> grid_for_reference(const Mesh& ref);

/// One voxel, by integer index on a MetricGrid.
struct Voxel {
  std::int64_t x = 0, y = 0, z = 0;
  friend bool operator==(const Voxel&, const Voxel&) = default;
};

/// Exact squared Euclidean distance between two voxel indices (voxel units²).
/// Precondition: coordinates within ±kMetricMaxVoxelCoord (no overflow).
inline std::int64_t squared_distance(const Voxel& a, const Voxel& b) {
  const std::int64_t dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

/// A set of occupied voxels, stored as 4×4×4 blocks with a 64-bit occupancy mask (sorted by
/// block, with a hash index for O(1) membership tests). Each voxel appears once; the order of
/// `voxels()` depends only on the set's content (by block z, y, x, then within the block by
/// z, y, x), never on how it was built.
class VoxelSet {
 public:
  VoxelSet() = default;
  /// Builds a set from voxels (duplicates allowed).
  /// Errors: kLimitExceeded when a coordinate is outside ±kMetricMaxVoxelCoord.
  static Result<VoxelSet> from_voxels(const std::vector<Voxel>& voxels);

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool contains(const Voxel& v) const;
  /// Heap bytes the set holds (for caches bounded in bytes).
  std::size_t memory_bytes() const {
    return blocks_.capacity() * sizeof(Block) +
           (table_keys_.capacity() + table_masks_.capacity()) * sizeof(std::uint64_t);
  }
  /// Every voxel, in the canonical order above.
  std::vector<Voxel> voxels() const;

  // Internal representation, used by the nearest-voxel search.
  struct Block {
    std::uint64_t key;   ///< packed block coordinates (see voxel_set.cpp)
    std::uint64_t mask;  ///< bit (x&3) | (y&3)<<2 | (z&3)<<4 set when that voxel is occupied
  };
  const std::vector<Block>& blocks() const { return blocks_; }
  /// Occupancy mask of the block with this key, 0 when absent.
  std::uint64_t block_mask(std::uint64_t key) const;
  /// Takes unsorted unique-key blocks with non-zero masks.
  static VoxelSet from_blocks(std::vector<Block> blocks);

 private:
  std::vector<Block> blocks_;              // sorted by key
  std::vector<std::uint64_t> table_keys_;  // open addressing, power-of-two size
  std::vector<std::uint64_t> table_masks_;
  int table_shift_ = 64;
  std::size_t count_ = 0;
};

/// The number of lattice divisions of a triangle: n = max(1, ceil(L / (voxel / 2))) where L is
/// the longest edge length (double). Returns 0 when n would exceed 2^31 (see MetricLimits).
std::uint64_t lattice_divisions(const Vec3d& a, const Vec3d& b, const Vec3d& c, double voxel);

/// Appends the (n+1)(n+2)/2 lattice samples p = a + (i/n)(b − a) + (j/n)(c − a),
/// i, j ≥ 0, i + j ≤ n, computed exactly as spec/conformance.md orders the operations
/// (j outer, i inner). Precondition: n = lattice_divisions(a, b, c, voxel) > 0.
void lattice_samples(const Vec3d& a, const Vec3d& b, const Vec3d& c, double voxel,
                     std::vector<Vec3d>& out);

/// The voxel of a point: floor((p − origin) / voxel) per axis, no clamping.
/// Errors: kLimitExceeded when a coordinate is outside ±kMetricMaxVoxelCoord or not finite.
Result<Voxel> voxel_of(const Vec3d& p, const MetricGrid& grid);

/// Resource bounds for measuring untrusted meshes.
struct MetricLimits {
  /// Upper bound on the lattice samples of one mesh (sum over its triangles of
  /// (n+1)(n+2)/2, plus its vertices); a 30k-triangle capture mesh needs about 1.5 million.
  std::uint64_t max_samples = 200'000'000;
};

/// The occupied voxels of a mesh: every triangle's lattice samples (degenerate triangles
/// included) plus every vertex (referenced or not), each mapped by voxel_of.
/// Errors: kInvalidArgument (a triangle index out of range, a non-finite coordinate),
/// kLimitExceeded (more samples than `limits.max_samples`, or a voxel coordinate out of range).
/// An empty mesh gives an empty set.
Result<VoxelSet> voxelize(const Mesh& mesh, const MetricGrid& grid,
                          const MetricLimits& limits = {});

/// For each voxel of `from`, in the order of from.voxels(), the exact squared distance (voxel
/// units²) to the nearest voxel of `to`, exactly. Searches only `to`'s occupied voxels: the
/// 27 blocks of 4³ voxels around the query through the hash index, then a kd-tree (nanoflann)
/// when nothing lies closer than 5 voxels. Precondition: `to` is not empty (else the result is
/// empty).
std::vector<std::int64_t> nearest_squared_distances(const VoxelSet& from, const VoxelSet& to);

/// The nearest-voxel distances of one direction, A → B.
struct DirectedDistances {
  /// Sum over A's voxels of the squared distance to B: the exact integer sum, rounded once.
  double sum_squared = 0;
  std::int64_t max_squared = 0;  ///< the largest squared distance
  std::size_t count = 0;         ///< |A|
  double mse() const { return count ? sum_squared / double(count) : 0.0; }
};
/// Precondition: `to` is not empty.
DirectedDistances directed_distances(const VoxelSet& from, const VoxelSet& to);

/// The metric of one frame (reference vs test).
struct FrameMetric {
  /// max(mse_ref_to_test, mse_test_to_ref), voxel units²; 0 exactly when the sets are equal.
  double mse = 0;
  double mse_ref_to_test = 0;  ///< mean over the reference's voxels of d² to the test's
  double mse_test_to_ref = 0;  ///< mean over the test's voxels of d² to the reference's
  /// 10·log10(400² / mse) dB; +infinity when mse == 0 (identical voxel sets). May be negative.
  double psnr_db = std::numeric_limits<double>::infinity();
  /// sqrt(mse) × (1000 × voxel): the RMS nearest-voxel distance of the worse direction, in mm.
  double rms_mm = 0;
  /// Symmetric Hausdorff distance between the voxel sets in mm:
  /// voxel × sqrt(max(max over ref of d² to test, max over test of d² to ref)).
  double hausdorff_mm = 0;
  std::size_t ref_voxels = 0;   ///< occupied voxels of the reference
  std::size_t test_voxels = 0;  ///< occupied voxels of the test mesh
  bool identical() const { return mse == 0; }
};

/// The metric of two voxel sets on one grid of `voxel` metres.
/// Errors: kInvalidArgument when either set is empty (the reference: "reference is empty",
/// the test: "test is empty"; both: "both meshes are empty").
Result<FrameMetric> compare_voxel_sets(const VoxelSet& ref, const VoxelSet& test,
                                       double voxel = kMetricVoxelSize);

/// The metric of two meshes on the reference's grid (grid_for_reference(ref)).
/// Symmetry: compare_meshes_on_grid(a, b, g) equals compare_meshes_on_grid(b, a, g) with the
/// ref/test fields swapped; compare_meshes(a, b) therefore equals compare_meshes(b, a) when the
/// two meshes' bounding-box centres are equal, but not in general (each call uses its
/// reference's grid).
/// Errors: those of grid_for_reference and voxelize, and an empty mesh (no vertices) is
/// kInvalidArgument ("reference mesh is empty", "test mesh is empty", "both meshes are empty").
Result<FrameMetric> compare_meshes(const Mesh& ref, const Mesh& test,
                                   const MetricLimits& limits = {});
Result<FrameMetric> compare_meshes_on_grid(const Mesh& ref, const Mesh& test,
                                           const MetricGrid& grid, const MetricLimits& limits = {});

/// The metric of a sequence: frames compared in order (frame k of the reference with frame k of
/// the test).
struct SequenceMetric {
  std::vector<FrameMetric> frames;
  /// Mean of the finite per-frame PSNRs; +infinity when every frame is identical.
  double mean_psnr_db = std::numeric_limits<double>::infinity();
  /// Smallest per-frame PSNR; +infinity when every frame is identical.
  double min_psnr_db = std::numeric_limits<double>::infinity();
  double mean_mse = 0;  ///< arithmetic mean of the per-frame mse (identical frames count as 0)
  /// 10·log10(400² / mean_mse); +infinity when mean_mse == 0.
  double psnr_of_mean_mse_db = std::numeric_limits<double>::infinity();
  std::size_t identical_frames = 0;  ///< frames with mse == 0 (infinite PSNR)
};

/// Aggregates per-frame metrics. Errors: kInvalidArgument when `frames` is empty.
Result<SequenceMetric> summarize_sequence(std::vector<FrameMetric> frames);

/// PSNR of an MSE in voxel units²: 10·log10(400² / mse), +infinity for mse == 0.
double psnr_from_mse(double mse);

}  // namespace t3dv
