#include "keyframe_merge.h"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "t3dv/internal/codec_payloads.h"

namespace t3dv::encoder_detail {

namespace {

double capped(double psnr) {
  return std::min(psnr, 100.0);  // identical frames score +inf
}

struct Candidate {
  std::uint32_t key = 0, into = 0;
  std::vector<Segment> trials;
  double gain = 0;
};

}  // namespace

Result<std::size_t> merge_keyframes(const Dictionary& dict,
                                    const std::vector<EncodedKeyframe>& keyframes,
                                    std::vector<std::uint32_t>& key_of,
                                    std::vector<FrameResult>& frames, const FitSegments& fit,
                                    const MergeOptions& o) {
  if (!(o.bytes_per_db_frame > 0)) return invalid_argument("merge: bytes per dB must be > 0");
  const std::uint32_t n = std::uint32_t(key_of.size());
  const std::size_t nk = keyframes.size();
  std::size_t merged = 0;
  std::vector<bool> removed(nk, false);
  // Trials already fitted and rejected: fits are deterministic, so the same segments against
  // the same keyframe would be rejected again.
  std::set<std::tuple<std::uint32_t, std::uint32_t, std::vector<std::uint32_t>>> rejected;
  auto signature = [](const Candidate& c) {
    std::vector<std::uint32_t> bounds;
    for (const Segment& s : c.trials) bounds.insert(bounds.end(), {s.first, s.last});
    return std::make_tuple(c.key, c.into, bounds);
  };
  for (int round = 0; round < o.rounds; ++round) {
    const std::vector<Segment> segs = segments_of(key_of, dict);
    std::vector<std::uint32_t> users(nk, 0);
    for (std::uint32_t k : key_of) ++users[k];
    // Each keyframe's most used neighbour keyframe (votes: the neighbouring segments' sizes).
    std::vector<std::map<std::uint32_t, std::uint32_t>> votes(nk);
    for (std::size_t s = 0; s < segs.size(); ++s) {
      if (s > 0 && segs[s - 1].key != segs[s].key)
        votes[segs[s].key][segs[s - 1].key] += segs[s - 1].size();
      if (s + 1 < segs.size() && segs[s + 1].key != segs[s].key)
        votes[segs[s].key][segs[s + 1].key] += segs[s + 1].size();
    }
    std::vector<Candidate> cands;
    std::vector<Segment> trials;
    for (std::uint32_t k = 0; k < nk; ++k) {
      if (users[k] == 0 || votes[k].empty()) continue;
      const double key_bytes = double(keyframes[k].stored_bytes());
      // A merge that cannot pay for 1 dB per frame is not worth its trial fit (the losses
      // measured on the sample are several dB per frame wherever a merge is refused).
      if (key_bytes / double(users[k]) < o.bytes_per_db_frame) continue;
      Candidate c;
      c.key = k;
      std::uint32_t best = 0;
      for (const auto& [g, count] : votes[k])
        if (count > best) best = count, c.into = g;
      for (const Segment& s : segs)
        if (s.key == k) c.trials.push_back({s.first, s.last, c.into});
      if (rejected.count(signature(c))) continue;
      trials.insert(trials.end(), c.trials.begin(), c.trials.end());
      cands.push_back(std::move(c));
    }
    if (cands.empty()) break;
    std::vector<FrameResult> out(n);
    T3DV_RETURN_IF_ERROR(fit(trials, out, Coding::kFull));
    for (Candidate& c : cands) {
      double bytes_before = double(keyframes[c.key].stored_bytes());
      double bytes_after = 0, db_loss = 0;
      bool breaks_bound = false;
      for (const Segment& s : c.trials) {
        for (std::uint32_t f = s.first; f <= s.last; ++f) {
          bytes_before += intra_residual_bytes(frames[f]);
          bytes_after += intra_residual_bytes(out[f]);
          db_loss += capped(frames[f].psnr_db) - capped(out[f].psnr_db);
          // Below the bound a frame may not lose anything; above it, not fall under it.
          const double floor = std::min(o.min_psnr_db, frames[f].psnr_db);
          if (out[f].psnr_db < floor) breaks_bound = true;
        }
      }
      c.gain = breaks_bound ? -1.0 : (bytes_before - bytes_after) - o.bytes_per_db_frame * db_loss;
    }
    std::stable_sort(cands.begin(), cands.end(),
                     [](const Candidate& a, const Candidate& b) { return a.gain > b.gain; });
    // A keyframe that receives frames stays; one that gives its frames away receives none.
    std::vector<bool> target(nk, false);
    std::size_t adopted = 0;
    for (const Candidate& c : cands) {
      if (!(c.gain > 0)) rejected.insert(signature(c));
      if (!(c.gain > 0) || target[c.key] || removed[c.into]) continue;
      target[c.into] = true;
      removed[c.key] = true;
      for (const Segment& s : c.trials)
        for (std::uint32_t f = s.first; f <= s.last; ++f) {
          frames[f] = std::move(out[f]);
          key_of[f] = c.into;
        }
      ++adopted;
    }
    merged += adopted;
    if (adopted == 0) break;
  }
  return merged;
}

}  // namespace t3dv::encoder_detail
