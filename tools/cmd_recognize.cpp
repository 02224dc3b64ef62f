// t3dv recognize MODEL CAPTURE [--depth D] [--tau T] [--labels L] [--json]: the class and label
// of every frame of a new capture against a dictionary (paper §5.2, spec/dictionary.md §10).
// MODEL is a .t3dv (stored dictionary and leader descriptors) or a .t3da (learned on the fly);
// CAPTURE is a capture directory (its frames are analysed in parallel) or its .t3da.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.h"
#include "model.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/recognition.h"
#include "t3dv/io.h"

namespace t3dv::cli {
namespace {

struct RecognizeOptions {
  std::string model;
  std::string capture;
  std::string depth = "2";
  double tau = 0.1;
  bool tau_given = false;
  std::string labels;
  double label_transfer = 2.0;
  bool no_label_switches = false;
  bool json = false;
};

Result<std::uint32_t> parse_depth(const std::string& s) {
  if (s == "unlimited" || s == "inf") return RecognitionOptions::kUnlimited;
  try {
    std::size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= 0 && v < 1000000) return std::uint32_t(v);
  } catch (...) {
  }
  return invalid_argument("--depth " + s + ": expected a number >= 0 or \"unlimited\"");
}

/// The capture's analysis: a .t3da as is, or a capture directory / list analysed now with the
/// model's resolution.
Result<AnalysisFile> capture_analysis(const std::string& path, int levels,
                                      const CommonOptions& common) {
  if (ends_with(path, ".t3da")) return read_analysis(path);
  T3DV_ASSIGN_OR_RETURN(Capture capture, open_capture(path, common.fps));
  CaptureAnalysisOptions opts;
  opts.topology.levels = levels;
  opts.threads = common.threads;
  Progress progress("analyze", capture.frame_paths.size(), common.quiet);
  opts.on_frame = [&progress] { progress.advance(); };
  auto file = analyze_capture(capture, opts);
  progress.finish();
  return file;
}

int run(const RecognizeOptions& o, const CommonOptions& common) {
  auto depth = parse_depth(o.depth);
  if (!depth.ok()) {
    std::fprintf(stderr, "t3dv recognize: %s\n", depth.status().message().c_str());
    return kExitUsage;
  }
  ModelOptions mo;
  mo.tau = o.tau;
  mo.labels = o.labels;
  mo.fps = common.fps;
  mo.skims = false;
  auto model = load_model(o.model, mo);
  if (!model.ok()) return fail("recognize", model.status());
  if (model->dict.class_count() == 0) {
    return fail("recognize", invalid_argument(o.model + ": the dictionary has no classes"));
  }
  auto capture = capture_analysis(o.capture, model->levels, common);
  if (!capture.ok()) return fail("recognize", capture.status());
  const std::uint32_t n = std::uint32_t(capture->frames.size());
  if (n == 0) return fail("recognize", invalid_argument(o.capture + ": no frames"));

  RecognitionOptions ropt;
  // A stored model recognises with its own tau unless --tau overrides it.
  ropt.tau = model->stored && !o.tau_given ? model->dict.tau : o.tau;
  ropt.depth = *depth;
  ropt.label_transfer_factor = o.label_transfer;
  // Label switches (spec/dictionary.md §10) need the training frames' labels: learned from
  // --labels when given (a stored dictionary keeps class labels only).
  LabelSwitchModel switches;
  if (!o.labels.empty() && !o.no_label_switches) {
    std::optional<double> labels_fps;
    auto labels = read_labels(o.labels, &labels_fps);
    if (!labels.ok()) return fail("recognize", labels.status());
    auto learned = learn_label_switches(model->dict, *labels, ropt.isolated.max_run);
    if (!learned.ok()) return fail("recognize", learned.status().with_context(o.labels));
    switches = std::move(learned).value();
    ropt.label_switches = &switches;
  }
  const auto& frames = capture->frames;
  const auto& leaders = model->leader_graphs;
  const LeaderComparator compare = [&](FrameIndex f, const ClassLeader& l) {
    const ReebGraph& g = frames[f.value()].graph;
    return reeb_dissimilarity(g, l.provisional ? frames[l.frame.value()].graph : leaders[l.id]);
  };
  auto result = recognize_sequence(model->dict, n, compare, ropt);
  if (!result.ok()) return fail("recognize", result.status());

  std::uint64_t calls = 0;
  std::uint32_t provisional_frames = 0, provisional_classes = 0, transferred_frames = 0;
  std::uint32_t switched_frames = 0;
  for (const RecognizedFrame& r : *result) {
    calls += r.sim_calls;
    switched_frames += r.label_switched;
    if (r.provisional) {
      ++provisional_frames;
      provisional_classes = std::max(provisional_classes, r.id + 1);
      transferred_frames += r.label_class != kNoLabelClass && !r.label_smoothed &&
                            !model->dict.classes[r.label_class].label.empty();
    }
  }
  // A provisional class carries the label transferred from its nearest dictionary class (if
  // any within the relaxed threshold; spec/dictionary.md §10).
  auto label_of = [&](const RecognizedFrame& r) -> const std::string& {
    static const std::string none;
    return r.label_class == kNoLabelClass ? none : model->dict.classes[r.label_class].label;
  };
  const double mean_calls = double(calls) / double(n);
  const std::uint32_t depth_shown = ropt.depth;

  if (o.json) {
    using nlohmann::json;
    json j;
    j["model"] = o.model;
    j["capture"] = o.capture;
    j["frame_count"] = n;
    j["class_count"] = model->dict.class_count();
    j["tau"] = ropt.tau;
    j["depth"] =
        depth_shown == RecognitionOptions::kUnlimited ? json("unlimited") : json(depth_shown);
    json fr = json::array();
    for (const RecognizedFrame& r : *result) {
      const std::string& label = label_of(r);
      json f = {{"class", r.provisional ? json(r.name()) : json(r.id)},
                {"label", label.empty() ? json(nullptr) : json(label)},
                {"sim_calls", r.sim_calls}};
      // Where the label comes from: the frame's own class, (provisional classes) the nearest
      // dictionary class, with the dissimilarity of the two leaders, or the temporal smoothing
      // of labels (the class whose label the neighbouring frames carry).
      if (!label.empty()) {
        f["label_confidence"] = model->dict.classes[r.label_class].label_confidence;
        f["label_source"] = r.label_smoothed   ? "smoothed"
                            : r.label_switched ? "switch"
                            : r.provisional    ? "transfer"
                                               : "class";
        if (r.provisional || r.label_smoothed || r.label_switched) {
          f["label_class"] = r.label_class;
          f["label_dissimilarity"] = r.label_dissimilarity;
        }
      }
      fr.push_back(std::move(f));
    }
    j["frames"] = fr;
    j["sim_calls"] = calls;
    j["mean_sim_calls"] = mean_calls;
    // What the leader rule's exhaustive search would cost at most: every class's leader.
    j["exhaustive_sim_calls_per_frame"] = model->dict.class_count();
    j["provisional_classes"] = provisional_classes;
    j["provisional_frames"] = provisional_frames;
    j["label_transfer_factor"] = ropt.label_transfer_factor;
    j["transferred_label_frames"] = transferred_frames;
    j["label_switches"] = ropt.label_switches != nullptr;
    j["switched_label_frames"] = switched_frames;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s against %s: %u frames, %u classes, tau %g, depth %s\n", o.capture.c_str(),
              o.model.c_str(), n, model->dict.class_count(), ropt.tau,
              depth_shown == RecognitionOptions::kUnlimited ? "unlimited"
                                                            : std::to_string(depth_shown).c_str());
  std::printf(
      "mean SIM calls per frame %.2f (exhaustive: up to %u), %u provisional classes "
      "(%u frames, %u with a label transferred from the nearest class within %g tau)\n",
      mean_calls, model->dict.class_count(), provisional_classes, provisional_frames,
      transferred_frames, ropt.label_transfer_factor);
  if (ropt.label_switches)
    std::printf("label switches learned from %s: %u frames relabelled\n", o.labels.c_str(),
                switched_frames);
  std::printf("\nframes (first..last: class label):\n");
  // Runs of one recognised class and label, so long captures print compactly.
  for (std::uint32_t t = 0; t < n;) {
    std::uint32_t e = t;
    while (e + 1 < n && (*result)[e + 1].provisional == (*result)[t].provisional &&
           (*result)[e + 1].id == (*result)[t].id &&
           (*result)[e + 1].label_class == (*result)[t].label_class)
      ++e;
    const RecognizedFrame& r = (*result)[t];
    const std::string& label = label_of(r);
    if (r.provisional && !label.empty() && !r.label_smoothed)
      std::printf("  %5u..%5u: %-7s %s (from class %u, dissimilarity %.3f)\n", t, e,
                  r.name().c_str(), label.c_str(), r.label_class, r.label_dissimilarity);
    else
      std::printf("  %5u..%5u: %-7s %s\n", t, e, r.name().c_str(),
                  label.empty() ? "-" : label.c_str());
    t = e + 1;
  }
  return kExitOk;
}

CommandRegistration reg("recognize", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "recognize", "Per-frame classes and labels of a new capture against a dictionary");
  auto opts = std::make_shared<RecognizeOptions>();
  sub->add_option("model", opts->model,
                  "the dictionary: a .t3dv, or a .t3da learned on the fly (--tau, --labels)")
      ->required();
  sub->add_option("capture", opts->capture, "the new capture: a directory of frames or a .t3da")
      ->required();
  sub->add_option("--depth", opts->depth,
                  "rings of the Markov-graph cascade searched before the fallback (default 2; "
                  "\"unlimited\")");
  sub->add_option("--tau", opts->tau,
                  "match threshold on SIM, in (0, 1] (default: a .t3dv's own, else 0.1)")
      ->check(check::real(0.0, 1.0, true))
      ->each([opts](const std::string&) { opts->tau_given = true; });
  sub->add_option("--labels", opts->labels,
                  "labels.json of the model's training frames (class annotations)");
  sub->add_option("--label-transfer", opts->label_transfer,
                  "a provisional class takes the label of the nearest dictionary class within "
                  "FACTOR * tau (default 2; 0: no label)")
      ->check(check::real(0.0, 1000.0))
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            const double f = std::stod(v);  // a finite decimal: checked by check::real first
            return f == 0 || f >= 1 ? "" : "expected 0 or a factor in [1, 1000], got " + v;
          },
          "0|[1,1000]"));
  sub->add_flag("--no-label-switches", opts->no_label_switches,
                "with --labels: do not relabel the ends of runs by the label switches learned "
                "from the training labels (spec/dictionary.md §10)");
  sub->add_flag("--json", opts->json, "print JSON (frames: class, label, sim_calls; totals)");
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
