// The dictionary sections of the report (sections.h): timeline, Markov graph, skim levels.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

#include "graphviz.h"
#include "sections.h"
#include "svg_plot.h"

namespace t3dv::report {
namespace {

// At most this many classes get a legend entry (the largest); the rest are summarised.
constexpr std::size_t kLegendClasses = 30;
// Beyond this many edges the graph carries counts in tooltips only (labels would overlap).
constexpr std::size_t kMaxLabelledEdges = 120;

std::string class_name(const Dictionary& dict, std::uint32_t c) {
  const std::string& l = dict.classes[c].label;
  return "class " + std::to_string(c) + (l.empty() ? "" : " · " + l);
}

std::string frames_text(std::uint32_t a, std::uint32_t b) {
  return a == b ? "frame " + std::to_string(a)
                : "frames " + std::to_string(a) + "–" + std::to_string(b);
}

std::string dot_quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";  // dot's centred line break
    } else {
      o += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
    }
  }
  return o + "\"";
}

}  // namespace

Section timeline_section(const Dictionary& dict) {
  const std::uint32_t n = dict.frame_count();
  Band classes{"class", {}};
  for (std::uint32_t a = 0; a < n;) {
    std::uint32_t b = a;
    while (b + 1 < n && dict.frame_class[b + 1] == dict.frame_class[a]) ++b;
    const std::uint32_t c = dict.frame_class[a].value();
    classes.segments.push_back(
        {a, b, class_color(c), class_name(dict, c) + ": " + frames_text(a, b), std::to_string(c)});
    a = b + 1;
  }
  Band labels{"label", {}};
  const std::vector<std::string> per_frame = class_labels_per_frame(dict);
  for (const ActionSegment& s : action_segments(per_frame)) {
    labels.segments.push_back({s.first.value(), s.last.value(), label_color(s.label),
                               s.label + ": " + frames_text(s.first.value(), s.last.value()),
                               s.label});
  }
  // Legend: the largest classes, then every label.
  std::vector<std::uint32_t> order(dict.class_count());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return dict.classes[a].size > dict.classes[b].size;
  });
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < order.size() && i < kLegendClasses; ++i) {
    const std::uint32_t c = order[i];
    legend.push_back(
        {class_color(c), class_name(dict, c) + " (" + std::to_string(dict.classes[c].size) + ")"});
  }
  if (order.size() > kLegendClasses) {
    legend.push_back(
        {"#ffffff", "+" + std::to_string(order.size() - kLegendClasses) + " smaller classes"});
  }
  std::map<std::string, std::uint32_t> label_frames;
  for (const std::string& l : per_frame) ++label_frames[l];
  for (const auto& [l, count] : label_frames) {
    legend.push_back({label_color(l), (l.empty() ? std::string("(no label)") : "label " + l) +
                                          " (" + std::to_string(count) + ")"});
  }
  Section s{"timeline", "Class timeline", ""};
  s.body =
      "<p>One bar per frame, coloured by its topology class (colour from the class id); the "
      "second band is the action label stored with each class. " +
      std::to_string(dict.class_count()) + " classes over " + std::to_string(n) +
      " frames; legend: classes by size (frames), then labels.</p>\n<figure>" +
      band_chart({classes, labels}, n, dict.fps, legend) +
      "<figcaption>Class and label timeline (hover a run for its frames).</figcaption>"
      "</figure>";
  return s;
}

Result<Section> markov_section(const Dictionary& dict) {
  const MarkovGraph& g = dict.graph;
  std::uint32_t max_size = 1, max_count = 1;
  std::size_t edges = 0;
  for (const DictionaryClass& c : dict.classes) max_size = std::max(max_size, c.size);
  for (const TransitionCount& t : g.counts()) {
    if (t.from == t.to) continue;
    max_count = std::max(max_count, t.count);
    ++edges;
  }
  const bool edge_labels = edges <= kMaxLabelledEdges;
  std::ostringstream d;
  d << "digraph markov {\n  rankdir=LR;\n  graph [fontname=\"DejaVu Sans\", bgcolor=\"white\", "
       "nodesep=0.25, ranksep=0.4];\n  node [shape=circle, style=filled, fontname=\"DejaVu "
       "Sans\", fontsize=10, color=\"#333333\"];\n  edge [fontname=\"DejaVu "
       "Sans\", fontsize=8, color=\"#555555\", arrowsize=0.6];\n";
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    const DictionaryClass& cls = dict.classes[c];
    const double frac = double(cls.size) / double(max_size);
    std::string label = std::to_string(c);
    if (!cls.label.empty()) label.append("\n").append(cls.label);
    label.append("\n").append(std::to_string(cls.size)).append(" fr");
    const double stay = g.stay(ClusterIndex(c));
    if (stay > 0) label += "\nstay " + fixed(stay, 2);
    d << "  c" << c << " [label=" << dot_quote(label)
      << ", width=" << fixed(0.45 + 1.1 * std::sqrt(frac), 2)
      << ", fillcolor=" << dot_quote(class_color(c))
      << ", fontcolor=" << dot_quote(text_color_on(class_color(c))) << ", tooltip="
      << dot_quote(class_name(dict, c) + ": " + std::to_string(cls.size) + " frames") << "];\n";
  }
  for (const TransitionCount& t : g.counts()) {
    if (t.from == t.to) continue;  // shown as the node's stay probability
    const double p = g.transition(t.from, t.to);
    const std::string text = std::to_string(t.count) + " (" + fixed(p, 2) + ")";
    d << "  c" << t.from.value() << " -> c" << t.to.value()
      << " [penwidth=" << fixed(0.6 + 4.4 * double(t.count) / double(max_count), 2);
    if (edge_labels) d << ", label=" << dot_quote(text);
    d << ", tooltip="
      << dot_quote(std::to_string(t.from.value()) + " → " + std::to_string(t.to.value()) + ": " +
                   text)
      << "];\n";
  }
  d << "}\n";
  T3DV_ASSIGN_OR_RETURN(std::string svg, render_dot_svg(d.str()));
  Section s{"markov", "Markov graph", ""};
  s.body =
      "<p>Classes as nodes (size by frame count; label: id, stored label, frames, stay "
      "probability), transitions between consecutive frames' classes as edges (width by "
      "count; label: count and P(to | from), Eq. 5, over leaving transitions). Laid out by "
      "Graphviz <code>dot</code>. " +
      std::to_string(dict.class_count()) + " classes, " + std::to_string(edges) +
      " transitions between distinct classes" +
      (edge_labels ? "" : " (counts in the edges' tooltips)") + ".</p>\n<figure class=\"graph\">" +
      svg + "<figcaption>Markov graph of the topology classes.</figcaption></figure>";
  return s;
}

Section skim_section(const std::vector<SkimLevel>& levels, std::uint32_t frame_count, double fps,
                     const std::string& missing) {
  Section s{"skim", "Skim levels", ""};
  if (levels.empty()) {
    s.body = "<p class=\"note\">No skim tables: " + html_escape(missing) + ".</p>";
    return s;
  }
  std::string t =
      "<table><tr><th>level</th><th>stored frames</th><th>stored share</th><th>kept frames</th>"
      "<th>ratio (total / kept)</th></tr>";
  std::vector<Band> bands;
  for (const SkimLevel& l : levels) {
    t += "<tr><td>" + std::to_string(l.level) + "</td><td>" + std::to_string(l.stored.size()) +
         "</td><td>" +
         fixed(frame_count ? 100.0 * double(l.stored.size()) / double(frame_count) : 0.0, 1) +
         " %</td><td>" + std::to_string(l.timeline.size()) + "</td><td>" +
         fixed(l.ratio(frame_count), 2) + " : 1</td></tr>";
    Band b{"level " + std::to_string(l.level), {}};
    const std::string color = class_color(1000 + l.level);
    for (std::size_t i = 0; i < l.timeline.size();) {
      std::size_t j = i;
      while (j + 1 < l.timeline.size() && l.timeline[j + 1].value() == l.timeline[j].value() + 1)
        ++j;
      b.segments.push_back({l.timeline[i].value(), l.timeline[j].value(), color,
                            "kept: " + frames_text(l.timeline[i].value(), l.timeline[j].value()),
                            ""});
      i = j + 1;
    }
    bands.push_back(std::move(b));
  }
  t += "</table>";
  s.body =
      "<p>Each level stores the transforms of some frames (the others are interpolated) and "
      "keeps a timeline for playback; grey gaps below are frames the level cuts.</p>\n" +
      t + "<figure>" + band_chart(bands, frame_count, fps, {}) +
      "<figcaption>Kept frames per skim level (x axis in frames).</figcaption></figure>";
  return s;
}

}  // namespace t3dv::report
