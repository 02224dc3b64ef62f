// The recognition cascade (§5.2; spec/dictionary.md "Recognition").
#include "t3dv/internal/recognition.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "oracle_check.h"

namespace t3dv {

std::string RecognizedFrame::name() const {
  return provisional ? "new-" + std::to_string(id + 1) : std::to_string(id);
}

Recognizer::Recognizer(const Dictionary& dict, RecognitionOptions options)
    : dict_(dict), options_(options) {
  const std::uint32_t k = dict.class_count();
  first_order_.resize(k);
  for (std::uint32_t c = 0; c < k; ++c) first_order_[c] = c;
  std::stable_sort(first_order_.begin(), first_order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return dict.classes[a].size > dict.classes[b].size;  // P(c) = N_c / T
  });
  extra_out_.resize(k);
  extra_in_.resize(k);
  extra_leave_.assign(k, 0);
  visit_mark_.assign(k, 0);
  test_mark_.assign(k, 0);
}

ClassLeader Recognizer::leader_of(std::uint32_t node) const {
  const std::uint32_t k = dict_.class_count();
  if (node < k) return {false, node, dict_.classes[node].leader};
  return {true, node - k, prov_leader_[node - k]};
}

void Recognizer::link(std::uint32_t from, std::uint32_t to) {
  const std::uint32_t k = dict_.class_count();
  if (from == to || (from < k && to < k)) return;  // the dictionary's own counts never change
  auto bump = [](std::vector<std::pair<std::uint32_t, std::uint32_t>>& v, std::uint32_t x) {
    for (auto& e : v)
      if (e.first == x) {
        ++e.second;
        return;
      }
    v.push_back({x, 1});
  };
  bump(extra_out_[from], to);
  bump(extra_in_[to], from);
  ++extra_leave_[from];
}

std::uint64_t Recognizer::leave(std::uint32_t node) const {
  const std::uint32_t k = dict_.class_count();
  return extra_leave_[node] + (node < k ? dict_.graph.leave_count(ClusterIndex(node)) : 0);
}

void Recognizer::neighbours(std::uint32_t u, std::vector<std::uint32_t>& out) {
  const std::uint32_t k = dict_.class_count();
  struct Item {
    std::uint32_t node;
    double key;
  };
  std::vector<Item> items;
  auto by_key = [](const Item& a, const Item& b) {
    return a.key != b.key ? a.key > b.key : a.node < b.node;
  };
  // N+(u) by decreasing P(x|u): one denominator, so by count.
  if (u < k)
    for (const auto& e : dict_.graph.outgoing(ClusterIndex(u)))
      if (e.to.value() != u) items.push_back({e.to.value(), double(e.count)});
  for (const auto& [x, n] : extra_out_[u]) items.push_back({x, double(n)});
  std::sort(items.begin(), items.end(), by_key);
  for (const auto& it : items) visit(it.node, out);
  // N-(u) by decreasing P(u|x) = count(x, u) / leave(x).
  items.clear();
  if (u < k)
    for (const auto& e : dict_.graph.incoming(ClusterIndex(u)))
      if (e.from.value() != u)
        items.push_back({e.from.value(), double(e.count) / double(leave(e.from.value()))});
  for (const auto& [x, n] : extra_in_[u]) items.push_back({x, double(n) / double(leave(x))});
  std::sort(items.begin(), items.end(), by_key);
  for (const auto& it : items) visit(it.node, out);
}

void Recognizer::visit(std::uint32_t node, std::vector<std::uint32_t>& out) {
  if (visit_mark_[node] == visit_epoch_) return;
  visit_mark_[node] = visit_epoch_;
  out.push_back(node);
}

Result<RecognizedFrame> Recognizer::next(const LeaderComparator& compare) {
  if (!detail::valid_tau(options_.tau)) return detail::bad_tau(options_.tau);
  const double transfer = options_.label_transfer_factor;
  if (!(transfer == 0 || (transfer >= 1 && std::isfinite(transfer))))
    return invalid_argument("label_transfer_factor must be 0 or a finite number >= 1");
  const FrameIndex frame(frames_);
  const std::uint32_t k = dict_.class_count();
  RecognizedFrame r;
  if (++visit_epoch_ == 0) {  // wrapped: clear the marks
    std::fill(visit_mark_.begin(), visit_mark_.end(), 0);
    visit_epoch_ = 1;
  }
  if (++test_epoch_ == 0) {
    std::fill(test_mark_.begin(), test_mark_.end(), 0);
    test_epoch_ = 1;
  }
  std::uint32_t match = kNone;
  // The nearest dictionary class compared (the label a provisional class would carry).
  std::uint32_t nearest = kNone;
  double nearest_d = 2.0;
  std::vector<std::uint32_t> deferred;  // provisional classes held back (dictionary_first)
  auto test = [&](std::uint32_t node, bool& hit) -> Status {
    test_mark_[node] = test_epoch_;
    ++r.sim_calls;
    const ClassLeader leader = leader_of(node);
    const double d = compare(frame, leader);
    if (!detail::valid_dissimilarity(d)) return detail::bad_dissimilarity(d, frame, leader.frame);
    if (node < k && (d < nearest_d || (d == nearest_d && node < nearest))) {
      nearest = node;
      nearest_d = d;
    }
    hit = d < options_.tau;
    return {};
  };
  // Tests nodes in order until the first match (provisional ones deferred if asked).
  auto scan = [&](const std::vector<std::uint32_t>& nodes, bool defer) -> Status {
    for (std::uint32_t u : nodes) {
      if (match != kNone) break;
      if (test_mark_[u] == test_epoch_) continue;
      if (defer && u >= k) {
        deferred.push_back(u);
        continue;
      }
      bool hit = false;
      T3DV_RETURN_IF_ERROR(test(u, hit));
      if (hit) match = u;
    }
    return {};
  };
  // Refinement: the earliest-created matching class among `nodes` (dictionary classes created
  // before the current match only), as the leader rule would choose.
  auto refine = [&](const std::vector<std::uint32_t>& nodes) -> Status {
    for (std::uint32_t u : nodes) {
      if (u >= k || u >= match || test_mark_[u] == test_epoch_) continue;
      bool hit = false;
      T3DV_RETURN_IF_ERROR(test(u, hit));
      if (hit) match = u;
    }
    return {};
  };
  const bool defer = options_.dictionary_first;
  const bool unlimited = options_.depth == RecognitionOptions::kUnlimited;
  std::vector<std::uint32_t> everything;  // dictionary classes by P(c), then provisional ones
  auto all_nodes = [&]() -> const std::vector<std::uint32_t>& {
    if (everything.empty()) {
      everything = first_order_;
      for (std::uint32_t p = 0; p < prov_leader_.size(); ++p) everything.push_back(k + p);
    }
    return everything;
  };
  if (prev_ == kNone) {
    T3DV_RETURN_IF_ERROR(scan(all_nodes(), defer));
    if (match != kNone && options_.refine_earliest) {
      std::vector<std::uint32_t> ids(std::min(match, k));
      for (std::uint32_t c = 0; c < ids.size(); ++c) ids[c] = c;
      T3DV_RETURN_IF_ERROR(refine(ids));
    }
  } else {
    std::vector<std::vector<std::uint32_t>> rings(1);
    visit(prev_, rings[0]);
    for (std::uint32_t depth = 0;; ++depth) {
      T3DV_RETURN_IF_ERROR(scan(rings[depth], defer));
      const bool more = unlimited || depth < options_.depth;
      if (match != kNone) {
        if (options_.refine_earliest) {
          // The earliest-created class matching in the rings searched so far and the next one:
          // an older class adjacent to the match (typically the one the sequence moves into)
          // takes precedence, as under the leader rule.
          if (more) {
            rings.emplace_back();
            for (std::uint32_t u : rings[depth]) neighbours(u, rings.back());
          }
          for (const auto& ring : rings) T3DV_RETURN_IF_ERROR(refine(ring));
        }
        break;
      }
      if (!more) break;
      rings.emplace_back();
      for (std::uint32_t u : rings[depth]) neighbours(u, rings.back());
      if (rings.back().empty()) break;
    }
    if (match == kNone && (unlimited || options_.global_fallback))
      T3DV_RETURN_IF_ERROR(scan(first_order_, false));  // classes the cascade did not reach
  }
  if (match == kNone) {
    // Provisional classes last: those held back, then (unlimited) any not reached.
    T3DV_RETURN_IF_ERROR(scan(deferred, false));
    if (match == kNone && unlimited) T3DV_RETURN_IF_ERROR(scan(all_nodes(), false));
  }
  if (match == kNone) {
    match = k + static_cast<std::uint32_t>(prov_leader_.size());
    prov_leader_.push_back(frame);
    if (nearest != kNone && nearest_d < transfer * options_.tau)
      prov_label_.push_back({nearest, nearest_d});
    else
      prov_label_.push_back({kNoLabelClass, 0.0});
    extra_out_.emplace_back();
    extra_in_.emplace_back();
    extra_leave_.push_back(0);
    visit_mark_.push_back(0);
    test_mark_.push_back(0);
  }
  if (prev_ != kNone) link(prev_, match);
  prev_ = match;
  ++frames_;
  r.provisional = match >= k;
  r.id = r.provisional ? match - k : match;
  if (r.provisional) {
    r.label_class = prov_label_[r.id].first;
    r.label_dissimilarity = prov_label_[r.id].second;
  } else {
    r.label_class = r.id;
  }
  return r;
}

namespace {

/// The label of a recognised frame ("" for none).
const std::string& label_of(const Dictionary& dict, const RecognizedFrame& f) {
  static const std::string none;
  return f.label_class == kNoLabelClass ? none : dict.classes[f.label_class].label;
}

/// Temporal smoothing of labels (spec/dictionary.md §10): the isolated pattern of §4 on the
/// label timeline, one pass, decisions on the runs before it.
void smooth_labels(const Dictionary& dict, const IsolatedPatternOptions& iso,
                   std::vector<RecognizedFrame>& out) {
  struct Run {
    std::uint32_t first, last;
  };
  std::vector<Run> runs;
  for (std::uint32_t t = 0; t < out.size(); ++t) {
    if (runs.empty() || label_of(dict, out[t]) != label_of(dict, out[runs.back().first]))
      runs.push_back({t, t});
    else
      runs.back().last = t;
  }
  std::vector<std::pair<std::size_t, std::uint32_t>> moves;  // (run, label class)
  for (std::size_t k = 1; k + 1 < runs.size(); ++k) {
    const Run &left = runs[k - 1], &mid = runs[k], &right = runs[k + 1];
    const std::string& l = label_of(dict, out[left.first]);
    if (l.empty() || l != label_of(dict, out[right.first])) continue;
    if (mid.last - mid.first + 1 > iso.max_run) continue;
    if (left.last - left.first + 1 < iso.min_flank || right.last - right.first + 1 < iso.min_flank)
      continue;
    moves.push_back({k, out[left.last].label_class});
  }
  for (const auto& [k, cls] : moves)
    for (std::uint32_t t = runs[k].first; t <= runs[k].last; ++t) {
      out[t].label_class = cls;
      out[t].label_dissimilarity = 0;
      out[t].label_smoothed = true;
      out[t].label_switched = false;
    }
}

/// Run ends of a recognised timeline (labels do not change runs).
std::vector<std::uint32_t> run_ends(const std::vector<RecognizedFrame>& out) {
  const auto n = std::uint32_t(out.size());
  std::vector<std::uint32_t> end(n);
  for (std::uint32_t t = n; t-- > 0;)
    end[t] = t + 1 < n && out[t].provisional == out[t + 1].provisional && out[t].id == out[t + 1].id
                 ? end[t + 1]
                 : t;
  return end;
}

/// One label switch (spec/dictionary.md §10 "Label switches") at the boundary t (the run of
/// dictionary class `cls` being run_first..t-1) with switch length `frames`: frames
/// [first, stable) take `label_class`, the label class of the first stable run (more than
/// `max_run` frames) from t on. False when nothing applies.
struct SwitchRange {
  std::uint32_t first = 0, stable = 0, label_class = kNoLabelClass;
};
bool switch_range(const Dictionary& dict, const std::vector<RecognizedFrame>& out,
                  const std::vector<std::uint32_t>& run_end, std::uint32_t max_run, std::uint32_t t,
                  std::uint32_t run_first, std::uint32_t cls, std::uint32_t frames,
                  SwitchRange& r) {
  const auto n = std::uint32_t(out.size());
  if (frames == 0) return false;
  std::uint32_t stable = t;
  while (stable < n && run_end[stable] - stable + 1 <= max_run) stable = run_end[stable] + 1;
  if (stable == n) return false;
  const std::uint32_t label_class = out[stable].label_class;
  if (label_class == kNoLabelClass) return false;
  const std::string& label = dict.classes[label_class].label;
  if (label.empty() || label == dict.classes[cls].label) return false;
  r = {t - std::min(frames, t - run_first), stable, label_class};
  return true;
}

/// Learned trailing label switches (spec/dictionary.md §10 "Label switches"): at the end of a
/// run of dictionary class c with a switch length s > 0 (of the transition, or for a
/// transition never seen, of c), the last s frames of the run and the transients up to the
/// next stable run take that run's label, when it differs from c's.
void apply_label_switches(const Dictionary& dict, const LabelSwitchModel& model,
                          std::uint32_t max_run, std::vector<RecognizedFrame>& out) {
  const auto n = std::uint32_t(out.size());
  const std::vector<std::uint32_t> run_end = run_ends(out);
  for (std::uint32_t run_first = 0; run_first < n; run_first = run_end[run_first] + 1) {
    const std::uint32_t t = run_end[run_first] + 1;
    if (t >= n) break;
    const RecognizedFrame& a = out[t - 1];
    if (a.provisional || a.id >= dict.class_count()) continue;
    const LabelSwitch* sw = out[t].provisional ? nullptr : model.find(a.id, out[t].id);
    const std::uint32_t frames = sw                                 ? sw->frames
                                 : a.id < model.class_frames.size() ? model.class_frames[a.id]
                                                                    : 0;
    SwitchRange r;
    if (!switch_range(dict, out, run_end, max_run, t, run_first, a.id, frames, r)) continue;
    const std::string& label = dict.classes[r.label_class].label;
    for (std::uint32_t u = r.first; u < r.stable; ++u) {
      if (label_of(dict, out[u]) == label) continue;
      out[u].label_class = r.label_class;
      out[u].label_dissimilarity = 0;
      out[u].label_switched = true;
    }
  }
}

}  // namespace

const LabelSwitch* LabelSwitchModel::find(std::uint32_t from, std::uint32_t to) const {
  auto it =
      std::lower_bound(switches.begin(), switches.end(), std::pair(from, to),
                       [](const LabelSwitch& s, const std::pair<std::uint32_t, std::uint32_t>& k) {
                         return std::pair(s.from, s.to) < k;
                       });
  return it != switches.end() && it->from == from && it->to == to ? &*it : nullptr;
}

Result<LabelSwitchModel> learn_label_switches(const Dictionary& dict,
                                              const std::vector<std::string>& frame_labels,
                                              std::uint32_t max_run) {
  const std::uint32_t n = dict.frame_count();
  if (frame_labels.size() != n)
    return invalid_argument("labels cover " + std::to_string(frame_labels.size()) +
                            " frames but the sequence has " + std::to_string(n));
  for (ClusterIndex c : dict.frame_class)
    if (c.value() >= dict.class_count()) return invalid_argument("frame names an unknown class");
  // Per transition: the switch length of every occurrence; per class: the switch lengths of its
  // runs followed by frames of another label.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> per;
  std::vector<std::vector<std::uint32_t>> per_class(dict.class_count());
  std::uint32_t first = 0;  // first frame of the current run
  for (std::uint32_t t = 1; t < n; ++t) {
    const std::uint32_t c = dict.frame_class[t - 1].value(), next = dict.frame_class[t].value();
    if (c == next) continue;
    // The run first..t-1 of c is followed by `next` at t.
    const std::string& l = frame_labels[t];
    std::uint32_t s = 0;
    const bool change = !l.empty() && l != dict.classes[c].label;
    if (change)
      while (s < t - first && frame_labels[t - 1 - s] == l) ++s;
    per[{c, next}].push_back(s);
    if (change) per_class[c].push_back(s);
    first = t;
  }
  auto lower_median = [](std::vector<std::uint32_t>& v) {
    std::sort(v.begin(), v.end());
    return v[(v.size() - 1) / 2];
  };
  LabelSwitchModel m;
  for (auto& [key, lengths] : per) {  // map order: sorted by (from, to)
    LabelSwitch sw;
    sw.from = key.first;
    sw.to = key.second;
    sw.occurrences = std::uint32_t(lengths.size());
    sw.frames = lower_median(lengths);
    sw.switched =
        std::uint32_t(lengths.end() - std::upper_bound(lengths.begin(), lengths.end(), 0u));
    m.switches.push_back(sw);
  }
  m.class_frames.assign(dict.class_count(), 0);
  for (std::uint32_t c = 0; c < dict.class_count(); ++c)
    if (!per_class[c].empty()) m.class_frames[c] = lower_median(per_class[c]);
  // Validation on the training timeline: a switch is kept only if, applied there (the
  // transition's length at each of its boundaries; the class's length at every boundary of the
  // class, as for a transition never seen), it gives more frames their training label than it
  // takes away.
  std::vector<RecognizedFrame> tl(n);
  for (std::uint32_t t = 0; t < n; ++t) tl[t].id = tl[t].label_class = dict.frame_class[t].value();
  const std::vector<std::uint32_t> run_end = run_ends(tl);
  std::vector<std::int64_t> gain_switch(m.switches.size(), 0), gain_class(dict.class_count(), 0);
  auto gain = [&](const SwitchRange& r) {
    std::int64_t g = 0;
    const std::string& label = dict.classes[r.label_class].label;
    for (std::uint32_t u = r.first; u < r.stable; ++u) {
      const std::string& old = dict.classes[tl[u].id].label;
      if (old == label) continue;
      g += (frame_labels[u] == label) - (frame_labels[u] == old);
    }
    return g;
  };
  for (std::uint32_t run_first = 0; run_first < n; run_first = run_end[run_first] + 1) {
    const std::uint32_t t = run_end[run_first] + 1;
    if (t >= n) break;
    const std::uint32_t c = tl[t - 1].id;
    const LabelSwitch* sw = m.find(c, tl[t].id);
    SwitchRange r;
    if (sw && switch_range(dict, tl, run_end, max_run, t, run_first, c, sw->frames, r))
      gain_switch[std::size_t(sw - m.switches.data())] += gain(r);
    if (switch_range(dict, tl, run_end, max_run, t, run_first, c, m.class_frames[c], r))
      gain_class[c] += gain(r);
  }
  for (std::size_t i = 0; i < m.switches.size(); ++i)
    if (gain_switch[i] <= 0) m.switches[i].frames = 0;
  for (std::uint32_t c = 0; c < dict.class_count(); ++c)
    if (gain_class[c] <= 0) m.class_frames[c] = 0;
  return m;
}

namespace {

/// The isolated-pattern pass over a recognised sequence (spec/dictionary.md §10, with the
/// rules of §4).
Status reclassify_result(const Dictionary& dict, const Recognizer& rec,
                         const LeaderComparator& compare, const RecognitionOptions& options,
                         std::vector<RecognizedFrame>& out) {
  const IsolatedPatternOptions& iso = options.isolated;
  // Runs of the recognised timeline.
  struct Run {
    std::uint32_t first, last;
  };
  auto same = [&](std::uint32_t a, std::uint32_t b) {
    return out[a].provisional == out[b].provisional && out[a].id == out[b].id;
  };
  std::vector<Run> runs;
  for (std::uint32_t t = 0; t < out.size(); ++t) {
    if (runs.empty() || !same(runs.back().first, t))
      runs.push_back({t, t});
    else
      runs.back().last = t;
  }
  const double relaxed = iso.tau_factor * options.tau;
  std::vector<std::uint32_t> prov_frames(rec.provisional_count(), 0);
  for (const auto& f : out)
    if (f.provisional) ++prov_frames[f.id];
  // The passes of training (spec/dictionary.md §4). Phase 1: runs matching the pattern whose
  // every frame is within the relaxed threshold of the flanking class's leader.
  std::vector<std::size_t> candidates;  // run indices
  for (std::size_t k = 1; k + 1 < runs.size(); ++k) {
    const Run &left = runs[k - 1], &mid = runs[k], &right = runs[k + 1];
    const std::uint32_t len = mid.last - mid.first + 1;
    if (!same(left.first, right.first) || len > iso.max_run) continue;
    if (left.last - left.first + 1 < iso.min_flank || right.last - right.first + 1 < iso.min_flank)
      continue;
    const RecognizedFrame& target = out[left.first];
    const ClassLeader leader{
        target.provisional, target.id,
        target.provisional ? rec.provisional_leader(target.id) : dict.classes[target.id].leader};
    bool all = true;
    for (std::uint32_t t = mid.first; t <= mid.last && all; ++t) {
      ++out[t].sim_calls;
      const double d = compare(FrameIndex(t), leader);
      if (!detail::valid_dissimilarity(d))
        return detail::bad_dissimilarity(d, FrameIndex(t), leader.frame);
      all = d < relaxed;
    }
    if (all) candidates.push_back(k);
  }
  // Rule 2: a class that loses frames gains none (candidates whose target class is the class
  // of a candidate are dropped).
  auto key = [&](std::uint32_t t) {
    return std::pair<bool, std::uint32_t>(out[t].provisional, out[t].id);
  };
  std::vector<std::pair<bool, std::uint32_t>> losing;
  for (std::size_t k : candidates) losing.push_back(key(runs[k].first));
  std::sort(losing.begin(), losing.end());
  std::erase_if(candidates, [&](std::size_t k) {
    return std::binary_search(losing.begin(), losing.end(), key(runs[k - 1].first));
  });
  // Rule 3: a run holding the leader of a provisional class moves only if every frame of that
  // class lies in remaining candidate runs.
  std::vector<std::uint32_t> candidate_frames(rec.provisional_count(), 0);
  for (std::size_t k : candidates)
    if (out[runs[k].first].provisional)
      candidate_frames[out[runs[k].first].id] += runs[k].last - runs[k].first + 1;
  std::vector<std::pair<std::uint32_t, RecognizedFrame>> moves;  // (run, new class)
  for (std::size_t k : candidates) {
    const Run& mid = runs[k];
    const RecognizedFrame& m = out[mid.first];
    if (m.provisional) {
      const std::uint32_t leader = rec.provisional_leader(m.id).value();
      if (leader >= mid.first && leader <= mid.last && candidate_frames[m.id] != prov_frames[m.id])
        continue;
    }
    moves.push_back({std::uint32_t(k), out[runs[k - 1].first]});
  }
  for (const auto& [k, target] : moves)
    for (std::uint32_t t = runs[k].first; t <= runs[k].last; ++t) {
      out[t].provisional = target.provisional;
      out[t].id = target.id;
      out[t].label_class = target.label_class;
      out[t].label_dissimilarity = target.label_dissimilarity;
    }
  // Provisional classes left without frames disappear: renumber the others in creation order.
  std::fill(prov_frames.begin(), prov_frames.end(), 0);
  for (const auto& f : out)
    if (f.provisional) ++prov_frames[f.id];
  std::vector<std::uint32_t> renumber(prov_frames.size());
  std::uint32_t next_id = 0;
  for (std::size_t k = 0; k < prov_frames.size(); ++k) renumber[k] = prov_frames[k] ? next_id++ : 0;
  for (auto& f : out)
    if (f.provisional) f.id = renumber[f.id];
  return {};
}

}  // namespace

Result<std::vector<RecognizedFrame>> recognize_sequence(const Dictionary& dict,
                                                        std::uint32_t frame_count,
                                                        const LeaderComparator& compare,
                                                        const RecognitionOptions& options) {
  Recognizer rec(dict, options);
  std::vector<RecognizedFrame> out;
  out.reserve(frame_count);
  for (std::uint32_t t = 0; t < frame_count; ++t) {
    T3DV_ASSIGN_OR_RETURN(RecognizedFrame f, rec.next(compare));
    out.push_back(f);
  }
  const IsolatedPatternOptions& iso = options.isolated;
  const bool patterns = iso.max_run > 0 && out.size() >= 3;
  if (patterns) {
    if (!std::isfinite(iso.tau_factor) || iso.tau_factor < 1.0 || iso.min_flank < 1)
      return invalid_argument("invalid isolated-pattern options");
    if (iso.enabled) T3DV_RETURN_IF_ERROR(reclassify_result(dict, rec, compare, options, out));
  }
  if (options.label_switches) apply_label_switches(dict, *options.label_switches, iso.max_run, out);
  if (patterns && options.smooth_labels) smooth_labels(dict, iso, out);
  return out;
}
}  // namespace t3dv
