// Script statistics for bench_compare (issue 23): how fast, continuous and non-repeating the
// capture's motion is, from the joint positions in its labels.json (t3dv synth writes them).
#pragma once

#include <cstdint>
#include <string>

#include "t3dv/internal/synth.h"
#include "t3dv/status.h"

namespace t3dv::bench {

/// motion_stats of the first `frames` frames (0 = all) of labels.json's joints ("frames":
/// [{"joints": {"pelvis": [x, y, z], ...}}, ...], synth's joint names) at its "fps".
/// Errors: kNotFound, kParseError (no joints, a joint missing), those of motion_stats.
Result<MotionStats> labels_motion_stats(const std::string& labels_path, std::uint32_t frames);

}  // namespace t3dv::bench
