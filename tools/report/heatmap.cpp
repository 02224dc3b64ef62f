// Heat map computation (heatmap.h).
#include "heatmap.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>

namespace t3dv::report {
void heat_ramp(double t, std::uint8_t* rgb) {
  static const double stops[5][3] = {
      {0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, int(t));
  const double f = t - i;
  for (int c = 0; c < 3; ++c)
    rgb[c] = std::uint8_t(std::lround(stops[i][c] + f * (stops[i + 1][c] - stops[i][c])));
}

std::vector<std::uint32_t> even_sample(std::size_t total, std::size_t max_items) {
  const std::size_t n = std::min(total, max_items);
  std::vector<std::uint32_t> picks(n);
  for (std::size_t k = 0; k < n; ++k) picks[k] = std::uint32_t(k * total / n);
  return picks;
}

Result<HeatMap> sim_heat_map(const std::vector<const ReebGraph*>& graphs, std::size_t max_items,
                             double tau, const std::function<void()>& on_row) {
  if (graphs.empty()) return invalid_argument("heat map: no shapes");
  HeatMap h;
  h.total = graphs.size();
  h.picks = even_sample(graphs.size(), std::max<std::size_t>(1, max_items));
  const std::size_t n = h.picks.size();
  std::vector<double> d(n * n, 0.0);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double v = reeb_dissimilarity(*graphs[h.picks[i]], *graphs[h.picks[j]]);
      d[i * n + j] = d[j * n + i] = v;
    }
    if (on_row) on_row();
  });
  h.image.width = h.image.height = int(n);
  h.image.channels = 3;
  h.image.pixels.resize(n * n * 3);
  std::size_t below = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      // sqrt spreads the small dissimilarities that matter (tau = 0.1 is ~0.32 on the ramp).
      heat_ramp(std::sqrt(d[i * n + j]), &h.image.pixels[(i * n + j) * 3]);
      if (i != j && d[i * n + j] < tau) ++below;
    }
  }
  h.below_tau = n > 1 ? double(below) / double(n * (n - 1)) : 0.0;
  return h;
}

Result<std::vector<ReebGraph>> analyse_frames(const std::vector<std::string>& frame_paths,
                                              const std::vector<std::uint32_t>& picks,
                                              const TopologyOptions& topology,
                                              const std::function<void()>& on_frame) {
  std::vector<ReebGraph> graphs(picks.size());
  std::mutex m;
  std::optional<Status> first_error;
  std::size_t first_error_at = picks.size();
  tbb::parallel_for(std::size_t(0), picks.size(), [&](std::size_t k) {
    const std::string& path = frame_paths[picks[k]];
    Status st;
    auto mesh = read_mesh(path);
    if (!mesh.ok()) {
      st = mesh.status();
    } else {
      auto g = analyze_mesh(*mesh, topology);
      if (g.ok()) {
        graphs[k] = std::move(g).value();
      } else {
        st = g.status().with_context(path);
      }
    }
    if (!st.ok()) {
      // Report the earliest failing frame, whatever the scheduling.
      std::lock_guard lock(m);
      if (k < first_error_at) first_error_at = k, first_error = st;
    }
    if (on_frame) on_frame();
  });
  if (first_error) return *first_error;
  return graphs;
}

}  // namespace t3dv::report
