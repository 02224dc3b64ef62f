// Segment trials: where a keyframe serves some frames badly, the encoder re-fits those runs
// against other keyframes (a neighbouring segment's, at no byte cost, or a new one of their own)
// and keeps what measures better. Two passes use them: refinement (frames the class keyframe
// cannot reach) and the tail guard (frames far under the capture's mean).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "segments.h"

namespace t3dv::encoder_detail {

/// Which PSNR a pass judges frames by: the fit alone (what the keyframe can reach) or what the
/// decoder outputs (residual included).
enum class Measure { kFit, kOutput };

/// The frame's PSNR by `m`, capped at 100 dB (an exact frame is not worth infinitely more).
double frame_psnr(const FrameResult& r, Measure m);

/// The frames of one encoder state: the class of each frame, the keyframe serving it, and its
/// coded result. Trials change key_of and frames together.
struct Assignment {
  const Dictionary& dict;
  std::vector<std::uint32_t>& key_of;
  std::vector<FrameResult>& frames;
};

/// Maximal runs of consecutive frames of one class and keyframe scoring below `bound`.
std::vector<Segment> frames_below(const Assignment& a, double bound, Measure m);

std::size_t frames_in(const std::vector<Segment>& segments);

/// Fits `trials` (disjoint segments, each with a candidate keyframe) and adopts each whose mean
/// PSNR beats the current assignment by at least 0.5 dB. Returns the number adopted.
Result<std::size_t> try_segments(Assignment& a, const std::vector<Segment>& trials,
                                 const FitSegments& fit, Measure m);

/// Re-fits the runs below `bound` with the keyframe of the segment before them, then (runs
/// found again) of the segment after them: one side at a time, so a pass's trials are disjoint.
Status try_neighbour_keyframes(Assignment& a, double bound, Measure m, const FitSegments& fit);

/// Makes a keyframe of the given frame and returns its index (appended to the keyframe list).
using NewKeyframe = std::function<Result<std::uint32_t>(FrameIndex)>;

/// Gives each segment a keyframe of its own (its middle frame) and keeps those that win.
/// Keyframes that lose stay in the list unused (compact them afterwards).
Result<std::size_t> try_own_keyframes(Assignment& a, const std::vector<Segment>& segments,
                                      Measure m, const NewKeyframe& new_keyframe,
                                      const FitSegments& fit);

/// How unlike two frames' shapes are (the dictionary's SIM dissimilarity), and the radius
/// within which one keyframe is expected to serve both. Without a function every run is its own.
struct ShapeDistance {
  std::function<double(FrameIndex, FrameIndex)> dissimilarity;
  double radius = 0;
};

/// One new keyframe (the frame `centre`) and the runs it is tried on.
struct TailGroup {
  FrameIndex centre;
  std::vector<Segment> runs;
};

/// The keyframes the tail guard adds: a greedy cover of the bad runs. Candidates are the runs'
/// middle frames; a candidate covers the runs whose middle frame is within the radius of it; the
/// candidate covering the most frames not yet covered is taken first (ties: the longer own run,
/// then the earliest) until the groups hold the frames beyond `allowed`. One keyframe can lift
/// many runs (a gait passes the same hard pose every cycle), so this spends the fewest
/// keyframes the shape distance predicts. Groups come in frame order of their centres; runs in
/// a group in frame order.
std::vector<TailGroup> cover_tail_runs(const std::vector<Segment>& bad, std::size_t allowed,
                                       const ShapeDistance& distance = {});

struct TailOptions {
  double margin_db = 4.75;  ///< frames more than this under the mean PSNR are the tail
  double share = 0.045;     ///< at most this share of the frames may stay in it
  int rounds = 3;
};

/// The tail guard: while more than `share` of the frames score more than `margin_db` under the
/// mean output PSNR, tries the neighbouring keyframes for those runs, then the new keyframes
/// cover_tail_runs picks; stops early when a round adopts nothing.
/// `on_round(round, frames)` reports progress. Returns the number of completed rounds (a round
/// completes when it adopts a keyframe of the frames' own).
Result<int> lift_tail(Assignment& a, const TailOptions& options, const NewKeyframe& new_keyframe,
                      const FitSegments& fit, const ShapeDistance& distance,
                      const std::function<void(int, std::size_t)>& on_round = {});

}  // namespace t3dv::encoder_detail
