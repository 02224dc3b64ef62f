#include "segment_trials.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace t3dv::encoder_detail {

double frame_psnr(const FrameResult& r, Measure m) {
  return std::min(m == Measure::kFit ? r.psnr_without_residual_db : r.psnr_db, 100.0);
}

namespace {
double mean_psnr(const std::vector<FrameResult>& r, const Segment& s, Measure m) {
  double sum = 0;
  for (std::uint32_t f = s.first; f <= s.last; ++f) sum += frame_psnr(r[f], m);
  return sum / double(s.size());
}
}  // namespace

std::vector<Segment> frames_below(const Assignment& a, double bound, Measure m) {
  std::vector<Segment> bad;
  for (std::uint32_t f = 0; f < a.key_of.size(); ++f) {
    if (!(frame_psnr(a.frames[f], m) < bound)) continue;
    if (!bad.empty() && bad.back().last + 1 == f && bad.back().key == a.key_of[f] &&
        a.dict.frame_class[f] == a.dict.frame_class[f - 1]) {
      bad.back().last = f;
    } else {
      bad.push_back({f, f, a.key_of[f]});
    }
  }
  return bad;
}

std::size_t frames_in(const std::vector<Segment>& segments) {
  std::size_t frames = 0;
  for (const Segment& s : segments) frames += s.size();
  return frames;
}

Result<std::size_t> try_segments(Assignment& a, const std::vector<Segment>& trials,
                                 const FitSegments& fit, Measure m) {
  if (trials.empty()) return std::size_t(0);
  std::vector<FrameResult> out(a.frames.size());
  // Judged by the fit alone, a trial needs no residual: only the runs adopted get theirs.
  T3DV_RETURN_IF_ERROR(fit(trials, out, m == Measure::kFit ? Coding::kFitOnly : Coding::kFull));
  std::vector<Segment> adopted;
  for (const Segment& t : trials) {
    if (mean_psnr(out, t, m) < mean_psnr(a.frames, t, m) + 0.5) continue;
    for (std::uint32_t f = t.first; f <= t.last; ++f) {
      a.frames[f] = std::move(out[f]);
      a.key_of[f] = t.key;
    }
    adopted.push_back(t);
  }
  if (m == Measure::kFit && !adopted.empty())
    T3DV_RETURN_IF_ERROR(fit(adopted, a.frames, Coding::kFinish));
  return adopted.size();
}

Status try_neighbour_keyframes(Assignment& a, double bound, Measure m, const FitSegments& fit) {
  const std::uint32_t n = std::uint32_t(a.key_of.size());
  for (int side = 0; side < 2; ++side) {
    std::vector<Segment> trials;
    for (const Segment& s : frames_below(a, bound, m)) {
      const std::uint32_t g = side == 0 ? (s.first > 0 ? s.first - 1 : n) : s.last + 1;
      if (g < n && a.key_of[g] != s.key) trials.push_back({s.first, s.last, a.key_of[g]});
    }
    T3DV_RETURN_IF_ERROR(try_segments(a, trials, fit, m).status());
  }
  return {};
}

Result<std::size_t> try_own_keyframes(Assignment& a, const std::vector<Segment>& segments,
                                      Measure m, const NewKeyframe& new_keyframe,
                                      const FitSegments& fit) {
  std::vector<Segment> trials;
  for (const Segment& s : segments) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t key, new_keyframe(FrameIndex((s.first + s.last) / 2)));
    trials.push_back({s.first, s.last, key});
  }
  return try_segments(a, trials, fit, m);
}

std::vector<TailGroup> cover_tail_runs(const std::vector<Segment>& bad, std::size_t allowed,
                                       const ShapeDistance& distance) {
  const std::size_t count = frames_in(bad);
  auto mid = [](const Segment& s) { return FrameIndex((s.first + s.last) / 2); };
  // covers[c]: the runs candidate c (run c's middle frame) is expected to serve.
  std::vector<std::vector<std::size_t>> covers(bad.size());
  for (std::size_t c = 0; c < bad.size(); ++c)
    for (std::size_t r = 0; r < bad.size(); ++r)
      if (r == c || (distance.dissimilarity &&
                     distance.dissimilarity(mid(bad[c]), mid(bad[r])) <= distance.radius))
        covers[c].push_back(r);
  std::vector<bool> covered(bad.size(), false), taken(bad.size(), false);
  std::vector<TailGroup> groups;
  std::size_t lifted = 0;
  while (count > allowed + lifted) {
    std::size_t best = bad.size(), best_frames = 0;
    for (std::size_t c = 0; c < bad.size(); ++c) {
      if (taken[c]) continue;
      std::size_t frames = 0;
      for (std::size_t r : covers[c])
        if (!covered[r]) frames += bad[r].size();
      if (frames == 0) continue;
      if (best == bad.size() || frames > best_frames ||
          (frames == best_frames && bad[c].size() > bad[best].size())) {
        best = c;
        best_frames = frames;
      }
    }
    if (best == bad.size()) break;
    taken[best] = true;
    TailGroup g{mid(bad[best]), {}};
    for (std::size_t r : covers[best])
      if (!covered[r]) {
        covered[r] = true;
        g.runs.push_back(bad[r]);
      }
    lifted += best_frames;
    groups.push_back(std::move(g));
  }
  std::sort(groups.begin(), groups.end(),
            [](const TailGroup& x, const TailGroup& y) { return x.centre < y.centre; });
  return groups;
}

Result<int> lift_tail(Assignment& a, const TailOptions& o, const NewKeyframe& new_keyframe,
                      const FitSegments& fit, const ShapeDistance& distance,
                      const std::function<void(int, std::size_t)>& on_round) {
  const std::size_t n = a.frames.size();
  if (n == 0) return 0;
  const std::size_t allowed = std::size_t(std::floor(o.share * double(n)));
  // SIM's prediction that one keyframe serves several hard runs is checked: once most shared
  // trials fail (poses where rigid skinning breaks are served only by their own frames), later
  // rounds give every run its own keyframe.
  ShapeDistance shapes = distance;
  int round = 0;
  for (; round < o.rounds; ++round) {
    double sum = 0;
    for (const FrameResult& r : a.frames) sum += frame_psnr(r, Measure::kOutput);
    const double bound = sum / double(n) - o.margin_db;
    if (frames_in(frames_below(a, bound, Measure::kOutput)) <= allowed) break;
    if (on_round) on_round(round, frames_in(frames_below(a, bound, Measure::kOutput)));
    T3DV_RETURN_IF_ERROR(try_neighbour_keyframes(a, bound, Measure::kOutput, fit));
    const std::vector<TailGroup> groups =
        cover_tail_runs(frames_below(a, bound, Measure::kOutput), allowed, shapes);
    if (groups.empty()) break;
    std::vector<Segment> trials;
    std::vector<std::pair<FrameIndex, std::uint32_t>> made;  // (centre, keyframe)
    for (const TailGroup& g : groups) {
      T3DV_ASSIGN_OR_RETURN(std::uint32_t key, new_keyframe(g.centre));
      made.push_back({g.centre, key});
      for (Segment s : g.runs) {
        s.key = key;
        trials.push_back(s);
      }
    }
    std::sort(trials.begin(), trials.end(),
              [](const Segment& x, const Segment& y) { return x.first < y.first; });
    T3DV_ASSIGN_OR_RETURN(std::size_t adopted, try_segments(a, trials, fit, Measure::kOutput));
    std::size_t shared = 0, shared_adopted = 0;
    for (const Segment& t : trials) {
      const bool own = std::any_of(made.begin(), made.end(), [&](const auto& m) {
        return m.second == t.key && t.first <= m.first.value() && m.first.value() <= t.last;
      });
      if (own) continue;
      ++shared;
      if (a.key_of[t.first] == t.key) ++shared_adopted;
    }
    // SIM only predicts: the runs still bad (not served by a new keyframe) get one more trial,
    // with the most similar of this round's new keyframes they have not been fitted against.
    if (shapes.dissimilarity && made.size() > 1) {
      std::vector<Segment> retry;
      for (const Segment& s : frames_below(a, bound, Measure::kOutput)) {
        std::uint32_t tried = s.key;
        for (const Segment& t : trials)
          if (t.first <= s.first && s.first <= t.last) tried = t.key;
        const FrameIndex mid((s.first + s.last) / 2);
        double best = std::numeric_limits<double>::infinity();
        std::uint32_t best_key = s.key;
        bool is_new = false;
        for (const auto& [centre, key] : made) {
          if (key == s.key) is_new = true;
          if (key == tried) continue;
          const double d = shapes.dissimilarity(mid, centre);
          if (d < best) best = d, best_key = key;
        }
        if (!is_new && best_key != s.key) retry.push_back({s.first, s.last, best_key});
      }
      T3DV_ASSIGN_OR_RETURN(std::size_t more, try_segments(a, retry, fit, Measure::kOutput));
      adopted += more;
      shared += retry.size();
      shared_adopted += more;
    }
    if (2 * shared_adopted < shared) shapes = ShapeDistance{};
    if (adopted == 0) break;
  }
  return round;
}

}  // namespace t3dv::encoder_detail
