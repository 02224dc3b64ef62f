// Shared helpers of bench_compare and bench_decode: clocks, order statistics, peak memory, and
// sequential playback measured in a child process (so each mode's peak RSS is its own).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "compare_playback.h"
#include "t3dv/status.h"

namespace t3dv::bench {

/// Nearest-rank percentile (p in [0, 100]) of the finite values; NaN when there are none.
double percentile(std::vector<double> values, double p);
double median(std::vector<double> values);
/// Mean of the finite values; NaN when there are none.
double mean_finite(const std::vector<double>& values);

/// Per-frame Draco bitstreams in one file: u32 LE count, then per frame u32 LE size + bytes.
Status write_stream_blob(const std::string& path, const std::vector<std::vector<std::uint8_t>>& s);

/// Runs the playback program `exe` (bench_play: `exe t3dv|t3dv-normals|draco PATH`) in a child
/// process and returns its Playback with the child's own peak RSS (VmHWM after exec:
/// getrusage's ru_maxrss of a child includes the forked image of this process). bench_play
/// links only t3dv::decoder and Draco, as a player would.
Result<Playback> run_playback_child(const std::string& exe, const std::string& kind,
                                    const std::string& path);

}  // namespace t3dv::bench
