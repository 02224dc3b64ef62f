// The report's similarity-matrix heat map: SIM dissimilarities (t3dv/internal/topology.h) between
// the stored class leaders of a .t3dv, or between evenly sampled frames of a capture analysed on
// the fly, drawn dark = similar (as the paper's Figure 4, and `t3dv sim --matrix`).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t3dv/internal/topology.h"
#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv::report {

/// The dark-to-light ramp of every similarity picture (`t3dv sim --matrix` and the report):
/// black, purple, orange, pale yellow for t in [0, 1] (clamped); writes 3 bytes of RGB.
void heat_ramp(double t, std::uint8_t* rgb);

struct HeatMap {
  Image image;                       ///< n × n RGB, row i / column j = item picks[i] / picks[j]
  std::vector<std::uint32_t> picks;  ///< sampled items (class ids or frame numbers), increasing
  std::size_t total = 0;             ///< items before sampling
  double below_tau = 0;              ///< fraction of off-diagonal pairs with SIM < tau
};

/// `max_items` evenly spaced indices of [0, total): k·total/n for k < n = min(total, max_items).
std::vector<std::uint32_t> even_sample(std::size_t total, std::size_t max_items);

/// The matrix over `graphs` (one per item), sampled to at most `max_items`. Rows run in
/// parallel (TBB, under the caller's thread limit); `on_row` is called once per row from
/// worker threads. Errors: kInvalidArgument for no graphs.
Result<HeatMap> sim_heat_map(const std::vector<const ReebGraph*>& graphs, std::size_t max_items,
                             double tau, const std::function<void()>& on_row = {});

/// Reads and analyses (analyze_mesh with `topology`) the frames `picks` of a capture in
/// parallel; `on_frame` after each. Errors: those of read_mesh and analyze_mesh, naming the
/// frame file.
Result<std::vector<ReebGraph>> analyse_frames(const std::vector<std::string>& frame_paths,
                                              const std::vector<std::uint32_t>& picks,
                                              const TopologyOptions& topology,
                                              const std::function<void()>& on_frame = {});

}  // namespace t3dv::report
