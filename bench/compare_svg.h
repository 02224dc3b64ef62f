// A small SVG line-plot writer for the benchmarks' rate–distortion figures: several labelled
// series on linear or log10 axes with ticks, grid and a legend. No dependencies.
#pragma once

#include <string>
#include <vector>

namespace t3dv::bench {

struct PlotSeries {
  std::string name;
  std::string colour;  ///< any SVG colour, e.g. "#1f77b4"
  std::vector<double> x, y;
  std::vector<std::string> point_labels;  ///< optional, one per point (drawn beside it)
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_x = false;  ///< log10 x axis (x must be > 0)
  int width = 720, height = 480;
};

/// The plot as an SVG document. Non-finite points (and x ≤ 0 on a log axis) are skipped.
std::string render_svg_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace t3dv::bench
