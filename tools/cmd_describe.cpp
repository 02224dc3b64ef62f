// t3dv describe FILE.t3da [--tau T] [--labels L] [--json|--dot]: the topology dictionary of a
// capture — classes (sizes, labels), transitions, cycles, the action timeline and the skim
// levels — learned on the fly from a .t3da (a .t3dv's stored dictionary needs the container,
// not wired yet). Text, JSON with the DESIGN.md keys, or a Graphviz graph.
//
// The dictionary module sees shapes only through a ShapeOracle; the adapter over the aMRGs and
// SIM of the topology module lives here so that the dictionary does not depend on topology.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "t3dv/analysis_file.h"
#include "t3dv/dictionary.h"
#include "t3dv/skim.h"

namespace t3dv::cli {
namespace {

/// SIM over the frames of an analysis file. No lower bound is known for SIM yet, so learning is
/// the exhaustive leader rule (exact by construction).
class AnalysisOracle : public ShapeOracle {
 public:
  explicit AnalysisOracle(const AnalysisFile& file) : file_(file) {}
  std::uint32_t frame_count() const override {
    return static_cast<std::uint32_t>(file_.frames.size());
  }
  double dissimilarity(FrameIndex a, FrameIndex b) const override {
    if (a == b) return 0.0;
    return reeb_dissimilarity(file_.frames[a.value()].graph, file_.frames[b.value()].graph);
  }

 private:
  const AnalysisFile& file_;
};

struct DescribeOptions {
  std::string input;
  double tau = 0.1;
  std::string labels;
  bool json = false;
  bool dot = false;
};

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

/// labels.json: {"fps": F, "frames": [{"label": "..."}, ...]}; returns the labels and sets fps
/// when the file has one.
Result<std::vector<std::string>> read_labels(const std::string& path, std::optional<double>* fps) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, read_file_bytes(path, 1ull << 30));
  nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return parse_error(path + ": not a JSON object");
  if (j.contains("fps") && j["fps"].is_number() && fps && !fps->has_value())
    *fps = j["fps"].get<double>();
  if (!j.contains("frames") || !j["frames"].is_array())
    return parse_error(path + ": no \"frames\" array");
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < j["frames"].size(); ++i) {
    const auto& f = j["frames"][i];
    if (!f.is_object() || !f.contains("label") || !f["label"].is_string())
      return parse_error(path + ": frames[" + std::to_string(i) + "] has no string \"label\"");
    labels.push_back(f["label"].get<std::string>());
  }
  return labels;
}

std::string dot_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

int run(const DescribeOptions& o, const CommonOptions& common) {
  if (ends_with(o.input, ".t3dv"))
    return fail("describe",
                unsupported(o.input + ": reading a stored dictionary from .t3dv is not wired "
                                      "yet; describe a .t3da"));
  auto file = read_analysis(o.input);
  if (!file.ok()) return fail("describe", file.status());
  std::optional<double> fps = common.fps;
  std::vector<std::string> labels;
  if (!o.labels.empty()) {
    auto l = read_labels(o.labels, &fps);
    if (!l.ok()) return fail("describe", l.status());
    labels = std::move(l).value();
  }
  AnalysisOracle oracle(*file);
  DictionaryOptions dopt;
  dopt.clustering.tau = o.tau;
  dopt.fps = fps.value_or(file->fps > 0 ? file->fps : 25.0);
  LearningReport rep;
  auto d = learn_dictionary(oracle, dopt, &rep);
  if (!d.ok()) return fail("describe", d.status().with_context(o.input));
  Dictionary& dict = *d;
  if (!labels.empty()) {
    const Status s = annotate_classes(dict, labels);
    if (!s.ok()) return fail("describe", s.with_context(o.labels));
  }
  auto skims = compute_skims(dict, {}, {}, &oracle);
  if (!skims.ok()) return fail("describe", skims.status());
  const std::uint32_t n = dict.frame_count();
  const auto frame_labels = class_labels_per_frame(dict);
  const auto actions = action_segments(frame_labels);
  const auto& level1 = skims->levels[1].stored;

  if (o.dot) {
    std::ostringstream g;
    g << "digraph dictionary {\n  rankdir=LR;\n  node [shape=ellipse];\n";
    for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
      const auto& cls = dict.classes[c];
      g << "  c" << c << " [label=\"" << c;
      if (!cls.label.empty()) g << "\\n" << dot_escape(cls.label);
      g << "\\n" << cls.size << " frames\"];\n";
    }
    for (const auto& e : dict.graph.counts()) {
      if (e.from == e.to) continue;
      const double p = dict.graph.transition(e.from, e.to);
      g << "  c" << e.from.value() << " -> c" << e.to.value() << " [label=\""
        << json_number(std::round(p * 1000) / 1000) << "\", penwidth=" << 1 + 3 * p << "];\n";
    }
    g << "}\n";
    std::cout << g.str();
    return kExitOk;
  }

  if (o.json) {
    using nlohmann::json;
    json j;
    j["frame_count"] = n;
    j["fps"] = dict.fps;
    j["tau"] = dict.tau;
    j["class_count"] = dict.class_count();
    j["sim_calls"] = rep.clustering.sim_calls + rep.reclassification.stats.sim_calls;
    json classes = json::array();
    for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
      const auto& cls = dict.classes[c];
      // No codec has chosen keyframes for a .t3da: the leader stands in as the keyframe.
      classes.push_back({{"id", c},
                         {"label", cls.label.empty() ? json(nullptr) : json(cls.label)},
                         {"label_confidence", cls.label_confidence},
                         {"frames", cls.size},
                         {"leader", cls.leader.value()},
                         {"keyframe", cls.leader.value()},
                         {"probability", dict.graph.occurrence(ClusterIndex(c))},
                         {"stay_probability", dict.graph.stay(ClusterIndex(c))}});
    }
    j["classes"] = classes;
    json transitions = json::array();
    for (const auto& e : dict.graph.counts()) {
      if (e.from == e.to) continue;  // self transitions: the classes' stay_probability
      transitions.push_back({{"from", e.from.value()},
                             {"to", e.to.value()},
                             {"count", e.count},
                             {"probability", dict.graph.transition(e.from, e.to)}});
    }
    j["transitions"] = transitions;
    json cycles = json::array();
    for (const auto& cy : dict.cycles.cycles) {
      json ids = json::array();
      for (ClusterIndex c : cy.classes) ids.push_back(c.value());
      json occ = json::array();
      for (std::uint32_t i : cy.occurrences) {
        const auto& x = dict.cycles.occurrences[i];
        occ.push_back({{"first", x.first.value()}, {"last", x.last.value()}});
      }
      cycles.push_back({{"classes", ids},
                        {"size", cy.mean_size},
                        {"relevance", cy.relevance},
                        {"occurrences", occ}});
    }
    j["cycles"] = cycles;
    json frames = json::array();
    for (std::uint32_t t = 0; t < n; ++t) {
      // What `encode` stores by default (--store-level 0): every frame; level 1 beside it.
      frames.push_back(
          {{"class", dict.frame_class[t].value()},
           {"label", frame_labels[t].empty() ? json(nullptr) : json(frame_labels[t])},
           {"stored", true},
           {"stored_level1", std::binary_search(level1.begin(), level1.end(), FrameIndex(t))}});
    }
    j["frames"] = frames;
    json acts = json::array();
    for (const auto& a : actions)
      acts.push_back({{"label", a.label}, {"first", a.first.value()}, {"last", a.last.value()}});
    j["actions"] = acts;
    json skim = json::array();
    for (const auto& lv : skims->levels)
      skim.push_back({{"level", lv.level},
                      {"stored_frames", lv.stored.size()},
                      {"kept_frames", lv.timeline.size()},
                      {"ratio", lv.ratio(n)}});
    j["skim"] = skim;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }

  std::printf(
      "%s: %u frames at %g fps, tau %g: %u classes (%u before reclassifying isolated "
      "patterns), %llu SIM calls\n",
      o.input.c_str(), n, dict.fps, dict.tau, dict.class_count(),
      rep.classes_before_reclassification,
      (unsigned long long)(rep.clustering.sim_calls + rep.reclassification.stats.sim_calls));
  std::printf("\nclasses (id: frames, P, stay, leader, label):\n");
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    const auto& cls = dict.classes[c];
    std::printf("  %4u: %5u frames  P %.4f  stay %.3f  leader %5u  %s", c, cls.size,
                dict.graph.occurrence(ClusterIndex(c)), dict.graph.stay(ClusterIndex(c)),
                cls.leader.value(), cls.label.empty() ? "-" : cls.label.c_str());
    if (!cls.label.empty()) std::printf(" (%.0f%%)", 100 * cls.label_confidence);
    std::printf("\n");
  }
  std::printf("\ntransitions (from -> to: count, P(to|from)):\n");
  for (const auto& e : dict.graph.counts()) {
    if (e.from == e.to) continue;
    std::printf("  %4u -> %4u: %4u  %.3f\n", e.from.value(), e.to.value(), e.count,
                dict.graph.transition(e.from, e.to));
  }
  std::printf("\ncycles (%zu occurrences, %zu distinct):\n", dict.cycles.occurrences.size(),
              dict.cycles.cycles.size());
  for (const auto& cy : dict.cycles.cycles) {
    std::printf("  ");
    for (std::size_t i = 0; i < cy.classes.size(); ++i)
      std::printf("%s%u", i ? " > " : "", cy.classes[i].value());
    std::printf(": %zu occurrence(s), mean size %.1f frames, relevance %.4f\n",
                cy.occurrences.size(), cy.mean_size, cy.relevance);
  }
  std::printf("\nactions (label: first..last):\n");
  if (actions.empty()) std::printf("  (no labels; use --labels)\n");
  for (const auto& a : actions)
    std::printf("  %s: %u..%u\n", a.label.c_str(), a.first.value(), a.last.value());
  std::printf("\nskim levels (stored, kept, ratio):\n");
  for (const auto& lv : skims->levels)
    std::printf("  level %u: %6zu stored  %6zu kept  %.2f:1\n", lv.level, lv.stored.size(),
                lv.timeline.size(), lv.ratio(n));
  return kExitOk;
}

CommandRegistration reg("describe", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "describe", "Classes, labels, Markov graph, cycles and action timeline of a capture");
  auto opts = std::make_shared<DescribeOptions>();
  sub->add_option("input", opts->input, "a .t3da (the dictionary is learned on the fly)")
      ->required();
  sub->add_option("--tau", opts->tau, "class threshold on SIM, in (0, 1] (default 0.1)")
      ->check(CLI::Range(1e-9, 1.0));
  sub->add_option("--labels", opts->labels, "labels.json of the capture (class annotations)");
  auto* json = sub->add_flag("--json", opts->json,
                             "print JSON (classes, transitions, cycles, frames, actions, skim)");
  auto* dot = sub->add_flag("--dot", opts->dot, "print the Markov graph for Graphviz");
  json->excludes(dot);
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
