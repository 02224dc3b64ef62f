// Transition counts and the probabilities derived from them (Eq. 5; spec/dictionary.md
// "Transitions").
#include <algorithm>
#include <map>

#include "t3dv/dictionary.h"

namespace t3dv {

std::vector<TransitionCount> count_transitions(const std::vector<ClusterIndex>& frame_class) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> m;
  for (std::size_t t = 1; t < frame_class.size(); ++t)
    ++m[{frame_class[t - 1].value(), frame_class[t].value()}];
  std::vector<TransitionCount> out;
  out.reserve(m.size());
  for (const auto& [k, n] : m) out.push_back({ClusterIndex(k.first), ClusterIndex(k.second), n});
  return out;
}

MarkovGraph::MarkovGraph(std::vector<std::uint32_t> class_sizes,
                         std::vector<TransitionCount> counts)
    : sizes_(std::move(class_sizes)), counts_(std::move(counts)) {
  const std::size_t n = sizes_.size();
  for (std::uint32_t s : sizes_) frames_ += s;
  out_begin_.assign(n + 1, 0);
  leave_.assign(n, 0);
  out_total_.assign(n, 0);
  in_.assign(n, {});
  for (std::uint32_t i = 0; i < counts_.size(); ++i) {
    const auto& e = counts_[i];
    const std::uint32_t f = e.from.value();
    ++out_begin_[f + 1];
    out_total_[f] += e.count;
    if (e.to != e.from) leave_[f] += e.count;
    in_[e.to.value()].push_back(i);
  }
  for (std::size_t i = 0; i < n; ++i) out_begin_[i + 1] += out_begin_[i];
}

double MarkovGraph::occurrence(ClusterIndex c) const {
  return frames_ == 0 ? 0.0 : double(sizes_[c.value()]) / double(frames_);
}

std::uint32_t MarkovGraph::count(ClusterIndex from, ClusterIndex to) const {
  const auto b = counts_.begin() + out_begin_[from.value()];
  const auto e = counts_.begin() + out_begin_[from.value() + 1];
  const auto it =
      std::lower_bound(b, e, to, [](const TransitionCount& x, ClusterIndex v) { return x.to < v; });
  return (it != e && it->to == to) ? it->count : 0;
}

double MarkovGraph::transition(ClusterIndex from, ClusterIndex to) const {
  if (from == to) return 0.0;
  const std::uint64_t leave = leave_[from.value()];
  return leave == 0 ? 0.0 : double(count(from, to)) / double(leave);
}

double MarkovGraph::stay(ClusterIndex c) const {
  const std::uint64_t total = out_total_[c.value()];
  return total == 0 ? 0.0 : double(count(c, c)) / double(total);
}

std::vector<TransitionCount> MarkovGraph::incoming(ClusterIndex c) const {
  std::vector<TransitionCount> out;
  out.reserve(in_[c.value()].size());
  for (std::uint32_t i : in_[c.value()]) out.push_back(counts_[i]);
  return out;
}

std::vector<ClusterIndex> MarkovGraph::successors(ClusterIndex c) const {
  std::vector<const TransitionCount*> v;
  for (std::uint32_t i = out_begin_[c.value()]; i < out_begin_[c.value() + 1]; ++i)
    if (counts_[i].to != c) v.push_back(&counts_[i]);
  // One denominator for all of c's successors: order by count.
  std::stable_sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->count > b->count; });
  std::vector<ClusterIndex> out;
  for (auto* e : v) out.push_back(e->to);
  return out;
}

std::vector<ClusterIndex> MarkovGraph::predecessors(ClusterIndex c) const {
  struct Item {
    ClusterIndex from;
    double p;
  };
  std::vector<Item> v;
  for (std::uint32_t i : in_[c.value()]) {
    const auto& e = counts_[i];
    if (e.from != c) v.push_back({e.from, transition(e.from, c)});
  }
  std::stable_sort(v.begin(), v.end(), [](const Item& a, const Item& b) { return a.p > b.p; });
  std::vector<ClusterIndex> out;
  for (const auto& x : v) out.push_back(x.from);
  return out;
}

}  // namespace t3dv
