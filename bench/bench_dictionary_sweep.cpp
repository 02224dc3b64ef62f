// bench_dictionary_sweep: the acceptance figures of the topology dictionary (issue #4) on synth
// captures, with the real aMRG/SIM.
//   1. τ sweep (0.02 … 0.3) on seed 1: classes (before/after isolated-pattern reclassification),
//      mean class size, purity against the synth labels, skim stored/kept frames and ratios per
//      level, the number of distinct classes per action label.
//   2. Recognition at the default τ: train on seed 1 (annotated with its labels), recognise
//      seed 2 (another performance of the same script: shuffled, retimed, re-noised): frame
//      label accuracy and mean SIM calls per frame at depth 2 and unlimited, beside the
//      exhaustive leader rule (every class compared in creation order until the first match);
//      and self-recognition of seed 1 (agreement with its own classes).
// Analyses are cached under the build tree (T3DV_BENCH_CACHE), so reruns take seconds; the cache
// is keyed by seed, frames and triangles only, so pass --fresh after changing the analysis (μ,
// aMRG). SIM itself is never cached across runs.
//
// Usage: bench_dictionary_sweep [--frames N] [--triangles T] [--tau T] [--cache DIR] [--fresh]
// The synth labels are read only to score; the dictionary sees shapes alone.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "t3dv/analysis_file.h"
#include "t3dv/dictionary.h"
#include "t3dv/recognition.h"
#include "t3dv/skim.h"
#include "t3dv/synth.h"
#include "t3dv/topology.h"

namespace {

using namespace t3dv;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Sample {
  AnalysisFile analysis;
  std::vector<std::string> labels;
};

Result<Sample> sample(std::uint64_t seed, std::uint32_t frames, std::uint32_t triangles,
                      const std::filesystem::path& cache, bool fresh) {
  SynthOptions o;
  o.seed = seed;
  o.frames = frames;
  o.triangles = triangles;
  T3DV_ASSIGN_OR_RETURN(SynthCapture cap, SynthCapture::create(o));
  Sample s;
  for (std::uint32_t f = 0; f < frames; ++f) s.labels.push_back(cap.label(FrameIndex(f)));
  const auto path = cache / ("synth_s" + std::to_string(seed) + "_f" + std::to_string(frames) +
                             "_t" + std::to_string(triangles) + ".t3da");
  if (!fresh && std::filesystem::exists(path)) {
    auto a = read_analysis(path.string());
    if (a.ok() && a->frames.size() == frames) {
      s.analysis = std::move(a).value();
      return s;
    }
  }
  std::printf("analysing synth seed %llu (%u frames, %u triangles) into %s ...\n",
              (unsigned long long)seed, frames, triangles, path.c_str());
  std::fflush(stdout);
  const double t0 = now_s();
  s.analysis.fps = cap.fps();
  s.analysis.frames.resize(frames);
  std::vector<Status> errors(frames);
  tbb::parallel_for(std::uint32_t(0), frames, [&](std::uint32_t f) {
    auto frame = cap.frame(FrameIndex(f));
    if (!frame.ok()) {
      errors[f] = frame.status();
      return;
    }
    auto g = analyze_mesh(frame->mesh);
    if (!g.ok()) {
      errors[f] = g.status();
      return;
    }
    s.analysis.frames[f].name = cap.frame_file_name(FrameIndex(f));
    s.analysis.frames[f].graph = std::move(g).value();
  });
  for (const Status& e : errors) T3DV_RETURN_IF_ERROR(e);
  std::filesystem::create_directories(cache);
  T3DV_RETURN_IF_ERROR(write_analysis(s.analysis, path.string()));
  std::printf("  %.1f s\n", now_s() - t0);
  return s;
}

/// SIM over one analysis, memoised (the sweep asks the same pairs at every τ).
class CachedOracle : public ShapeOracle {
 public:
  explicit CachedOracle(const AnalysisFile& a)
      : a_(a), n_(std::uint32_t(a.frames.size())), memo_(std::size_t(n_) * n_, -1.0f) {}
  std::uint32_t frame_count() const override { return n_; }
  double dissimilarity(FrameIndex x, FrameIndex y) const override {
    if (x == y) return 0.0;
    float& m = memo_[std::size_t(x.value()) * n_ + y.value()];
    if (m < 0) {
      m = float(reeb_dissimilarity(a_.frames[x.value()].graph, a_.frames[y.value()].graph));
      memo_[std::size_t(y.value()) * n_ + x.value()] = m;
    }
    return m;
  }

 private:
  const AnalysisFile& a_;
  std::uint32_t n_;
  mutable std::vector<float> memo_;
};

double purity(const Dictionary& d, const std::vector<std::string>& labels) {
  std::vector<std::map<std::string, std::uint32_t>> votes(d.class_count());
  for (std::uint32_t t = 0; t < d.frame_count(); ++t) ++votes[d.frame_class[t].value()][labels[t]];
  std::uint64_t majority = 0;
  for (const auto& v : votes) {
    std::uint32_t best = 0;
    for (const auto& [l, n] : v) best = std::max(best, n);
    majority += best;
  }
  return double(majority) / double(d.frame_count());
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t frames = 750, triangles = 8000;
  double tau_default = 0.1;
  std::filesystem::path cache = T3DV_BENCH_CACHE;
  bool fresh = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--fresh") {
      fresh = true;
    } else if (k == "--frames" && has_value) {
      frames = std::uint32_t(std::atoi(argv[++i]));
    } else if (k == "--triangles" && has_value) {
      triangles = std::uint32_t(std::atoi(argv[++i]));
    } else if (k == "--tau" && has_value) {
      tau_default = std::atof(argv[++i]);
    } else if (k == "--cache" && has_value) {
      cache = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_dictionary_sweep [--frames N] [--triangles T] [--tau T] "
                   "[--cache DIR] [--fresh]\n");
      return 2;
    }
  }
  auto train = sample(1, frames, triangles, cache, fresh);
  auto test = sample(2, frames, triangles, cache, fresh);
  if (!train.ok() || !test.ok()) {
    std::fprintf(stderr, "bench_dictionary_sweep: %s\n",
                 (train.ok() ? test.status() : train.status()).to_string().c_str());
    return 1;
  }
  const std::uint32_t n = frames;
  CachedOracle oracle(train->analysis);

  // 1. τ sweep.
  std::printf("\n== tau sweep: synth seed 1, %u frames, %u triangles ==\n", n, triangles);
  std::printf("%6s %8s %8s %9s %7s %9s  %-26s %-26s %-26s  %s\n", "tau", "classes", "(before)",
              "mean size", "purity", "label acc", "L1 stored (ratio)", "L2 kept (ratio)",
              "L3 kept (ratio)", "classes per action");
  for (double tau : {0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.3}) {
    DictionaryOptions o;
    o.clustering.tau = tau;
    o.fps = train->analysis.fps;
    LearningReport rep;
    auto d = learn_dictionary(oracle, o, &rep);
    if (!d.ok()) {
      std::fprintf(stderr, "tau %g: %s\n", tau, d.status().to_string().c_str());
      return 1;
    }
    if (!annotate_classes(*d, train->labels).ok()) return 1;
    const auto per_frame = class_labels_per_frame(*d);
    std::uint32_t correct = 0;
    for (std::uint32_t t = 0; t < n; ++t) correct += per_frame[t] == train->labels[t];
    auto sk = compute_skims(*d, {}, {}, &oracle);
    if (!sk.ok()) return 1;
    // Distinct classes per action label (a revisited action reusing its classes keeps this low).
    std::map<std::string, std::set<std::uint32_t>> per_action;
    for (std::uint32_t t = 0; t < n; ++t)
      per_action[train->labels[t]].insert(d->frame_class[t].value());
    std::string actions;
    for (const auto& [l, cs] : per_action) actions += l + ":" + std::to_string(cs.size()) + " ";
    char l1[64], l2[64], l3[64];
    const auto& lv = sk->levels;
    std::snprintf(l1, sizeof l1, "%zu (%.2f:1)", lv[1].stored.size(),
                  double(n) / double(lv[1].stored.size()));
    std::snprintf(l2, sizeof l2, "%zu (%.2f:1)", lv[2].timeline.size(), lv[2].ratio(n));
    std::snprintf(l3, sizeof l3, "%zu (%.2f:1)", lv[3].timeline.size(), lv[3].ratio(n));
    std::printf("%6.3f %8u %8u %9.1f %7.3f %9.3f  %-26s %-26s %-26s  %s\n", tau, d->class_count(),
                rep.classes_before_reclassification, double(n) / double(d->class_count()),
                purity(*d, train->labels), double(correct) / n, l1, l2, l3, actions.c_str());
  }

  // 2. Recognition at the default τ.
  DictionaryOptions o;
  o.clustering.tau = tau_default;
  o.fps = train->analysis.fps;
  auto dict = learn_dictionary(oracle, o);
  if (!dict.ok() || !annotate_classes(*dict, train->labels).ok()) return 1;
  const auto& tg = train->analysis.frames;
  const auto& sg = test->analysis.frames;
  std::printf("\n== recognition: train seed 1 (%u classes at tau %g), recognise seed 2 ==\n",
              dict->class_count(), tau_default);
  auto score = [&](const std::vector<RecognizedFrame>& r, const std::vector<std::string>& truth,
                   double* calls) {
    std::uint32_t ok = 0;
    std::uint64_t c = 0;
    for (std::uint32_t t = 0; t < r.size(); ++t) {
      c += r[t].sim_calls;
      if (!r[t].provisional && dict->classes[r[t].id].label == truth[t]) ++ok;
    }
    *calls = double(c) / double(r.size());
    return double(ok) / double(r.size());
  };
  // Exhaustive reference: the leader rule's scan in creation order, first match wins.
  {
    std::uint64_t calls = 0;
    std::uint32_t ok = 0, none = 0;
    for (std::uint32_t t = 0; t < n; ++t) {
      std::uint64_t sc = 0;
      auto c = class_of_shape(
          *dict,
          [&](FrameIndex leader) {
            return reeb_dissimilarity(sg[t].graph, tg[leader.value()].graph);
          },
          &sc);
      calls += sc;
      if (c.ok() && c->has_value()) {
        ok += dict->classes[c->value().value()].label == test->labels[t];
      } else {
        ++none;
      }
    }
    std::printf(
        "exhaustive leader rule: accuracy %.3f, %.1f SIM calls/frame (of %u classes), "
        "%u frames match no class\n",
        double(ok) / n, double(calls) / n, dict->class_count(), none);
  }
  auto cross = [&](FrameIndex f, const ClassLeader& l) {
    return reeb_dissimilarity(
        sg[f.value()].graph, l.provisional ? sg[l.frame.value()].graph : tg[l.frame.value()].graph);
  };
  for (std::uint32_t depth : {0u, 1u, 2u, 3u, RecognitionOptions::kUnlimited}) {
    RecognitionOptions ro;
    ro.tau = tau_default;
    ro.depth = depth;
    auto r = recognize_sequence(*dict, n, cross, ro);
    if (!r.ok()) return 1;
    double calls = 0;
    const double acc = score(*r, test->labels, &calls);
    std::uint32_t prov = 0;
    for (const auto& f : *r) prov = std::max(prov, f.provisional ? f.id + 1 : 0u);
    std::printf(
        "depth %-9s: accuracy %.3f, %.2f SIM calls/frame (%.1f %% of %u classes), %u "
        "provisional classes\n",
        depth == RecognitionOptions::kUnlimited ? "unlimited" : std::to_string(depth).c_str(), acc,
        calls, 100.0 * calls / dict->class_count(), dict->class_count(), prov);
  }
  // Self-recognition: seed 1 against its own dictionary.
  {
    auto self = [&](FrameIndex f, const ClassLeader& l) {
      return oracle.dissimilarity(f, l.frame);
    };
    RecognitionOptions ro;
    ro.tau = tau_default;
    auto r = recognize_sequence(*dict, n, self, ro);
    if (!r.ok()) return 1;
    std::uint32_t same = 0;
    std::uint64_t calls = 0;
    for (std::uint32_t t = 0; t < n; ++t) {
      same += !(*r)[t].provisional && (*r)[t].id == dict->frame_class[t].value();
      calls += (*r)[t].sim_calls;
    }
    double c2 = 0;
    const double acc = score(*r, train->labels, &c2);
    std::printf(
        "self-recognition (seed 1): %.3f of frames get their own class, label accuracy "
        "%.3f, %.2f SIM calls/frame\n",
        double(same) / n, acc, double(calls) / n);
  }
  return 0;
}
