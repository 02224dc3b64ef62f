// Skim levels 0–3 (§5.1, §6; spec/dictionary.md "Skim levels").
#include "t3dv/skim.h"

#include <algorithm>
#include <cmath>
#include <numeric>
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

Status check_options(const SkimOptions& o) {
  if (!std::isfinite(o.max_error) || o.max_error < 0)
    return invalid_argument("skim max_error must be a finite number >= 0");
  if (!std::isfinite(o.short_cycle_seconds) || o.short_cycle_seconds < 0)
    return invalid_argument("skim short_cycle_seconds must be a finite number >= 0");
  if (!std::isfinite(o.target_ratio) || o.target_ratio < 1)
    return invalid_argument("skim target_ratio must be a finite number >= 1");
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
  std::vector<std::uint32_t> short_ids, all_ids(occ.size());
  std::iota(all_ids.begin(), all_ids.end(), 0u);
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

  // Level 3: largest first (ties: earliest) until the target ratio. The first pass skips a cut
  // that would overshoot the target (keep fewer than floor(n / target) frames), so that one huge
  // occurrence does not swallow the video; if the target is still not reached, a second pass in
  // the same order allows overshooting cuts and stops at the first that reaches it.
  std::stable_sort(all_ids.begin(), all_ids.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return occ[x].size > occ[y].size; });
  const auto min_kept = static_cast<std::uint32_t>(std::floor(double(n) / options.target_ratio));
  auto reached = [&] { return double(n) >= options.target_ratio * double(tl.kept()); };
  for (int pass = 0; pass < 2 && !reached(); ++pass) {
    for (std::uint32_t i : all_ids) {
      if (reached()) break;
      const std::uint32_t budget =
          pass == 0 ? tl.kept() - std::min(tl.kept(), min_kept) : 0xFFFFFFFFu;
      const std::uint32_t r = tl.try_cut(occ[i].first.value(), occ[i].last.value(), budget);
      if (r) tables.cuts.push_back({occ[i].first, occ[i].last, r});
    }
  }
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
    (void)tl.try_cut(tables.cuts[i].first.value(), tables.cuts[i].last.value());
  SkimLevel out;
  out.level = best == 0 ? 1 : (best <= tables.level2_cut_count ? 2 : 3);
  out.timeline = tl.frames();
  out.stored = stored_for_timeline(dict.frame_class, tables.levels[1].stored, out.timeline);
  return out;
}

}  // namespace t3dv
