// The report's per-frame quality: the conformance metric (t3dv/quality.h) of decoded frames of
// a .t3dv against the frames of the capture it was encoded from, on evenly sampled frames.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t3dv/status.h"

namespace t3dv::report {

struct FramePsnr {
  std::uint32_t frame = 0;
  double psnr_db = 0;  ///< +infinity for identical voxel sets
  double rms_mm = 0;
  double hausdorff_mm = 0;
};

/// Decodes each frame of `picks` from `path` and compares it with `reference_frames[frame]`
/// (compare_meshes, the reference's grid). Parallel with one Decoder per worker thread;
/// `on_frame` after each. Precondition: every pick < reference_frames.size() and < the file's
/// frame count. Errors: those of Decoder::open/decode, read_mesh and the metric, naming the
/// frame and file (the earliest failing pick).
Result<std::vector<FramePsnr>> sampled_psnr(const std::string& path,
                                            const std::vector<std::string>& reference_frames,
                                            const std::vector<std::uint32_t>& picks,
                                            const std::function<void()>& on_frame = {});

}  // namespace t3dv::report
