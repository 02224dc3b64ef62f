// t3dv describe IN.t3dv|FILE.t3da [--tau T] [--labels L] [--json|--dot]: the topology dictionary
// of a capture — classes (sizes, labels), transitions, cycles, the action timeline and the skim
// levels — read from a .t3dv's dict and skim chunks, or learned on the fly from a .t3da
// (tools/model.h). Text, JSON with the keys README's `t3dv describe` lists, or a Graphviz graph.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "model.h"
#include "t3dv/dictionary.h"
#include "t3dv/skim.h"

namespace t3dv::cli {
namespace {

struct DescribeOptions {
  std::string input;
  double tau = 0.1;
  std::string labels;
  bool json = false;
  bool dot = false;
};

std::string dot_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

/// --dot: the Markov graph for Graphviz, one node per class, one edge per transition.
void print_dot(const Dictionary& dict) {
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
}

/// The --json keys of the dictionary itself: its header fields, classes, transitions, cycles.
void add_dictionary_json(nlohmann::json& j, const Model& model) {
  using nlohmann::json;
  const Dictionary& dict = model.dict;
  j["frame_count"] = dict.frame_count();
  j["fps"] = dict.fps;
  j["tau"] = dict.tau;
  j["class_count"] = dict.class_count();
  j["source"] = model.stored ? "stored" : "learned";
  if (!model.stored) j["sim_calls"] = model.sim_calls;
  json classes = json::array();
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    const auto& cls = dict.classes[c];
    // A .t3dv: the keyframe of the leader frame's index entry; a .t3da: the leader.
    classes.push_back({{"id", c},
                       {"label", cls.label.empty() ? json(nullptr) : json(cls.label)},
                       {"label_confidence", cls.label_confidence},
                       {"frames", cls.size},
                       {"leader", cls.leader.value()},
                       {"keyframe", model.class_keyframe[c]},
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
}

/// The --json keys of the timeline: every frame, the actions, the skim levels.
void add_timeline_json(nlohmann::json& j, const Model& model,
                       const std::vector<std::string>& frame_labels,
                       const std::vector<ActionSegment>& actions) {
  using nlohmann::json;
  const Dictionary& dict = model.dict;
  const std::vector<SkimLevel>& skims = model.skims;
  const std::uint32_t n = dict.frame_count();
  static const std::vector<FrameIndex> kNoFrames;
  const auto& level1 = skims.size() > 1 ? skims[1].stored : kNoFrames;
  json frames = json::array();
  for (std::uint32_t t = 0; t < n; ++t) {
    // stored: a .t3dv's index (the frame has a transform record); a .t3da: what `encode`
    // stores by default (--store-level 0), every frame. Level 1's stored set beside it.
    frames.push_back(
        {{"class", dict.frame_class[t].value()},
         {"label", frame_labels[t].empty() ? json(nullptr) : json(frame_labels[t])},
         {"stored", bool(model.frame_stored[t])},
         {"stored_level1", std::binary_search(level1.begin(), level1.end(), FrameIndex(t))}});
  }
  j["frames"] = frames;
  json acts = json::array();
  for (const auto& a : actions)
    acts.push_back({{"label", a.label}, {"first", a.first.value()}, {"last", a.last.value()}});
  j["actions"] = acts;
  json skim = json::array();
  for (const auto& lv : skims)
    skim.push_back({{"level", lv.level},
                    {"stored_frames", lv.stored.size()},
                    {"kept_frames", lv.timeline.size()},
                    {"ratio", lv.ratio(n)}});
  j["skim"] = skim;
}

/// The text report's dictionary part: the summary line, classes, transitions, cycles.
void print_dictionary_text(const std::string& input, const Model& model) {
  const Dictionary& dict = model.dict;
  const std::uint32_t n = dict.frame_count();
  if (model.stored) {
    std::printf("%s: %u frames at %g fps, tau %g: %u classes (stored dictionary)\n", input.c_str(),
                n, dict.fps, dict.tau, dict.class_count());
  } else {
    std::printf(
        "%s: %u frames at %g fps, tau %g: %u classes (%u before reclassifying isolated "
        "patterns), %llu SIM calls\n",
        input.c_str(), n, dict.fps, dict.tau, dict.class_count(),
        model.classes_before_reclassification, (unsigned long long)model.sim_calls);
  }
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
}

/// The text report's timeline part: the actions and the skim levels.
void print_timeline_text(const Model& model, const std::vector<ActionSegment>& actions) {
  const std::uint32_t n = model.dict.frame_count();
  std::printf("\nactions (label: first..last):\n");
  if (actions.empty()) std::printf("  (no labels; use --labels)\n");
  for (const auto& a : actions)
    std::printf("  %s: %u..%u\n", a.label.c_str(), a.first.value(), a.last.value());
  std::printf("\nskim levels (stored, kept, ratio):\n");
  if (model.skims.empty()) std::printf("  (%s)\n", model.skims_missing.c_str());
  for (const auto& lv : model.skims)
    std::printf("  level %u: %6zu stored  %6zu kept  %.2f:1\n", lv.level, lv.stored.size(),
                lv.timeline.size(), lv.ratio(n));
}

int run(const DescribeOptions& o, const CommonOptions& common) {
  ModelOptions mo;
  mo.tau = o.tau;
  mo.labels = o.labels;
  mo.fps = common.fps;
  auto model = load_model(o.input, mo);
  if (!model.ok()) return fail("describe", model.status());
  const auto frame_labels = class_labels_per_frame(model->dict);
  const auto actions = action_segments(frame_labels);
  if (o.dot) {
    print_dot(model->dict);
  } else if (o.json) {
    nlohmann::json j;
    add_dictionary_json(j, *model);
    add_timeline_json(j, *model, frame_labels, actions);
    std::cout << j.dump(2) << "\n";
  } else {
    print_dictionary_text(o.input, *model);
    print_timeline_text(*model, actions);
  }
  return kExitOk;
}

CommandRegistration reg("describe", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "describe", "Classes, labels, Markov graph, cycles and action timeline of a capture");
  auto opts = std::make_shared<DescribeOptions>();
  sub->add_option("input", opts->input,
                  "a .t3dv (its stored dictionary) or a .t3da (the dictionary is learned on the "
                  "fly)")
      ->required();
  sub->add_option("--tau", opts->tau, "class threshold on SIM, in (0, 1] (default 0.1; .t3da only)")
      ->check(check::real(0.0, 1.0, true));
  sub->add_option("--labels", opts->labels, "labels.json of the capture (class annotations)");
  auto* json = sub->add_flag("--json", opts->json,
                             "print JSON (classes, transitions, cycles, frames, actions, skim)");
  auto* dot = sub->add_flag("--dot", opts->dot, "print the Markov graph for Graphviz");
  json->excludes(dot);
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
