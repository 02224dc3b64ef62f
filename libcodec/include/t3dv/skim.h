// Skim levels (paper §5.1, §6; spec/dictionary.md "Skim levels"). A skim level is a pair: the
// frames whose transforms are stored, and the timeline (source frames in output order) that
// playback outputs.
//   level 0: every frame stored, full timeline;
//   level 1: intraclass redundant frames not stored (recovered by interpolation), full timeline;
//   level 2: level 1 plus the cycle occurrences shorter than 2 s cut from the timeline;
//   level 3: level 2 plus the largest occurrences of the current timeline cut, greedily, until
//            a target ratio (classes of fewer than level3_min_class_seconds may vanish).
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: the free functions only read their
// arguments and are reentrant.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "t3dv/dictionary.h"

namespace t3dv {

/// One skim level.
struct SkimLevel {
  std::uint32_t level = 0;
  std::vector<FrameIndex> stored;    ///< increasing; frames with their own transforms
  std::vector<FrameIndex> timeline;  ///< increasing; frames output by playback
  /// total frames / timeline frames (the time compression).
  double ratio(std::uint32_t frame_count) const {
    return timeline.empty() ? 0.0 : double(frame_count) / double(timeline.size());
  }
};

/// The interpolation error of frame f when recovered from the stored frames a < f < b of the
/// same class run (the codec passes its real geometric error; the default is the oracle's
/// max(dissimilarity(a, f), dissimilarity(f, b))). Must return a finite value >= 0.
using InterpolationError = std::function<double(FrameIndex f, FrameIndex a, FrameIndex b)>;

struct SkimOptions {
  /// Level 1: a frame is dropped only when its interpolation error <= max_error.
  double max_error = 0.05;
  /// Level 1: at most this many consecutive frames are dropped (bounds seek cost and the
  /// O(gap^2) error checks). >= 0.
  std::uint32_t max_gap = 16;
  double short_cycle_seconds = 2.0;  ///< level 2 cuts occurrences with size < this * fps
  double target_ratio = 5.0;         ///< level 3 stops cutting once ratio >= target (> 1)
  /// Level 3: a class with at least this many seconds of frames (N_i >= seconds * fps) keeps at
  /// least one timeline frame; a smaller class (a transitional pose, P(c_i) << 1) may be cut
  /// away entirely. 0 keeps every class, as level 2 does. Finite, >= 0.
  double level3_min_class_seconds = 0.5;
  /// Level 3: cap on the cut search's work (timeline frames listed per round plus the runs
  /// inside every candidate tried); when it is reached, level 3 is the timeline reached so far
  /// and SkimTables::level3_truncated is set.
  std::uint64_t max_level3_work = std::uint64_t(1) << 28;
  /// Level 1 interpolates within maximal runs of equal values of this per-frame labelling
  /// instead of the class runs (the codec passes each frame's keyframe, whose runs lie inside
  /// class runs). Null: the class runs. Must have one entry per frame.
  const std::vector<ClusterIndex>* interpolation_runs = nullptr;
};

/// One applied cut: timeline frames strictly between first and last removed, the junction
/// frames first and last spliced.
struct SkimCut {
  FrameIndex first;
  FrameIndex last;
  std::uint32_t removed = 0;  ///< timeline frames removed by this cut
};

/// Every level plus the ordered cuts (the cuts of level 2, then those of level 3). Applying a
/// prefix of `cuts` in order (each removes the timeline frames strictly between its junctions)
/// reproduces the timeline after it.
struct SkimTables {
  std::vector<SkimLevel> levels;  ///< levels 0..3
  std::vector<SkimCut> cuts;
  std::uint32_t level2_cut_count = 0;  ///< cuts[0, level2_cut_count) make level 2
  std::uint64_t error_evaluations = 0;
  bool level3_truncated = false;  ///< the level-3 search stopped at max_level3_work
};

/// The level-1 stored set: per maximal class run, its first and last frames are stored; from a
/// stored frame a the next stored frame is the farthest b (b - a - 1 <= max_gap, within the run)
/// such that every frame f in (a, b) has error(f, a, b) <= max_error, so every dropped frame is
/// within max_error of its interpolation. Errors: kInvalidArgument on a negative or non-finite
/// error value.
Result<std::vector<FrameIndex>> level1_stored(const std::vector<ClusterIndex>& frame_class,
                                              const InterpolationError& error,
                                              const SkimOptions& options,
                                              std::uint64_t* evaluations = nullptr);

/// Computes levels 0..3 of a dictionary. `error` may be empty, then `oracle` gives the default
/// error (it must then be non-null). Errors: kInvalidArgument for bad options, a dictionary
/// without frames, or neither error nor oracle.
Result<SkimTables> compute_skims(const Dictionary& dict, const SkimOptions& options,
                                 const InterpolationError& error,
                                 const ShapeOracle* oracle = nullptr);

/// The stored frames a timeline needs: the level-1 stored frames on it, plus the two stored
/// neighbours (interpolation anchors) of every timeline frame not stored.
/// Precondition: level1 contains the first and last frame of every class run.
std::vector<FrameIndex> stored_for_timeline(const std::vector<ClusterIndex>& frame_class,
                                            const std::vector<FrameIndex>& level1,
                                            const std::vector<FrameIndex>& timeline);

/// The skim nearest a requested time compression x (>= 1): among the full timeline and the
/// timelines after each prefix of tables.cuts, the one with |ratio - x| smallest (ties: the
/// smaller ratio); its stored set as stored_for_timeline. `level` of the result is 3 when it
/// needs level-3 cuts, 2 for level-2 cuts only, else 1.
/// Errors: kInvalidArgument for x < 1 or non-finite, or tables without levels.
Result<SkimLevel> skim_for_target_ratio(const Dictionary& dict, const SkimTables& tables, double x);

}  // namespace t3dv
