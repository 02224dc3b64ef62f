// Reclassification of isolated patterns (§5.1; spec/dictionary.md "Isolated patterns").
#include <vector>

#include "oracle_check.h"
#include "runs.h"
#include "t3dv/dictionary.h"

namespace t3dv {

Result<ReclassificationReport> reclassify_isolated(const ShapeOracle& oracle, double tau,
                                                   const IsolatedPatternOptions& options,
                                                   Clustering& clustering) {
  ReclassificationReport rep;
  if (!detail::valid_tau(tau)) return detail::bad_tau(tau);
  if (!(options.tau_factor >= 1.0) || !std::isfinite(options.tau_factor))
    return invalid_argument("isolated-pattern tau_factor must be a finite number >= 1");
  if (options.min_flank < 1) return invalid_argument("isolated-pattern min_flank must be >= 1");
  const std::uint32_t n = oracle.frame_count();
  if (clustering.frame_class.size() != n)
    return invalid_argument("clustering has " + std::to_string(clustering.frame_class.size()) +
                            " frames, the oracle " + std::to_string(n));
  if (!options.enabled || options.max_run == 0) return rep;
  const std::uint32_t k_count = clustering.class_count();
  std::vector<std::uint32_t> size(k_count, 0);
  for (ClusterIndex c : clustering.frame_class) {
    if (c.value() >= k_count) return invalid_argument("clustering names an unknown class");
    ++size[c.value()];
  }
  const auto runs = detail::class_runs(clustering.frame_class);
  const double relaxed = options.tau_factor * tau;
  // Phase 1: runs that match the pattern and the relaxed threshold.
  std::vector<std::uint32_t> candidates;  // run indices
  std::vector<std::uint32_t> candidate_frames(k_count, 0);
  for (std::uint32_t k = 1; k + 1 < runs.size(); ++k) {
    const auto& left = runs[k - 1];
    const auto& mid = runs[k];
    const auto& right = runs[k + 1];
    const std::uint32_t len = mid.last - mid.first + 1;
    if (left.cls != right.cls || len > options.max_run) continue;
    if (left.last - left.first + 1 < options.min_flank) continue;
    if (right.last - right.first + 1 < options.min_flank) continue;
    const FrameIndex target = clustering.leaders[left.cls.value()];
    bool all = true;
    for (std::uint32_t t = mid.first; t <= mid.last && all; ++t) {
      ++rep.stats.sim_calls;
      const double d = oracle.dissimilarity(FrameIndex(t), target);
      if (!detail::valid_dissimilarity(d))
        return detail::bad_dissimilarity(d, FrameIndex(t), target);
      all = d < relaxed;
    }
    if (!all) continue;
    candidates.push_back(k);
  }
  // A class that loses frames must not gain any (else its leader could move while it keeps
  // frames): candidates whose target class is itself the source of a candidate are dropped
  // (not re-added later, so the result does not depend on any order).
  std::vector<std::uint8_t> is_source(k_count, 0);
  for (std::uint32_t k : candidates) is_source[runs[k].cls.value()] = 1;
  std::erase_if(candidates,
                [&](std::uint32_t k) { return is_source[runs[k - 1].cls.value()] != 0; });
  for (std::uint32_t k : candidates)
    candidate_frames[runs[k].cls.value()] += runs[k].last - runs[k].first + 1;
  // Phase 2: a run holding its class's leader moves only if the whole class moves (moving the
  // leader of a class that keeps other frames would redefine that class).
  std::vector<ClusterIndex> next = clustering.frame_class;
  for (std::uint32_t k : candidates) {
    const auto& mid = runs[k];
    const std::uint32_t c = mid.cls.value();
    const std::uint32_t leader = clustering.leaders[c].value();
    const bool holds_leader = leader >= mid.first && leader <= mid.last;
    if (holds_leader && candidate_frames[c] != size[c]) continue;
    for (std::uint32_t t = mid.first; t <= mid.last; ++t) next[t] = runs[k - 1].cls;
    ++rep.runs_reclassified;
    rep.frames_reclassified += mid.last - mid.first + 1;
  }
  // Drop emptied classes, renumber the rest in creation order.
  std::vector<std::uint32_t> new_size(k_count, 0);
  for (ClusterIndex c : next) ++new_size[c.value()];
  std::vector<ClusterIndex> remap(k_count, ClusterIndex::invalid());
  std::vector<FrameIndex> leaders;
  for (std::uint32_t c = 0; c < k_count; ++c) {
    if (new_size[c] == 0) {
      ++rep.classes_removed;
      continue;
    }
    remap[c] = ClusterIndex(static_cast<std::uint32_t>(leaders.size()));
    leaders.push_back(clustering.leaders[c]);
  }
  for (auto& c : next) c = remap[c.value()];
  clustering.frame_class = std::move(next);
  clustering.leaders = std::move(leaders);
  return rep;
}

}  // namespace t3dv
