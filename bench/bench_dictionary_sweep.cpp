// bench_dictionary_sweep: the acceptance figures of the topology dictionary (issue #4) on synth
// captures, with the real aMRG/SIM.
//   1. τ sweep (0.02 … 0.3) on the first training seed: classes (before/after isolated-pattern
//      reclassification), mean class size, purity against the synth labels, skim stored/kept
//      frames and ratios per level, the number of distinct classes per action label.
//   2. Recognition at the default τ, per seed pair TRAIN:TEST (default 1:2): train on TRAIN
//      (annotated with its labels), recognise TEST (another performance of the same script:
//      shuffled, retimed, re-noised): the exhaustive leader rule (every class compared in
//      creation order until the first match), the ceilings of labelling by shape (nearest
//      class leader, nearest training frame), then per recognizer variant frame label accuracy
//      (also without the frames of 0.4 s blend-ins, whose label is the new action while the
//      pose is still the previous one), mean SIM calls per frame at depths 0, 1, 2 and
//      unlimited, and self-recognition of TRAIN (agreement with its own classes).
// Analyses are cached under the build tree (T3DV_BENCH_CACHE), so reruns take seconds; the cache
// is keyed by seed, frames, triangles and script only, so pass --fresh after changing the
// analysis (μ, aMRG). SIM itself is never cached across runs.
//
// Usage: bench_dictionary_sweep [--frames N] [--triangles T] [--tau T] [--cache DIR] [--fresh]
//                               [--script FILE] [--pairs 1:2,2:3,3:1] [--no-sweep]
//                               [--no-ceilings] [--quick]
// --quick: only the default recognizer with and without the learned label switches.
// The synth labels are read only to score; the dictionary sees shapes alone.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "t3dv/dictionary.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/recognition.h"
#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"
#include "t3dv/skim.h"

namespace {

using namespace t3dv;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Sample {
  AnalysisFile analysis;
  std::vector<std::string> labels;
  std::vector<bool> blend;  ///< frames in a blend-in (diagnostic, see blend_frames)
};

struct Args;
std::vector<bool> blend_frames(const SynthCapture& cap, double blend_s);

Result<Sample> sample(std::uint64_t seed, const Args& args, const std::filesystem::path& cache,
                      bool fresh);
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

struct Pair {
  std::uint64_t train = 1, test = 2;
};

struct Args {
  std::uint32_t frames = 750, triangles = 8000;
  double tau = 0.1;
  std::filesystem::path cache = T3DV_BENCH_CACHE;
  bool fresh = false, sweep = true, ceilings = true, quick = false, diagnose = false;
  std::string script;
  std::vector<Pair> pairs{{1, 2}};
};

/// Frames of `cap` inside the blend-in of an action (the first `blend` seconds of every segment
/// but the first): their label is the new action while the pose is still mostly the previous
/// one. Diagnostic only (the script's per-line blend= is not visible here; 0.4 s is the
/// default).
std::vector<bool> blend_frames(const SynthCapture& cap, double blend_s) {
  std::vector<bool> b(cap.frame_count(), false);
  const auto blend = std::uint32_t(std::lround(blend_s * cap.fps()));
  const auto& segs = cap.segments();
  for (std::size_t i = 1; i < segs.size(); ++i)
    for (std::uint32_t t = segs[i].first; t < std::min(segs[i].first + blend, segs[i].last + 1);
         ++t)
      b[t] = true;
  return b;
}

/// d(test frame, train frame) and d(test, test), memoised.
class CrossOracle {
 public:
  CrossOracle(const AnalysisFile& train, const AnalysisFile& test)
      : train_(train),
        test_(test),
        nt_(std::uint32_t(train.frames.size())),
        ns_(std::uint32_t(test.frames.size())),
        cross_(std::size_t(ns_) * nt_, -1.0f),
        own_(std::size_t(ns_) * ns_, -1.0f) {}
  double cross(std::uint32_t s, std::uint32_t t) const {
    float& m = cross_[std::size_t(s) * nt_ + t];
    if (m < 0) m = float(reeb_dissimilarity(test_.frames[s].graph, train_.frames[t].graph));
    return m;
  }
  double own(std::uint32_t a, std::uint32_t b) const {
    if (a == b) return 0.0;
    float& m = own_[std::size_t(a) * ns_ + b];
    if (m < 0) {
      m = float(reeb_dissimilarity(test_.frames[a].graph, test_.frames[b].graph));
      own_[std::size_t(b) * ns_ + a] = m;
    }
    return m;
  }

 private:
  const AnalysisFile &train_, &test_;
  std::uint32_t nt_, ns_;
  mutable std::vector<float> cross_, own_;
};

struct Variant {
  const char* name;
  std::function<void(RecognitionOptions&)> set;
};

/// The variants of the recognizer compared (each at depth 0, 1, 2 and unlimited, and on the
/// training sequence itself). `switches` is the training capture's label-switch model (on by
/// default, as in `t3dv recognize` with --labels); `quick`: only with and without it.
std::vector<Variant> variants(const LabelSwitchModel* switches, const LabelSwitchModel* seen_only,
                              bool quick) {
  auto on = [switches](std::function<void(RecognitionOptions&)> f) {
    return [switches, f](RecognitionOptions& o) {
      o.label_switches = switches;
      f(o);
    };
  };
  std::vector<Variant> v = {
      {"defaults (label switches)", on([](RecognitionOptions&) {})},
      {"no label switches", [](RecognitionOptions& o) { o.label_switches = nullptr; }},
      {"switches of seen transitions",
       [seen_only](RecognitionOptions& o) { o.label_switches = seen_only; }},
  };
  if (quick) return v;
  std::vector<Variant> more = {
      {"no label transfer", on([](RecognitionOptions& o) { o.label_transfer_factor = 0; })},
      {"transfer 1.5 tau", on([](RecognitionOptions& o) { o.label_transfer_factor = 1.5; })},
      {"transfer 3 tau", on([](RecognitionOptions& o) { o.label_transfer_factor = 3; })},
      {"recognise at 0.7 tau", on([](RecognitionOptions& o) { o.tau *= 0.7; })},
      {"recognise at 1.5 tau", on([](RecognitionOptions& o) { o.tau *= 1.5; })},
      {"no label smoothing", on([](RecognitionOptions& o) { o.smooth_labels = false; })},
      {"no transfer, no smoothing", on([](RecognitionOptions& o) {
         o.label_transfer_factor = 0;
         o.smooth_labels = false;
       })},
      {"dictionary classes first", on([](RecognitionOptions& o) { o.dictionary_first = true; })},
      {"no isolated-pattern pass", on([](RecognitionOptions& o) { o.isolated.enabled = false; })},
  };
  v.insert(v.end(), more.begin(), more.end());
  return v;
}

struct Score {
  double accuracy = 0, accuracy_no_blend = 0, calls = 0;
  std::uint32_t provisional_classes = 0, provisional_frames = 0;
};

Score score(const Dictionary& dict, const std::vector<RecognizedFrame>& r,
            const std::vector<std::string>& truth, const std::vector<bool>& blend) {
  Score s;
  std::vector<std::string> label(r.size());
  for (std::uint32_t t = 0; t < r.size(); ++t)
    if (r[t].label_class != kNoLabelClass) label[t] = dict.classes[r[t].label_class].label;
  std::uint32_t ok = 0, ok_nb = 0, nb = 0;
  std::uint64_t c = 0;
  for (std::uint32_t t = 0; t < r.size(); ++t) {
    c += r[t].sim_calls;
    const bool right = !label[t].empty() && label[t] == truth[t];
    ok += right;
    if (!blend[t]) {
      ++nb;
      ok_nb += right;
    }
    if (r[t].provisional) {
      ++s.provisional_frames;
      s.provisional_classes = std::max(s.provisional_classes, r[t].id + 1);
    }
  }
  s.accuracy = double(ok) / double(r.size());
  s.accuracy_no_blend = nb ? double(ok_nb) / nb : 0;
  s.calls = double(c) / double(r.size());
  return s;
}

Result<Sample> sample(std::uint64_t seed, const Args& args, const std::filesystem::path& cache,
                      bool fresh) {
  const std::uint32_t frames = args.frames, triangles = args.triangles;
  SynthOptions o;
  o.seed = seed;
  o.frames = frames;
  o.triangles = triangles;
  o.script_path = args.script;
  T3DV_ASSIGN_OR_RETURN(SynthCapture cap, SynthCapture::create(o));
  Sample s;
  for (std::uint32_t f = 0; f < frames; ++f) s.labels.push_back(cap.label(FrameIndex(f)));
  s.blend = blend_frames(cap, 0.4);
  std::string key = "synth_s" + std::to_string(seed) + "_f" + std::to_string(frames) + "_t" +
                    std::to_string(triangles);
  if (!args.script.empty()) {
    std::ifstream in(args.script, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    key += "_script" + std::to_string(std::hash<std::string>{}(text) % 1000000007u);
  }
  const auto path = cache / (key + ".t3da");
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

/// What every stage of the recognition benchmark reads: the two samples, the dictionary learned
/// on the first and the memoised dissimilarities within and between them.
struct RecognitionRun {
  const Args& a;
  const Sample& train;
  const Sample& test;
  const CachedOracle& oracle;  ///< within the training sample
  const Dictionary& dict;
  const CrossOracle& x;  ///< test frames against training frames, and against each other
  std::uint32_t n = 0;   ///< frames per sample
  std::uint32_t k = 0;   ///< dictionary classes

  /// "accuracy (no-blend accuracy)" of `ok` right frames of n and `okb` of the `nb` outside
  /// blend-ins.
  std::string frac(std::uint32_t ok, std::uint32_t okb, std::uint32_t nb) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f (no-blend %.3f)", double(ok) / n,
                  nb ? double(okb) / nb : 0.0);
    return std::string(buf);
  }
};

/// Exhaustive reference: the leader rule's scan in creation order, first match wins.
void print_exhaustive_leader_rule(const RecognitionRun& run) {
  const std::uint32_t n = run.n;
  std::uint64_t calls = 0;
  std::uint32_t ok = 0, okb = 0, nb = 0, none = 0;
  for (std::uint32_t t = 0; t < n; ++t) {
    std::uint64_t sc = 0;
    auto c = class_of_shape(
        run.dict, [&](FrameIndex leader) { return run.x.cross(t, leader.value()); }, &sc);
    calls += sc;
    bool right = false;
    if (c.ok() && c->has_value())
      right = run.dict.classes[c->value().value()].label == run.test.labels[t];
    else
      ++none;
    ok += right;
    if (!run.test.blend[t]) ++nb, okb += right;
  }
  std::printf(
      "exhaustive leader rule: accuracy %s, %.1f SIM calls/frame (of %u classes), %u frames "
      "match no class\n",
      run.frac(ok, okb, nb).c_str(), double(calls) / n, run.k, none);
}

/// Ceilings of labelling by shape: the nearest class leader (no threshold, k calls/frame) and
/// the nearest training frame (1-NN, n calls/frame).
void print_ceilings(const RecognitionRun& run) {
  const std::uint32_t n = run.n;
  const Dictionary& dict = run.dict;
  std::uint32_t ok_leader = 0, okb_leader = 0, ok_nn = 0, okb_nn = 0, nb = 0;
  std::uint32_t within2 = 0;
  for (std::uint32_t t = 0; t < n; ++t) {
    double best = 2;
    std::uint32_t arg = 0;
    for (std::uint32_t c = 0; c < run.k; ++c) {
      const double d = run.x.cross(t, dict.classes[c].leader.value());
      if (d < best) best = d, arg = c;
    }
    within2 += best < 2 * run.a.tau;
    const bool rl = dict.classes[arg].label == run.test.labels[t];
    best = 2;
    std::uint32_t nn = 0;
    for (std::uint32_t f = 0; f < n; ++f) {
      const double d = run.x.cross(t, f);
      if (d < best) best = d, nn = f;
    }
    const bool rn = run.train.labels[nn] == run.test.labels[t];
    ok_leader += rl;
    ok_nn += rn;
    if (!run.test.blend[t]) ++nb, okb_leader += rl, okb_nn += rn;
  }
  std::printf("ceiling, nearest class leader: accuracy %s (%u frames within 2 tau)\n",
              run.frac(ok_leader, okb_leader, nb).c_str(), within2);
  std::printf("ceiling, nearest training frame (1-NN): accuracy %s\n",
              run.frac(ok_nn, okb_nn, nb).c_str());
}

void print_label_switches(const LabelSwitchModel& switches) {
  std::uint32_t relabelled = 0;
  std::uint32_t with = 0, classes = 0;
  for (const LabelSwitch& sw : switches.switches) relabelled += sw.frames, with += sw.frames > 0;
  for (std::uint32_t f : switches.class_frames) classes += f > 0;
  std::printf(
      "label switches learned: %u of %zu transitions switch (%u trailing frames in all), %u "
      "classes switch before another label\n",
      with, switches.switches.size(), relabelled, classes);
}

/// --diagnose: the training frames the class labels plus switches label wrongly (the timeline
/// as learned). Returns false when recognition fails.
bool print_training_mislabels(const RecognitionRun& run, const LabelSwitchModel& switches) {
  const std::uint32_t n = run.n;
  const Dictionary& dict = run.dict;
  std::vector<RecognizedFrame> tl(n);
  for (std::uint32_t t = 0; t < n; ++t) tl[t].id = tl[t].label_class = dict.frame_class[t].value();
  RecognitionOptions ro;
  ro.label_switches = &switches;
  auto same_cmp = [&](FrameIndex f, const ClassLeader& l) {
    return run.oracle.dissimilarity(f, l.frame);
  };
  auto rs = recognize_sequence(dict, n, same_cmp, ro);
  if (!rs.ok()) return false;
  for (std::uint32_t t = 0; t < n; ++t) {
    const auto& f = (*rs)[t];
    const std::string l = f.label_class == kNoLabelClass ? "-" : dict.classes[f.label_class].label;
    if (l == run.train.labels[t]) continue;
    std::uint32_t first = t, last = t;  // the frame's run of its class
    while (first > 0 && dict.frame_class[first - 1] == dict.frame_class[t]) --first;
    while (last + 1 < n && dict.frame_class[last + 1] == dict.frame_class[t]) ++last;
    std::printf("  train frame %u: class %u (own %u, run %u..%u, size %u) label %s, truth %s%s\n",
                t, f.id, dict.frame_class[t].value(), first, last, dict.classes[f.id].size,
                l.c_str(), run.train.labels[t].c_str(), run.train.blend[t] ? " (blend)" : "");
  }
  return true;
}

/// One variant's rows: recognising the test sample at depth 0, 1, 2 and unlimited, the depth-2
/// row followed by self-recognition of the training sample and why it misses. Returns false
/// when recognition fails.
bool print_variant(const RecognitionRun& run, const Variant& v) {
  const std::uint32_t n = run.n;
  const Dictionary& dict = run.dict;
  auto cross = [&](FrameIndex f, const ClassLeader& l) {
    return l.provisional ? run.x.own(f.value(), l.frame.value())
                         : run.x.cross(f.value(), l.frame.value());
  };
  auto self = [&](FrameIndex f, const ClassLeader& l) {
    return run.oracle.dissimilarity(f, l.frame);
  };
  RecognitionOptions base;
  base.tau = run.a.tau;
  v.set(base);
  // Self-recognition (depth 2).
  auto rs = recognize_sequence(dict, n, self, base);
  if (!rs.ok()) return false;
  std::uint32_t same = 0;
  for (std::uint32_t t = 0; t < n; ++t)
    same += !(*rs)[t].provisional && (*rs)[t].id == dict.frame_class[t].value();
  const Score ss = score(dict, *rs, run.train.labels, run.train.blend);
  // Why self-recognition misses: a class created earlier than the training class (the
  // training frame was moved by the isolated-pattern pass, or the recognizer's own pass
  // moved it), a later one (the cascade met it first and the earlier one was not
  // compared), or a provisional class.
  std::uint32_t earlier = 0, later = 0, later_matching = 0, prov = 0;
  for (std::uint32_t t = 0; t < n; ++t) {
    const auto& f = (*rs)[t];
    const std::uint32_t j = dict.frame_class[t].value();
    if (f.provisional) {
      ++prov;
    } else if (f.id < j) {
      ++earlier;
    } else if (f.id > j) {
      ++later;
      later_matching += run.oracle.dissimilarity(FrameIndex(t), dict.classes[j].leader) < run.a.tau;
    }
  }
  for (std::uint32_t depth : {0u, 1u, 2u, RecognitionOptions::kUnlimited}) {
    RecognitionOptions ro = base;
    ro.depth = depth;
    auto r = recognize_sequence(dict, n, cross, ro);
    if (!r.ok()) return false;
    const Score s = score(dict, *r, run.test.labels, run.test.blend);
    std::printf(
        "%-28s %-9s %8.3f %9.3f %10.2f %6.1f%% %6u", v.name,
        depth == RecognitionOptions::kUnlimited ? "unlimited" : std::to_string(depth).c_str(),
        s.accuracy, s.accuracy_no_blend, s.calls, 100.0 * s.calls / run.k, s.provisional_classes);
    if (depth == 2)
      std::printf(
          " | %.4f, %.3f, %.2f calls/frame (misses: %u earlier class, %u later (%u matching "
          "their own), %u provisional)",
          double(same) / n, ss.accuracy, ss.calls, earlier, later, later_matching, prov);
    std::printf("\n");
  }
  return true;
}

/// Learns a dictionary on the pair's training seed and recognises its test seed with it: the
/// exhaustive reference, the ceilings, the label switches learned, then every variant.
int recognition(const Args& a, const Pair& p) {
  auto train = sample(p.train, a, a.cache, a.fresh);
  auto test = sample(p.test, a, a.cache, a.fresh);
  if (!train.ok() || !test.ok()) {
    std::fprintf(stderr, "bench_dictionary_sweep: %s\n",
                 (train.ok() ? test.status() : train.status()).to_string().c_str());
    return 1;
  }
  const std::uint32_t n = a.frames;
  CachedOracle oracle(train->analysis);
  DictionaryOptions o;
  o.clustering.tau = a.tau;
  o.fps = train->analysis.fps;
  auto dict = learn_dictionary(oracle, o);
  if (!dict.ok() || !annotate_classes(*dict, train->labels).ok()) return 1;
  const std::uint32_t k = dict->class_count();
  CrossOracle x(train->analysis, test->analysis);
  const RecognitionRun run{a, *train, *test, oracle, *dict, x, n, k};
  std::uint32_t blend_count = 0;
  for (bool b : test->blend) blend_count += b;
  std::printf(
      "\n== recognition: train seed %llu (%u classes at tau %g, purity %.3f), recognise seed "
      "%llu (%u of %u frames in 0.4 s blend-ins) ==\n",
      (unsigned long long)p.train, k, a.tau, purity(*dict, train->labels),
      (unsigned long long)p.test, blend_count, n);
  print_exhaustive_leader_rule(run);
  if (a.ceilings) print_ceilings(run);
  auto switches = learn_label_switches(*dict, train->labels);
  if (!switches.ok()) return 1;
  print_label_switches(*switches);
  std::printf("%-28s %-9s %8s %9s %10s %7s %6s | %s\n", "variant", "depth", "accuracy", "no-blend",
              "calls/frm", "% of k", "prov", "self: own class, label acc");
  if (a.diagnose && !print_training_mislabels(run, *switches)) return 1;
  LabelSwitchModel seen_only = *switches;  // without the per-class lengths
  std::fill(seen_only.class_frames.begin(), seen_only.class_frames.end(), 0u);
  for (const Variant& v : variants(&*switches, &seen_only, a.quick))
    if (!print_variant(run, v)) return 1;
  return 0;
}

int sweep(const Args& a) {
  auto train = sample(a.pairs.front().train, a, a.cache, a.fresh);
  if (!train.ok()) {
    std::fprintf(stderr, "bench_dictionary_sweep: %s\n", train.status().to_string().c_str());
    return 1;
  }
  const std::uint32_t n = a.frames;
  CachedOracle oracle(train->analysis);
  std::printf("\n== tau sweep: synth seed %llu, %u frames, %u triangles ==\n",
              (unsigned long long)a.pairs.front().train, n, a.triangles);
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
  return 0;
}

bool parse_pairs(const std::string& s, std::vector<Pair>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t e = s.find(',', i);
    if (e == std::string::npos) e = s.size();
    const std::string item = s.substr(i, e - i);
    const auto colon = item.find(':');
    if (colon == std::string::npos) return false;
    Pair p;
    p.train = std::strtoull(item.substr(0, colon).c_str(), nullptr, 10);
    p.test = std::strtoull(item.substr(colon + 1).c_str(), nullptr, 10);
    if (p.train == 0 || p.test == 0) return false;
    out.push_back(p);
    i = e + 1;
  }
  return !out.empty();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--fresh") {
      a.fresh = true;
    } else if (k == "--no-sweep") {
      a.sweep = false;
    } else if (k == "--no-ceilings") {
      a.ceilings = false;
    } else if (k == "--diagnose") {
      a.diagnose = true;
    } else if (k == "--quick") {
      a.quick = true;
    } else if (k == "--frames" && has_value) {
      a.frames = std::uint32_t(std::atoi(argv[++i]));
    } else if (k == "--triangles" && has_value) {
      a.triangles = std::uint32_t(std::atoi(argv[++i]));
    } else if (k == "--tau" && has_value) {
      a.tau = std::atof(argv[++i]);
    } else if (k == "--cache" && has_value) {
      a.cache = argv[++i];
    } else if (k == "--script" && has_value) {
      a.script = argv[++i];
    } else if (k == "--pairs" && has_value && parse_pairs(argv[i + 1], a.pairs)) {
      ++i;
    } else {
      std::fprintf(stderr,
                   "usage: bench_dictionary_sweep [--frames N] [--triangles T] [--tau T] "
                   "[--cache DIR] [--fresh] [--script FILE] [--pairs TRAIN:TEST,...] "
                   "[--no-sweep] [--no-ceilings] [--quick]\n");
      return 2;
    }
  }
  if (a.sweep && sweep(a) != 0) return 1;
  for (const Pair& p : a.pairs)
    if (recognition(a, p) != 0) return 1;
  return 0;
}
