// Skim levels 0–3 (§5.1, §6; spec/dictionary.md "Skim levels").
#include "t3dv/skim.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "oracle_check.h"
#include "runs.h"

namespace t3dv {
namespace {

std::vector<FrameIndex> all_frames(std::uint32_t n) {
  std::vector<FrameIndex> v(n);
  for (std::uint32_t t = 0; t < n; ++t) v[t] = FrameIndex(t);
  return v;
}

// The timeline as a membership table, with per-class counts of frames still on it.
class Timeline {
 public:
  Timeline(const std::vector<ClusterIndex>& frame_class, std::uint32_t class_count)
      : cls_(frame_class),
        on_(frame_class.size(), 1),
        per_class_(class_count, 0),
        kept_(static_cast<std::uint32_t>(frame_class.size())) {
    for (ClusterIndex c : frame_class) ++per_class_[c.value()];
  }
  std::uint32_t kept() const { return kept_; }

  // Removes the timeline frames strictly between p and q if both junction frames are on the
  // timeline, something lies between, and no class loses its last timeline frame. Returns the
  // number removed (0: not applied).
  std::uint32_t try_cut(std::uint32_t p, std::uint32_t q, std::uint32_t max_remove = 0xFFFFFFFFu) {
    if (q >= on_.size() || q <= p + 1 || !on_[p] || !on_[q]) return 0;
    removed_.clear();
    for (std::uint32_t f = p + 1; f < q; ++f)
      if (on_[f]) ++removed_[cls_[f].value()];
    if (removed_.empty()) return 0;
    std::uint32_t total = 0;
    for (const auto& [c, n] : removed_) {
      if (per_class_[c] <= n) return 0;  // would remove the class's last output frame
      total += n;
    }
    if (total > max_remove) return 0;
    for (const auto& [c, n] : removed_) per_class_[c] -= n;
    for (std::uint32_t f = p + 1; f < q; ++f) on_[f] = 0;
    kept_ -= total;
    return total;
  }

  std::uint32_t class_frames(std::uint32_t c) const { return per_class_[c]; }

  // Removes one timeline frame (the caller has checked that the cut is allowed).
  void remove(std::uint32_t f) {
    if (!on_[f]) return;
    on_[f] = 0;
    --per_class_[cls_[f].value()];
    --kept_;
  }

  // Replays a recorded cut: removes every timeline frame strictly between p and q.
  void replay_cut(std::uint32_t p, std::uint32_t q) {
    for (std::uint32_t f = p + 1; f < q && f < on_.size(); ++f) remove(f);
  }

  std::vector<FrameIndex> frames() const {
    std::vector<FrameIndex> v;
    v.reserve(kept_);
    for (std::uint32_t t = 0; t < on_.size(); ++t)
      if (on_[t]) v.push_back(FrameIndex(t));
    return v;
  }

 private:
  const std::vector<ClusterIndex>& cls_;
  std::vector<std::uint8_t> on_;
  std::vector<std::uint32_t> per_class_;
  std::unordered_map<std::uint32_t, std::uint32_t> removed_;
  std::uint32_t kept_;
};

// A maximal run of one class on the current timeline: frames [begin, end) of the timeline's
// frame list (after splices, its source frames need not be consecutive).
struct TimelineRun {
  std::uint32_t cls = 0, begin = 0, end = 0;
};

// Level 3 (spec/dictionary.md §7): rounds over the cycle occurrences of the *current* timeline
// (consecutive visits of a junction class on it; cuts splice runs together, so occurrences the
// source does not have appear), largest on the timeline first, until the target ratio. Pass 1
// skips cuts that would keep fewer than floor(T / target) frames; pass 2 allows them. A class of
// at least `protect_min` frames keeps a timeline frame; smaller ones may vanish. Cuts remove
// whole timeline runs, so the state of a round is its run list plus a dead flag per run.
void cut_level3(Timeline& tl, const std::vector<ClusterIndex>& cls,
                const std::vector<std::uint32_t>& class_size, double protect_min,
                const SkimOptions& options, SkimTables& tables) {
  const auto n = static_cast<std::uint32_t>(cls.size());
  const auto min_kept = static_cast<std::uint32_t>(std::floor(double(n) / options.target_ratio));
  auto reached = [&] { return double(n) >= options.target_ratio * double(tl.kept()); };
  std::vector<std::uint32_t> count(class_size.size(), 0), touched, last_run(class_size.size());
  std::uint64_t work = 0;
  struct Candidate {
    std::uint32_t a, b, size, p;
  };
  for (int pass = 0; pass < 2; ++pass) {
    while (!reached()) {
      const std::vector<FrameIndex> frames = tl.frames();
      std::vector<TimelineRun> runs;
      for (std::uint32_t i = 0; i < frames.size(); ++i) {
        const std::uint32_t c = cls[frames[i].value()].value();
        if (runs.empty() || runs.back().cls != c)
          runs.push_back({c, i, i + 1});
        else
          runs.back().end = i + 1;
      }
      work += frames.size();  // the round's listing
      if (work > options.max_level3_work) {
        tables.level3_truncated = true;
        return;
      }
      std::vector<Candidate> cand;
      std::fill(last_run.begin(), last_run.end(), 0xFFFFFFFFu);
      for (std::uint32_t b = 0; b < runs.size(); ++b) {
        const std::uint32_t a = last_run[runs[b].cls];
        last_run[runs[b].cls] = b;
        if (a == 0xFFFFFFFFu) continue;
        // Size on the timeline: its frames from p (last of run a) to q (first of run b).
        cand.push_back(
            {a, b, runs[b].begin - (runs[a].end - 1) + 1, frames[runs[a].end - 1].value()});
      }
      std::sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) {
        return x.size != y.size ? x.size > y.size : x.p < y.p;
      });
      std::vector<std::uint8_t> dead(runs.size(), 0);
      bool applied = false;
      for (const Candidate& k : cand) {
        if (reached()) break;
        if (dead[k.a] || dead[k.b]) continue;  // a junction frame was cut away this round
        work += k.b - k.a - 1;                 // the runs inside the candidate
        if (work > options.max_level3_work) {
          tables.level3_truncated = true;
          return;
        }
        std::uint32_t total = 0;
        touched.clear();
        for (std::uint32_t r = k.a + 1; r < k.b; ++r) {
          if (dead[r]) continue;
          if (count[runs[r].cls] == 0) touched.push_back(runs[r].cls);
          count[runs[r].cls] += runs[r].end - runs[r].begin;
          total += runs[r].end - runs[r].begin;
        }
        bool ok = total > 0 && (pass == 1 || total <= tl.kept() - std::min(tl.kept(), min_kept));
        for (std::uint32_t c : touched) {
          if (double(class_size[c]) >= protect_min && count[c] >= tl.class_frames(c)) ok = false;
          count[c] = 0;
        }
        if (!ok) continue;
        for (std::uint32_t r = k.a + 1; r < k.b; ++r) {
          if (dead[r]) continue;
          dead[r] = 1;
          for (std::uint32_t i = runs[r].begin; i < runs[r].end; ++i) tl.remove(frames[i].value());
        }
        tables.cuts.push_back({FrameIndex(k.p), frames[runs[k.b].begin], total});
        applied = true;
      }
      if (!applied) break;
    }
  }
}

Status check_options(const SkimOptions& o) {
  if (!std::isfinite(o.max_error) || o.max_error < 0)
    return invalid_argument("skim max_error must be a finite number >= 0");
  if (!std::isfinite(o.short_cycle_seconds) || o.short_cycle_seconds < 0)
    return invalid_argument("skim short_cycle_seconds must be a finite number >= 0");
  if (!std::isfinite(o.target_ratio) || o.target_ratio < 1)
    return invalid_argument("skim target_ratio must be a finite number >= 1");
  if (!std::isfinite(o.level3_min_class_seconds) || o.level3_min_class_seconds < 0)
    return invalid_argument("skim level3_min_class_seconds must be a finite number >= 0");
  return {};
}

}  // namespace

Result<std::vector<FrameIndex>> level1_stored(const std::vector<ClusterIndex>& frame_class,
                                              const InterpolationError& error,
                                              const SkimOptions& options,
                                              std::uint64_t* evaluations) {
  std::uint64_t evals = 0;
  std::vector<FrameIndex> stored;
  for (const auto& run : detail::class_runs(frame_class)) {
    std::uint32_t a = run.first;
    stored.push_back(FrameIndex(a));
    while (a < run.last) {
      const std::uint64_t limit =
          std::min<std::uint64_t>(run.last, std::uint64_t(a) + options.max_gap + 1);
      std::uint32_t best = a + 1;
      for (std::uint64_t b = std::uint64_t(a) + 2; b <= limit; ++b) {
        bool ok = true;
        for (std::uint32_t f = a + 1; f < b && ok; ++f) {
          ++evals;
          const double e = error(FrameIndex(f), FrameIndex(a), FrameIndex(std::uint32_t(b)));
          if (!std::isfinite(e) || e < 0)
            return invalid_argument("interpolation error of frame " + std::to_string(f) + " is " +
                                    std::to_string(e) + " (must be finite and >= 0)");
          ok = e <= options.max_error;
        }
        if (!ok) break;  // the first failing gap ends the search (the bound is never exceeded)
        best = std::uint32_t(b);
      }
      stored.push_back(FrameIndex(best));
      a = best;
    }
  }
  if (evaluations) *evaluations += evals;
  return stored;
}

std::vector<FrameIndex> stored_for_timeline(const std::vector<ClusterIndex>& /*frame_class*/,
                                            const std::vector<FrameIndex>& level1,
                                            const std::vector<FrameIndex>& timeline) {
  std::vector<FrameIndex> out;
  for (FrameIndex f : timeline) {
    auto it = std::lower_bound(level1.begin(), level1.end(), f);
    if (it != level1.end() && *it == f) {
      out.push_back(f);
      continue;
    }
    // Not stored: its anchors are the stored frames around it (in its run, since run ends are
    // stored).
    if (it != level1.begin()) out.push_back(*(it - 1));
    if (it != level1.end()) out.push_back(*it);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Result<SkimTables> compute_skims(const Dictionary& dict, const SkimOptions& options,
                                 const InterpolationError& error, const ShapeOracle* oracle) {
  T3DV_RETURN_IF_ERROR(check_options(options));
  const std::uint32_t n = dict.frame_count();
  if (n == 0) return invalid_argument("cannot skim a dictionary without frames");
  if (!error && !oracle)
    return invalid_argument("compute_skims needs an interpolation error or a shape oracle");
  if (oracle && oracle->frame_count() != n)
    return invalid_argument("the oracle's frame count does not match the dictionary");

  // Default error: max of the oracle's dissimilarities to the two anchors. d(a, f) is reused for
  // every candidate b, so it is cached.
  std::unordered_map<std::uint64_t, double> cache;
  bool oracle_bad = false;
  auto sim = [&](std::uint32_t x, std::uint32_t y) {
    const std::uint64_t key = (std::uint64_t(std::min(x, y)) << 32) | std::max(x, y);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    double d = oracle->dissimilarity(FrameIndex(x), FrameIndex(y));
    if (!detail::valid_dissimilarity(d)) {
      oracle_bad = true;
      d = -1.0;
    }
    cache.emplace(key, d);
    return d;
  };
  InterpolationError default_error = [&](FrameIndex f, FrameIndex a, FrameIndex b) {
    return std::max(sim(a.value(), f.value()), sim(f.value(), b.value()));
  };
  const InterpolationError& err = error ? error : default_error;

  SkimTables tables;
  SkimLevel l0;
  l0.level = 0;
  l0.stored = all_frames(n);
  l0.timeline = l0.stored;
  if (options.interpolation_runs && options.interpolation_runs->size() != dict.frame_class.size())
    return invalid_argument("skim: interpolation runs have " +
                            std::to_string(options.interpolation_runs->size()) + " frames, not " +
                            std::to_string(dict.frame_class.size()));
  auto s1 =
      level1_stored(options.interpolation_runs ? *options.interpolation_runs : dict.frame_class,
                    err, options, &tables.error_evaluations);
  if (oracle_bad) return invalid_argument("shape oracle returned a value outside [0, 1]");
  if (!s1.ok()) return s1.status();
  SkimLevel l1;
  l1.level = 1;
  l1.stored = std::move(s1).value();
  l1.timeline = l0.timeline;

  Timeline tl(dict.frame_class, dict.class_count());
  const auto& occ = dict.cycles.occurrences;
  const double short_frames = options.short_cycle_seconds * dict.fps;
  std::vector<std::uint32_t> short_ids;
  for (std::uint32_t i = 0; i < occ.size(); ++i)
    if (double(occ[i].size) < short_frames) short_ids.push_back(i);
  // Level 2: shortest first (ties: earliest), so nested short cycles go before their hosts.
  std::stable_sort(short_ids.begin(), short_ids.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return occ[x].size < occ[y].size; });
  for (std::uint32_t i : short_ids) {
    const std::uint32_t r = tl.try_cut(occ[i].first.value(), occ[i].last.value());
    if (r) tables.cuts.push_back({occ[i].first, occ[i].last, r});
  }
  tables.level2_cut_count = static_cast<std::uint32_t>(tables.cuts.size());
  SkimLevel l2;
  l2.level = 2;
  l2.timeline = tl.frames();
  l2.stored = stored_for_timeline(dict.frame_class, l1.stored, l2.timeline);

  // Level 3: occurrences of the current timeline, largest first, until the target ratio.
  std::vector<std::uint32_t> class_size(dict.class_count(), 0);
  for (ClusterIndex c : dict.frame_class) ++class_size[c.value()];
  cut_level3(tl, dict.frame_class, class_size, options.level3_min_class_seconds * dict.fps, options,
             tables);
  SkimLevel l3;
  l3.level = 3;
  l3.timeline = tl.frames();
  l3.stored = stored_for_timeline(dict.frame_class, l1.stored, l3.timeline);

  tables.levels = {std::move(l0), std::move(l1), std::move(l2), std::move(l3)};
  return tables;
}

Result<SkimLevel> skim_for_target_ratio(const Dictionary& dict, const SkimTables& tables,
                                        double x) {
  if (!std::isfinite(x) || x < 1.0)
    return invalid_argument("target ratio must be a finite number >= 1");
  if (tables.levels.size() < 2) return invalid_argument("skim tables hold no level 1");
  const std::uint32_t n = dict.frame_count();
  std::uint64_t kept = n;
  std::size_t best = 0;
  double best_diff = std::abs(1.0 - x);
  for (std::size_t i = 0; i < tables.cuts.size(); ++i) {
    if (tables.cuts[i].removed >= kept) break;  // inconsistent tables: stop, never divide by 0
    kept -= tables.cuts[i].removed;
    const double diff = std::abs(double(n) / double(kept) - x);
    if (diff < best_diff) {
      best_diff = diff;
      best = i + 1;
    }
  }
  Timeline tl(dict.frame_class, dict.class_count());
  for (std::size_t i = 0; i < best; ++i)
    tl.replay_cut(tables.cuts[i].first.value(), tables.cuts[i].last.value());
  SkimLevel out;
  out.level = best == 0 ? 1 : (best <= tables.level2_cut_count ? 2 : 3);
  out.timeline = tl.frames();
  out.stored = stored_for_timeline(dict.frame_class, tables.levels[1].stored, out.timeline);
  return out;
}

}  // namespace t3dv
