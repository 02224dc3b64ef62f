// Cycle occurrences (spec/dictionary.md "Cycles"): consecutive visits of a junction class.
// One pass over the class runs with the last run index of every class; at most one occurrence
// ends at each run, so there are fewer occurrences than runs and nothing can blow up.
#include <algorithm>
#include <cmath>
#include <map>

#include "cycles_internal.h"
#include "runs.h"
#include "t3dv/dictionary.h"

namespace t3dv {
namespace detail {

void finish_cycles(const std::vector<ClusterIndex>& frame_class, const MarkovGraph& graph,
                   const CycleOptions& options, CycleSet& out) {
  const auto runs = detail::class_runs(frame_class);
  std::vector<std::uint32_t> run_of_frame(frame_class.size());
  for (std::uint32_t k = 0; k < runs.size(); ++k)
    for (std::uint32_t t = runs[k].first; t <= runs[k].last; ++t) run_of_frame[t] = k;
  // log_prefix[k] = sum of log P(run i+1 | run i) for i < k, so that the relevance of runs a..b
  // is exp(log_prefix[b] - log_prefix[a]) (used for long occurrences; short ones multiply
  // directly, for exactness).
  std::vector<double> step(runs.size(), 1.0), log_prefix(runs.size(), 0.0);
  for (std::size_t k = 0; k + 1 < runs.size(); ++k) {
    step[k] = graph.transition(runs[k].cls, runs[k + 1].cls);
    log_prefix[k + 1] = log_prefix[k] + std::log(step[k]);
  }
  out.cycles.clear();
  std::map<std::vector<std::uint32_t>, std::uint32_t> index;
  std::vector<double> size_sum;
  for (std::uint32_t i = 0; i < out.occurrences.size(); ++i) {
    auto& o = out.occurrences[i];
    const std::uint32_t a = run_of_frame[o.first.value()];
    const std::uint32_t b = run_of_frame[o.last.value()];
    o.junction = frame_class[o.first.value()];
    o.size = o.last.value() - o.first.value() + 1;
    o.run_count = b - a + 1;
    o.cycle = CycleOccurrence::kNoCycle;
    if (o.run_count > options.max_cycle_runs) {
      o.relevance = std::exp(log_prefix[b] - log_prefix[a]);
      continue;
    }
    double p = 1.0;
    std::vector<std::uint32_t> key;
    key.reserve(o.run_count);
    for (std::uint32_t k = a; k <= b; ++k) {
      key.push_back(runs[k].cls.value());
      if (k < b) p *= step[k];
    }
    o.relevance = p;
    auto [it, inserted] = index.try_emplace(std::move(key), std::uint32_t(out.cycles.size()));
    if (inserted) {
      Cycle cy;
      for (std::uint32_t v : it->first) cy.classes.push_back(ClusterIndex(v));
      cy.relevance = p;
      out.cycles.push_back(std::move(cy));
      size_sum.push_back(0.0);
    }
    o.cycle = it->second;
    out.cycles[it->second].occurrences.push_back(i);
    size_sum[it->second] += o.size;
  }
  for (std::size_t j = 0; j < out.cycles.size(); ++j)
    out.cycles[j].mean_size = size_sum[j] / double(out.cycles[j].occurrences.size());
}

}  // namespace detail

CycleSet find_cycles(const std::vector<ClusterIndex>& frame_class, const MarkovGraph& graph,
                     const CycleOptions& options) {
  CycleSet out;
  const auto runs = detail::class_runs(frame_class);
  std::vector<std::uint32_t> last_run(graph.class_count(), 0xFFFFFFFFu);
  for (std::uint32_t b = 0; b < runs.size(); ++b) {
    const std::uint32_t c = runs[b].cls.value();
    const std::uint32_t a = last_run[c];
    last_run[c] = b;
    if (a == 0xFFFFFFFFu) continue;
    if (out.occurrences.size() >= options.max_occurrences) {
      out.truncated = true;
      break;
    }
    CycleOccurrence o;
    o.first = FrameIndex(runs[a].last);
    o.last = FrameIndex(runs[b].first);
    out.occurrences.push_back(o);
  }
  std::sort(out.occurrences.begin(), out.occurrences.end(),
            [](const CycleOccurrence& x, const CycleOccurrence& y) {
              return x.first != y.first ? x.first < y.first : x.last < y.last;
            });
  detail::finish_cycles(frame_class, graph, options, out);
  return out;
}

}  // namespace t3dv
