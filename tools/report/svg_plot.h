// Inline SVG figures of `t3dv report`: line plots with axes, ticks and labels; horizontal bar
// charts; band charts (timelines of coloured frame runs with a legend). Every function returns
// one self-contained `<svg>` element (text escaped), sized in CSS pixels.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace t3dv::report {

/// About `target` "nice" tick values (1, 2, 5 × 10^k steps) covering [lo, hi], inside it.
/// lo == hi gives that one value. Precondition: finite lo <= hi.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

struct LineSeries {
  std::string name;  ///< legend text (no legend when every series' name is empty)
  std::string color = "#1f77b4";
  std::vector<double> x, y;  ///< same length; non-finite points are skipped (the line breaks)
  bool markers = false;      ///< a dot on every point
};

struct PlotOptions {
  int width = 1100;
  int height = 260;
  std::string x_label;
  std::string y_label;
  std::optional<double> x_min, x_max, y_min, y_max;  ///< default: the data's range
};

/// A line plot of the series. With no finite point the axes are drawn over [0, 1].
std::string line_plot(const std::vector<LineSeries>& series, const PlotOptions& options);

struct BarItem {
  std::string label;
  double value = 0;  ///< >= 0
  std::string color = "#4c78a8";
  std::string value_text;  ///< printed after the bar
};

/// Horizontal bars, one row per item, scaled to the largest value, with an x axis.
std::string horizontal_bars(const std::vector<BarItem>& items, const std::string& x_label,
                            int width = 1100);

/// A run of frames [first, last] drawn in one colour on a band.
struct BandSegment {
  std::uint32_t first = 0;
  std::uint32_t last = 0;
  std::string color;
  std::string tooltip;  ///< <title> text
  std::string text;     ///< drawn inside the segment when it fits
};
struct Band {
  std::string name;
  std::vector<BandSegment> segments;
};
struct LegendEntry {
  std::string color;
  std::string text;
};

/// Bands stacked vertically over a shared frame axis [0, frame_count) (ticks in frames, the
/// axis label also giving seconds at `fps`), then the legend entries wrapped in rows.
std::string band_chart(const std::vector<Band>& bands, std::uint32_t frame_count, double fps,
                       const std::vector<LegendEntry>& legend, int width = 1100);

}  // namespace t3dv::report
