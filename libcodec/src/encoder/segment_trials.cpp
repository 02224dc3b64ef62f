#include "segment_trials.h"

#include <algorithm>
#include <cmath>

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
  T3DV_RETURN_IF_ERROR(fit(trials, out));
  std::size_t adopted = 0;
  for (const Segment& t : trials) {
    if (mean_psnr(out, t, m) < mean_psnr(a.frames, t, m) + 0.5) continue;
    for (std::uint32_t f = t.first; f <= t.last; ++f) {
      a.frames[f] = std::move(out[f]);
      a.key_of[f] = t.key;
    }
    ++adopted;
  }
  return adopted;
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

std::vector<Segment> select_tail_runs(std::vector<Segment> bad, std::size_t allowed) {
  const std::size_t count = frames_in(bad);
  std::stable_sort(bad.begin(), bad.end(),
                   [](const Segment& x, const Segment& y) { return x.size() > y.size(); });
  std::vector<Segment> chosen;
  std::size_t covered = 0;
  for (const Segment& s : bad) {
    if (count <= allowed + covered) break;
    chosen.push_back(s);
    covered += s.size();
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const Segment& x, const Segment& y) { return x.first < y.first; });
  return chosen;
}

Result<int> lift_tail(Assignment& a, const TailOptions& o, const NewKeyframe& new_keyframe,
                      const FitSegments& fit,
                      const std::function<void(int, std::size_t)>& on_round) {
  const std::size_t n = a.frames.size();
  if (n == 0) return 0;
  const std::size_t allowed = std::size_t(std::floor(o.share * double(n)));
  int round = 0;
  for (; round < o.rounds; ++round) {
    double sum = 0;
    for (const FrameResult& r : a.frames) sum += frame_psnr(r, Measure::kOutput);
    const double bound = sum / double(n) - o.margin_db;
    if (frames_in(frames_below(a, bound, Measure::kOutput)) <= allowed) break;
    if (on_round) on_round(round, frames_in(frames_below(a, bound, Measure::kOutput)));
    T3DV_RETURN_IF_ERROR(try_neighbour_keyframes(a, bound, Measure::kOutput, fit));
    const std::vector<Segment> chosen =
        select_tail_runs(frames_below(a, bound, Measure::kOutput), allowed);
    if (chosen.empty()) break;
    T3DV_ASSIGN_OR_RETURN(std::size_t adopted,
                          try_own_keyframes(a, chosen, Measure::kOutput, new_keyframe, fit));
    if (adopted == 0) break;
  }
  return round;
}

}  // namespace t3dv::encoder_detail
