// bench_dictionary: learning a dictionary on 7,500 frames, single-threaded, with a synthetic
// oracle whose dissimilarity busy-waits ~20 us per call (a real SIM call's cost) and whose lower
// bound is a cheap partial sum (the analogue of a coarse-level-only SIM). Prints SIM calls and
// wall time of the pruned and the exhaustive leader rule (the exhaustive time is extrapolated
// from its call count, running it at 20 us would take minutes), then skims and recognition.
//
// Usage: bench_dictionary [frames=7500] [cost_us=20] [poses=12]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "t3dv/internal/recognition.h"
#include "t3dv/skim.h"
#include "test_dictionary_oracles.h"

using namespace t3dv;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int main(int argc, char** argv) {
  const std::uint32_t frames = argc > 1 ? std::uint32_t(std::atoi(argv[1])) : 7500;
  const double cost_us = argc > 2 ? std::atof(argv[2]) : 20.0;
  const std::uint32_t poses = argc > 3 ? std::uint32_t(std::atoi(argv[3])) : 12;
  const auto seq = testing::scripted_sequence(frames, 1, poses);
  testing::PoseOracle cheap(seq.poses);
  testing::PoseOracle costly(seq.poses, 2.0, 3, cost_us);

  // Calibrate the busy-wait.
  auto t0 = Clock::now();
  for (int i = 0; i < 2000; ++i) (void)costly.dissimilarity(FrameIndex(0), FrameIndex(1));
  const double per_call_us = seconds_since(t0) / 2000 * 1e6;

  DictionaryOptions opt;
  t0 = Clock::now();
  LearningReport rep;
  auto d = learn_dictionary(costly, opt, &rep);
  const double learn_s = seconds_since(t0);
  if (!d.ok()) {
    std::fprintf(stderr, "%s\n", d.status().to_string().c_str());
    return 1;
  }
  auto exhaustive = cluster_leader_rule_exhaustive(cheap, opt.clustering.tau);
  auto fast = cluster_leader_rule(cheap, opt.clustering);
  const bool same = exhaustive->frame_class == fast->frame_class;
  std::printf("frames %u, tau %.2f, SIM cost %.1f us/call (measured)\n", frames, opt.clustering.tau,
              per_call_us);
  std::printf(
      "learn (pruned leader rule + reclassification + Markov + cycles): %.2f s, %llu SIM "
      "calls (%llu lower-bound calls, %llu pruned) + %llu reclassification calls\n",
      learn_s, (unsigned long long)rep.clustering.sim_calls,
      (unsigned long long)rep.clustering.lower_bound_calls,
      (unsigned long long)rep.clustering.pruned,
      (unsigned long long)rep.reclassification.stats.sim_calls);
  std::printf(
      "exhaustive leader rule: %llu SIM calls (= %.1f s at this cost); partition identical: "
      "%s\n",
      (unsigned long long)exhaustive->stats.sim_calls,
      exhaustive->stats.sim_calls * per_call_us * 1e-6, same ? "yes" : "NO");
  std::printf(
      "classes %u (%u before reclassification), transitions %zu, cycle occurrences %zu, "
      "cycles %zu\n",
      d->class_count(), rep.classes_before_reclassification, d->graph.counts().size(),
      d->cycles.occurrences.size(), d->cycles.cycles.size());

  t0 = Clock::now();
  auto skims = compute_skims(*d, {}, {}, &costly);
  const double skim_s = seconds_since(t0);
  if (!skims.ok()) return 1;
  std::printf("skims: %.2f s (%llu error evaluations)\n", skim_s,
              (unsigned long long)skims->error_evaluations);
  for (const auto& lv : skims->levels)
    std::printf("  level %u: stored %zu, kept %zu, ratio %.2f\n", lv.level, lv.stored.size(),
                lv.timeline.size(), lv.ratio(frames));

  const auto test = testing::scripted_sequence(frames / 2, 2, poses);
  testing::PoseOracle test_oracle(test.poses);
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    if (l.provisional) return test_oracle.dissimilarity(f, l.frame);
    return cheap.against(test.poses[f.value()], l.frame);
  };
  for (std::uint32_t depth : {2u, RecognitionOptions::kUnlimited}) {
    RecognitionOptions ro;
    ro.depth = depth;
    auto r = recognize_sequence(*d, std::uint32_t(test.poses.size()), cmp, ro);
    if (!r.ok()) return 1;
    std::uint64_t calls = 0, prov = 0;
    for (const auto& x : *r) {
      calls += x.sim_calls;
      prov += x.provisional;
    }
    std::printf(
        "recognition of %zu new frames, depth %s: %.2f SIM calls/frame (%.1f%% of the %u "
        "classes), %llu provisional frames\n",
        test.poses.size(), depth == RecognitionOptions::kUnlimited ? "unlimited" : "2",
        double(calls) / test.poses.size(),
        100.0 * double(calls) / test.poses.size() / d->class_count(), d->class_count(),
        (unsigned long long)prov);
  }
  return same ? 0 : 1;
}
