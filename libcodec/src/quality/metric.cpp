// Frame and sequence metrics from voxel sets and meshes.
#include <algorithm>
#include <cmath>

#include "t3dv/quality.h"

namespace t3dv {

double psnr_from_mse(double mse) {
  if (mse == 0) return std::numeric_limits<double>::infinity();
  const double peak = double(kMetricGridVoxels);
  return 10.0 * std::log10(peak * peak / mse);
}

Result<FrameMetric> compare_voxel_sets(const VoxelSet& ref, const VoxelSet& test, double voxel) {
  if (ref.empty() && test.empty()) return invalid_argument("both meshes are empty");
  if (ref.empty()) return invalid_argument("reference mesh is empty");
  if (test.empty()) return invalid_argument("test mesh is empty");
  const DirectedDistances rt = directed_distances(ref, test);
  const DirectedDistances tr = directed_distances(test, ref);
  FrameMetric m;
  m.mse_ref_to_test = rt.mse();
  m.mse_test_to_ref = tr.mse();
  m.mse = std::max(m.mse_ref_to_test, m.mse_test_to_ref);
  m.psnr_db = psnr_from_mse(m.mse);
  const double voxel_mm = voxel * 1000.0;
  m.rms_mm = std::sqrt(m.mse) * voxel_mm;
  m.hausdorff_mm = std::sqrt(double(std::max(rt.max_squared, tr.max_squared))) * voxel_mm;
  m.ref_voxels = ref.size();
  m.test_voxels = test.size();
  return m;
}

Result<FrameMetric> compare_meshes_on_grid(const Mesh& ref, const Mesh& test,
                                           const MetricGrid& grid, const MetricLimits& limits) {
  if (ref.positions.empty() && test.positions.empty()) {
    return invalid_argument("both meshes are empty");
  }
  if (ref.positions.empty()) return invalid_argument("reference mesh is empty");
  if (test.positions.empty()) return invalid_argument("test mesh is empty");
  Result<VoxelSet> a = voxelize(ref, grid, limits);
  if (!a.ok()) return a.status().with_context("reference mesh");
  Result<VoxelSet> b = voxelize(test, grid, limits);
  if (!b.ok()) return b.status().with_context("test mesh");
  return compare_voxel_sets(*a, *b, grid.voxel);
}

Result<FrameMetric> compare_meshes(const Mesh& ref, const Mesh& test, const MetricLimits& limits) {
  if (ref.positions.empty() && test.positions.empty()) {
    return invalid_argument("both meshes are empty");
  }
  T3DV_ASSIGN_OR_RETURN(const MetricGrid grid, grid_for_reference(ref));
  return compare_meshes_on_grid(ref, test, grid, limits);
}

Result<SequenceMetric> summarize_sequence(std::vector<FrameMetric> frames) {
  if (frames.empty()) return invalid_argument("no frames to summarize");
  SequenceMetric s;
  double psnr_sum = 0, mse_sum = 0;
  std::size_t finite = 0;
  for (const FrameMetric& f : frames) {
    mse_sum += f.mse;
    if (f.identical()) {
      ++s.identical_frames;
      continue;
    }
    psnr_sum += f.psnr_db;
    ++finite;
    s.min_psnr_db = std::min(s.min_psnr_db, f.psnr_db);
  }
  if (finite > 0) s.mean_psnr_db = psnr_sum / double(finite);
  s.mean_mse = mse_sum / double(frames.size());
  s.psnr_of_mean_mse_db = psnr_from_mse(s.mean_mse);
  s.frames = std::move(frames);
  return s;
}

}  // namespace t3dv
