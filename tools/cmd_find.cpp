// t3dv find MODEL (--label L | --like MESH) [--tau T] [--labels L] [--json]: queries on semantics
// or shape (paper §4.3): the frame ranges whose class carries a label, or the ranges of the
// class a given mesh falls in by the leader rule (spec/dictionary.md §9).
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "cli.h"
#include "model.h"
#include "t3dv/io.h"

namespace t3dv::cli {
namespace {

struct FindOptions {
  std::string model;
  std::string label;
  std::string like;
  double tau = 0.1;
  bool tau_given = false;
  std::string labels;
  bool json = false;
};

int run(const FindOptions& o, const CommonOptions& common) {
  ModelOptions mo;
  mo.tau = o.tau;
  mo.labels = o.labels;
  mo.fps = common.fps;
  mo.skims = false;
  auto model = load_model(o.model, mo);
  if (!model.ok()) return fail("find", model.status());
  const Dictionary& dict = model->dict;

  std::vector<FrameRange> ranges;
  std::optional<std::uint32_t> cls;
  double best = 1.0;  // the nearest leader's dissimilarity (--like)
  std::optional<std::uint32_t> nearest;
  std::uint64_t sim_calls = 0;
  if (!o.label.empty()) {
    std::set<std::string> known;
    for (const DictionaryClass& c : dict.classes) {
      if (!c.label.empty()) known.insert(c.label);
    }
    if (known.empty()) {
      return fail("find", invalid_argument(
                              o.model + ": the model has no labels" +
                              (model->stored ? std::string() : std::string(" (use --labels)"))));
    }
    if (!known.count(o.label)) {
      std::string list;
      for (const auto& l : known) list += (list.empty() ? "" : ", ") + l;
      return fail("find", invalid_argument("label \"" + o.label + "\" is not in " + o.model +
                                           " (its labels: " + list + ")"));
    }
    ranges = frames_with_label(dict, o.label);
  } else {
    auto mesh = read_mesh(o.like);
    if (!mesh.ok()) return fail("find", mesh.status());
    TopologyOptions topt;
    topt.levels = model->levels;
    auto graph = analyze_mesh(*mesh, topt);
    if (!graph.ok()) return fail("find", graph.status().with_context(o.like));
    std::map<std::uint32_t, std::uint32_t> class_of_leader;
    for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
      class_of_leader[dict.classes[c].leader.value()] = c;
    }
    const double tau = model->stored && !o.tau_given ? dict.tau : o.tau;
    Dictionary query_dict;  // class_of_shape reads tau from the dictionary
    const Dictionary* d = &dict;
    if (tau != dict.tau) {
      query_dict = dict;
      query_dict.tau = tau;
      d = &query_dict;
    }
    auto c = class_of_shape(
        *d,
        [&](FrameIndex leader) {
          const std::uint32_t k = class_of_leader.at(leader.value());
          const double v = reeb_dissimilarity(*graph, model->leader_graphs[k]);
          if (v < best || !nearest) {
            best = v;
            nearest = k;
          }
          return v;
        },
        &sim_calls);
    if (!c.ok()) return fail("find", c.status());
    if (c->has_value()) {
      cls = c->value().value();
      auto r = frames_of_class(dict, ClusterIndex(*cls));
      if (!r.ok()) return fail("find", r.status());
      ranges = std::move(r).value();
    }
  }
  std::uint64_t total = 0;
  for (const FrameRange& r : ranges) total += r.last.value() - r.first.value() + 1;

  if (o.json) {
    using nlohmann::json;
    json j;
    j["model"] = o.model;
    if (!o.label.empty()) {
      j["query"] = {{"label", o.label}};
    } else {
      j["query"] = {{"like", o.like}};
      j["class"] = cls ? json(*cls) : json(nullptr);
      j["label"] =
          cls && !dict.classes[*cls].label.empty() ? json(dict.classes[*cls].label) : json(nullptr);
      j["nearest_class"] = nearest ? json(*nearest) : json(nullptr);
      j["nearest_dissimilarity"] = nearest ? json(best) : json(nullptr);
      j["sim_calls"] = sim_calls;
    }
    json rs = json::array();
    for (const FrameRange& r : ranges)
      rs.push_back({{"first", r.first.value()}, {"last", r.last.value()}});
    j["ranges"] = rs;
    j["frames"] = total;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  if (!o.label.empty()) {
    std::printf("label \"%s\": %zu range(s), %llu frames\n", o.label.c_str(), ranges.size(),
                (unsigned long long)total);
  } else if (cls) {
    const std::string& l = dict.classes[*cls].label;
    std::printf(
        "%s falls in class %u (%s; SIM %.4f to its leader, frame %u): %zu range(s), "
        "%llu frames\n",
        o.like.c_str(), *cls, l.empty() ? "unlabelled" : l.c_str(),
        nearest && *nearest == *cls ? best : 0.0, dict.classes[*cls].leader.value(), ranges.size(),
        (unsigned long long)total);
  } else {
    std::printf("%s falls in no class of %s (nearest: class %u at SIM %.4f, tau %g)\n",
                o.like.c_str(), o.model.c_str(), nearest.value_or(0), best,
                model->stored && !o.tau_given ? dict.tau : o.tau);
  }
  for (const FrameRange& r : ranges) std::printf("  %u..%u\n", r.first.value(), r.last.value());
  return kExitOk;
}

CommandRegistration reg("find", [](CLI::App& root, const CommonOptions& common) {
  auto* sub =
      root.add_subcommand("find", "Frame ranges of a label, or of the class a given mesh falls in");
  auto opts = std::make_shared<FindOptions>();
  sub->add_option("model", opts->model,
                  "the dictionary: a .t3dv, or a .t3da learned on the fly (--tau, --labels)")
      ->required();
  auto* label = sub->add_option("--label", opts->label, "the frames whose class has this label");
  auto* like = sub->add_option("--like", opts->like, "the frames of the class this mesh falls in");
  label->excludes(like);
  sub->add_option("--tau", opts->tau,
                  "class threshold on SIM, in (0, 1] (default: a .t3dv's own, else 0.1)")
      ->check(check::real(0.0, 1.0, true))
      ->each([opts](const std::string&) { opts->tau_given = true; });
  sub->add_option("--labels", opts->labels,
                  "labels.json of the model's training frames (class annotations)");
  sub->add_flag("--json", opts->json, "print JSON (ranges of first/last frames)");
  sub->callback([label, like]() {
    if (label->count() == 0 && like->count() == 0)
      throw CLI::RequiredError("one of --label or --like");
  });
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
