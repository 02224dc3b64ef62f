// The content-based encoder (paper §5.1; docs/architecture.md "Data flow"): capture → per-frame
// aMRGs → topology dictionary → one keyframe per class (its most central frame) as Draco
// bitstreams with their textures and skin bindings → per-frame node transforms fitted to each
// frame's surface → an optional residual layer → a .t3dv file written atomically.
//
// Deterministic: the same capture and options give a byte-identical file for any thread count.
// labels.json is read only for labels (options.labels_path); nothing else depends on it.
//
// Public API (installed with t3dv::codec; stable within a major version, docs/architecture.md
// "Public API and internals"). EncoderOptions is the stable part; EncoderAdvancedOptions is not
// (its fields may change in any release). Threading: encode_capture parallelises internally (TBB,
// up to options.threads); its progress callback is serialised. Concurrent encodes are not tested.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv {

inline constexpr int kMinQuality = 0;
inline constexpr int kMaxQuality = 9;
inline constexpr int kDefaultQuality = 5;

/// The encoder's research and tuning parameters: UNSTABLE. Their names, defaults and meaning
/// may change in any release (each changes the output bytes); the defaults are what
/// `t3dv encode` uses and what the README's figures were measured with. Set only what a study
/// needs, and expect to revisit it on upgrade. Every field is checked by encode_capture
/// (kInvalidArgument when out of range).
struct EncoderAdvancedOptions {
  /// Residual records between two intra records of a run (random access reads at most this
  /// many records back). >= 1.
  std::uint32_t intra_period = 8;
  /// Level-1 interpolation error bound, mm (`t3dv encode --max-interpolation-error`): a frame is
  /// not stored only when interpolating its transforms moves the sampled vertices by at most
  /// this (RMS) from its own fit. (RMS, not max: independent per-frame fits jitter by about a
  /// millimetre at the extremities.)
  double max_interpolation_error_mm = 4.0;
  /// Frames whose fit (before residuals) stays below this metric PSNR — or 6 dB below the
  /// capture's median fit, when that is lower — with their class's keyframe are re-fitted against
  /// the neighbouring segments' keyframes, then against a keyframe of their own, for up to
  /// refine_rounds rounds.
  double min_fit_psnr_db = 50.0;
  int refine_rounds = 2;
  /// λ of the keyframe merge (EncoderOptions::merge_rounds), bytes per dB per frame; 0 = from
  /// the quality: 2000 · 2^(q/2.5) (the slope of the codec's rate–distortion curve grows with
  /// quality: ~2 kB/dB/frame near q0, over 10 kB near q9 on the sample).
  double merge_bytes_per_db_frame = 0;
  /// The tail guard (after merging; `t3dv encode --tail-margin`, `--tail-rounds`): while more
  /// than tail_share of the frames score more than tail_margin_db under the mean PSNR, their
  /// runs are re-fitted against the neighbouring segments' keyframes, then against new
  /// keyframes — as few as a greedy cover predicts by SIM within tau, as many as the excess
  /// needs — for up to tail_rounds rounds (the worst frames are what a viewer sees; the target
  /// is a 5th percentile within 5 dB of the mean). tail_rounds = 0 turns it off; -1 (the
  /// default) is 3 rounds with residuals (quality >= 1) and off in paper mode, whose point is
  /// the fewest bytes (on the sample the guard costs paper mode 45 % more bytes, all of them
  /// keyframes for frames of crossing legs).
  double tail_margin_db = 4.75;
  double tail_share = 0.045;
  int tail_rounds = -1;
  /// Keyframe bitstreams: 11-bit positions and 10-bit UVs (Draco's defaults: qp 11 ≈ 0.9 mm
  /// over a 1.8 m body, corrected further by the residual layer), compression level 7.
  int keyframe_position_bits = 11;     ///< 1..30
  int keyframe_uv_bits = 10;           ///< >= 10
  int keyframe_compression_level = 7;  ///< 0..10 (speed = 10 − level)
  float translation_step = 2e-5f;      ///< metres per translation unit
  /// Qualities at or above this (`t3dv encode --subdivision-quality`) subdivide the residual
  /// layer once (spec/reconstruction.md §4.1) where that makes the frame better (a per-frame
  /// guard), with midpoint residuals of step midpoint_step_factor × residual_step_mm(quality).
  /// Above kMaxQuality: never.
  int subdivision_quality = 8;
  double midpoint_step_factor = 2.0;
  std::uint32_t psnr_samples = 8;  ///< frames decoded back and measured for the summary
  /// After the tail guard (quality >= 1), each keyframe serving at most coarse_keyframe_frames
  /// frames is tried again simplified at coarse_keyframe_factor × its simplification bound
  /// (keyframe_error_mm) and kept where the keyframe merge's rate–distortion rule prefers it.
  /// Such a keyframe is exact at its own frame, far above the capture's mean; a coarser one
  /// trades that margin for ~30 % of its bytes (bench/README.md, "Coarser keyframes where they
  /// serve few frames"). A factor <= 1 or 0 frames: off.
  double coarse_keyframe_factor = 2.0;       ///< [0, 100]
  std::uint32_t coarse_keyframe_frames = 3;  ///< keyframes serving more frames are not tried
  /// Format 2.0 (spec/t3dv-format-2.md; `t3dv encode --derive-keyframes`): after the
  /// tail guard, each keyframe is tried derived from the keyframe before its first run (that
  /// keyframe skinned to its pose plus a displacement of step derive_step_mm, instead of a
  /// Draco mesh and a skin binding) and kept where the merge's rate–distortion rule prefers
  /// it. A file with a derived keyframe is format 2.0, which 1.0 players do not read.
  bool derive_keyframes = false;
  double derive_step_mm = 1.0;  ///< (0, 1000]
};

/// What an encode does: the stable settings (each is a `t3dv encode` option of the same name).
/// Defaults are `t3dv encode`'s.
struct EncoderOptions {
  double tau = 0.1;  ///< topology-class threshold, in (0, 1] (`--tau`)
  int levels = 4;    ///< Reeb levels R (analysis), 1..5 (`--levels`)
  /// kMinQuality..kMaxQuality (`--quality`). 0 = the paper's mode (keyframes + node transforms
  /// only); 1..9 = with a residual layer of step residual_step_mm(quality).
  int quality = kDefaultQuality;
  int store_level = 0;        ///< 0: every frame stores transforms; 1: the skim level-1 set
  bool faststart = false;     ///< index before the data (`--faststart`)
  std::string analysis_path;  ///< a .t3da of this capture to reuse (hashes are checked)
  std::string labels_path;    ///< labels.json to annotate classes with (optional)
  int threads = 0;            ///< 0 = all cores; the output does not depend on it
  /// Rate–distortion keyframe merging (after refinement; `--merge-rounds`): a keyframe's
  /// segments are re-fitted with the keyframe their temporal neighbours use most, and the
  /// change is adopted when the bytes saved (its KFRM + SKIN, and the change in residual bytes)
  /// exceed λ (advanced.merge_bytes_per_db_frame) × the PSNR lost, summed over its frames, and
  /// no frame falls below the refinement bound. Up to merge_rounds rounds; 0 turns merging off.
  int merge_rounds = 2;
  /// Keyframe simplification bound, mm (`--keyframe-error`): a keyframe's mesh is simplified by
  /// edge collapses while its surface stays within this distance of the frame's (UV seams and
  /// borders kept). Every vertex costs the keyframe's Draco bits, its skin binding and a
  /// residual value in each frame it serves, so a vertex is kept only where dropping it moves
  /// the surface by more than the coding already allows. −1 (the default): half the residual
  /// step (the residual layer's own quantisation error), in paper mode that of quality 1
  /// (2 mm); 0 keeps every vertex.
  double keyframe_error_mm = -1;
  /// Called with a stage name, items done and total; calls are serialised but may come from
  /// worker threads.
  std::function<void(const std::string& stage, std::size_t done, std::size_t total)> progress;
  /// Research and tuning parameters (unstable; see EncoderAdvancedOptions).
  EncoderAdvancedOptions advanced;
};

/// Residual quantisation step of a quality level, in mm: 4 · 2^(−(q−1)/2) (q = 1 → 4 mm,
/// q = 5 → 1 mm, q = 9 → 0.25 mm). Precondition: 1 <= q <= 9.
double residual_step_mm(int quality);

/// Whether an encode with these options may write subdivided residual records.
inline bool uses_subdivision(const EncoderOptions& o) {
  return o.quality > 0 && o.quality >= o.advanced.subdivision_quality;
}

struct EncodeSummary {
  std::uint32_t frame_count = 0;
  std::uint32_t class_count = 0;
  std::uint32_t keyframe_count = 0;
  std::uint32_t derived_keyframe_count = 0;  ///< of keyframe_count, KDRV (format 2.0)
  std::uint32_t stored_frames = 0;
  std::uint32_t residual_frames = 0;  ///< frames with a residual record
  std::uint64_t file_bytes = 0;
  std::uint64_t texture_bytes = 0;
  std::map<std::string, std::uint64_t> chunk_bytes;  ///< payload bytes per chunk type
  std::vector<double> fit_error_mm;  ///< per stored frame: mean distance of the skinned keyframe
                                     ///< to the frame's surface, mm
  /// Per frame: the metric PSNR of the decoded frame against its source, measured while
  /// encoding (NaN for frames that are interpolated, whose output is not known then).
  std::vector<double> psnr_db;
  /// Per frame: the same without its residual record (the skinned keyframe alone; equal to
  /// psnr_db for a frame without one). The encoder keeps a residual only where it makes the
  /// frame better, so psnr_db >= this on every stored frame.
  std::vector<double> psnr_without_residual_db;
  /// (frame, PSNR dB vs the source frame) of the sampled frames; mean over them.
  std::vector<std::pair<std::uint32_t, double>> sampled_psnr;
  double sampled_psnr_db = 0;
};

/// Encodes a capture into `out_path`. Nothing appears under out_path unless the whole encode
/// succeeds. Errors: kInvalidArgument (bad options, a .t3da that does not match the capture,
/// labels with the wrong frame count, frames in mixed units), the read errors of the frames
/// and textures (naming the file), kLimitExceeded (a frame beyond the baseline profile),
/// kIoError.
Result<EncodeSummary> encode_capture(const Capture& capture, const std::string& out_path,
                                     const EncoderOptions& options);

}  // namespace t3dv
