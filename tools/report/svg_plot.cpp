// SVG figure generators of the report (svg_plot.h). Coordinates are rounded to 0.1 px to keep
// the page small.
#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "html.h"

namespace t3dv::report {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  std::string s = buf;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

// The 1, 2, 5 × 10^k step nearest (in ratio) to range / target.
double tick_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double best = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (std::fabs(std::log(m * mag / raw)) < std::fabs(std::log(best / raw))) best = m * mag;
  }
  return best;
}

// A tick label: compact k/M suffixes for large values, else as many decimals as the step needs.
std::string tick_label(double v, double step) {
  const double a = std::fabs(v);
  if (a >= 1e6 && step >= 1e5) return fixed(v / 1e6, step >= 1e6 ? 0 : 1) + "M";
  if (a >= 1e4 && step >= 1e3) return fixed(v / 1e3, step >= 1e3 * 10 ? 0 : 1) + "k";
  const int decimals = step >= 1 ? 0 : int(std::ceil(-std::log10(step) - 1e-9));
  return fixed(v, std::clamp(decimals, 0, 6));
}

std::string svg_open(int w, int h, const std::string& label) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(w) + "\" height=\"" +
         std::to_string(h) + "\" viewBox=\"0 0 " + std::to_string(w) + " " + std::to_string(h) +
         "\" role=\"img\" aria-label=\"" + html_escape(label) +
         "\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"11\">";
}

std::string text(double x, double y, const std::string& s, const char* anchor = "start",
                 const std::string& extra = "") {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + anchor + "\"" + extra +
         ">" + html_escape(s) + "</text>";
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double step = tick_step(lo, hi, target);
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
    if (t.size() > 100) break;
  }
  return t;
}

std::string line_plot(const std::vector<LineSeries>& series, const PlotOptions& o) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const LineSeries& s : series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (o.x_min) x0 = *o.x_min;
  if (o.x_max) x1 = *o.x_max;
  if (o.y_min) y0 = *o.y_min;
  if (o.y_max) y1 = *o.y_max;
  if (!(x1 > x0)) x1 = x0 + 1;
  if (!(y1 > y0)) {
    const double pad = std::max(1.0, std::fabs(y0) * 0.05);
    y0 -= pad, y1 += pad;
  }
  // Round the y range out to ticks so the data never touches the frame.
  const double ystep = tick_step(y0, y1, 5);
  if (!o.y_min) y0 = std::floor(y0 / ystep) * ystep;
  if (!o.y_max) y1 = std::ceil(y1 / ystep) * ystep;
  if (!(y1 > y0)) y1 = y0 + ystep;

  const double left = 70, right = 20, top = 14, bottom = 44;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  auto X = [&](double v) { return left + (v - x0) / (x1 - x0) * pw; };
  auto Y = [&](double v) { return top + (1 - (v - y0) / (y1 - y0)) * ph; };

  std::string s = svg_open(o.width, o.height, o.y_label + " by " + o.x_label);
  s += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(pw) + "\" height=\"" +
       num(ph) + "\" fill=\"#fff\" stroke=\"#999\"/>";
  const double xs = tick_step(x0, x1, 10);
  for (double t : nice_ticks(x0, x1, 10)) {
    s += "<line x1=\"" + num(X(t)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(X(t)) + "\" y2=\"" +
         num(top + ph + 4) + "\" stroke=\"#e4e4e4\"/>";
    s += text(X(t), top + ph + 16, tick_label(t, xs), "middle");
  }
  const double ys = tick_step(y0, y1, 5);
  for (double t : nice_ticks(y0, y1, 5)) {
    s += "<line x1=\"" + num(left - 4) + "\" y1=\"" + num(Y(t)) + "\" x2=\"" + num(left + pw) +
         "\" y2=\"" + num(Y(t)) + "\" stroke=\"#e4e4e4\"/>";
    s += text(left - 7, Y(t) + 4, tick_label(t, ys), "end");
  }
  s += text(left + pw / 2, o.height - 8, o.x_label, "middle");
  s += text(14, top + ph / 2, o.y_label, "middle",
            " transform=\"rotate(-90 14 " + num(top + ph / 2) + ")\"");
  bool any_name = false;
  for (const LineSeries& ser : series) {
    any_name |= !ser.name.empty();
    std::string path;
    bool pen = false;
    std::string dots;
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) {
        pen = false;
        continue;
      }
      const double px = X(ser.x[i]), py = Y(std::clamp(ser.y[i], y0, y1));
      path.append(pen ? "L" : "M").append(num(px)).append(" ").append(num(py));
      pen = true;
      if (ser.markers) dots += "<circle cx=\"" + num(px) + "\" cy=\"" + num(py) + "\" r=\"2\"/>";
    }
    if (!path.empty()) {
      s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + ser.color +
           "\" stroke-width=\"1.5\"/>";
    }
    if (!dots.empty()) s += "<g fill=\"" + ser.color + "\">" + dots + "</g>";
  }
  if (any_name) {
    double lx = left + 10;
    for (const LineSeries& ser : series) {
      if (ser.name.empty()) continue;
      s += "<rect x=\"" + num(lx) + "\" y=\"" + num(top + 6) +
           "\" width=\"12\" height=\"4\" fill=\"" + ser.color + "\"/>";
      s += text(lx + 16, top + 12, ser.name);
      lx += 24 + 7.0 * double(ser.name.size());
    }
  }
  s += "</svg>";
  return s;
}

std::string horizontal_bars(const std::vector<BarItem>& items, const std::string& x_label,
                            int width) {
  const double left = 90, right = 150, top = 8, row = 22, axis = 40;
  const int height = int(top + row * double(items.size()) + axis);
  double vmax = 0;
  for (const BarItem& b : items) vmax = std::max(vmax, b.value);
  if (!(vmax > 0)) vmax = 1;
  const std::vector<double> ticks = nice_ticks(0, vmax, 6);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : vmax;
  const double xmax = std::max(vmax, ticks.back());
  const double pw = width - left - right;
  auto X = [&](double v) { return left + v / xmax * pw; };
  std::string s = svg_open(width, height, x_label);
  const double bottom = top + row * double(items.size());
  for (double t : ticks) {
    s += "<line x1=\"" + num(X(t)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(X(t)) + "\" y2=\"" +
         num(bottom + 4) + "\" stroke=\"#e4e4e4\"/>";
    s += text(X(t), bottom + 16, tick_label(t, step), "middle");
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    const BarItem& b = items[i];
    const double y = top + row * double(i);
    s += text(left - 6, y + 15, b.label, "end");
    s += "<rect x=\"" + num(left) + "\" y=\"" + num(y + 3) + "\" width=\"" +
         num(std::max(1.0, X(b.value) - left)) + "\" height=\"" + num(row - 6) + "\" fill=\"" +
         b.color + "\"><title>" + html_escape(b.label + ": " + b.value_text) + "</title></rect>";
    s += text(X(b.value) + 6, y + 15, b.value_text);
  }
  s += "<line x1=\"" + num(left) + "\" y1=\"" + num(top) + "\" x2=\"" + num(left) + "\" y2=\"" +
       num(bottom) + "\" stroke=\"#999\"/>";
  s += text(left + pw / 2, height - 6, x_label, "middle");
  s += "</svg>";
  return s;
}

std::string band_chart(const std::vector<Band>& bands, std::uint32_t frame_count, double fps,
                       const std::vector<LegendEntry>& legend, int width) {
  const double left = 100, right = 16, top = 6, band_h = 26, gap = 6, axis = 40;
  const double pw = width - left - right;
  const double bands_bottom = top + double(bands.size()) * (band_h + gap);
  // Legend: entries of a fixed width in rows.
  const double entry_w = 180, entry_h = 18;
  const int per_row = std::max(1, int((width - 20) / entry_w));
  const int legend_rows = int((legend.size() + std::size_t(per_row) - 1) / std::size_t(per_row));
  const int height = int(bands_bottom + axis + legend_rows * entry_h + 8);
  const double n = std::max<double>(1, frame_count);
  auto X = [&](double f) { return left + f / n * pw; };

  std::string s = svg_open(width, height, "timeline");
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const double y = top + double(b) * (band_h + gap);
    s += text(left - 6, y + band_h / 2 + 4, bands[b].name, "end");
    s += "<rect x=\"" + num(left) + "\" y=\"" + num(y) + "\" width=\"" + num(pw) + "\" height=\"" +
         num(band_h) + "\" fill=\"#f0f0f0\"/>";
    for (const BandSegment& seg : bands[b].segments) {
      const double x = X(seg.first), w = X(double(seg.last) + 1) - x;
      s += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(w, 0.3)) +
           "\" height=\"" + num(band_h) + "\" fill=\"" + seg.color + "\">";
      if (!seg.tooltip.empty()) s += "<title>" + html_escape(seg.tooltip) + "</title>";
      s += "</rect>";
      if (!seg.text.empty() && w > 7.0 * double(seg.text.size()) + 6) {
        s += text(x + w / 2, y + band_h / 2 + 4, seg.text, "middle",
                  " fill=\"" + text_color_on(seg.color) + "\"");
      }
    }
  }
  const std::vector<double> ticks = nice_ticks(0, n, 12);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : n;
  for (double t : ticks) {
    s += "<line x1=\"" + num(X(t)) + "\" y1=\"" + num(bands_bottom - gap) + "\" x2=\"" + num(X(t)) +
         "\" y2=\"" + num(bands_bottom) + "\" stroke=\"#666\"/>";
    s += text(X(t), bands_bottom + 12, tick_label(t, step), "middle");
  }
  s += text(left + pw / 2, bands_bottom + 28,
            "frame (" + std::to_string(frame_count) + " frames, " + fixed(n / fps, 1) + " s at " +
                fixed(fps, 2) + " fps)",
            "middle");
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const double x = 10 + entry_w * double(int(i) % per_row);
    const double y = bands_bottom + axis + entry_h * double(int(i) / per_row);
    s += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"12\" height=\"12\" fill=\"" +
         legend[i].color + "\"/>";
    std::string t = legend[i].text;
    if (t.size() > 26) {
      std::size_t cut = 25;  // on a UTF-8 character boundary
      while (cut > 0 && (static_cast<unsigned char>(t[cut]) & 0xC0) == 0x80) --cut;
      t = t.substr(0, cut) + "…";
    }
    s += text(x + 16, y + 10, t);
  }
  s += "</svg>";
  return s;
}

}  // namespace t3dv::report
