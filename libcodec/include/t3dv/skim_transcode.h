// Skim transcoding (spec/dictionary.md §14): a .t3dv whose full timeline is one skim level's
// timeline (or the skim nearest a target ratio) of another, without re-encoding geometry.
// Keyframes (KFRM), skin bindings (SKIN) and textures (TEXR) are copied; transform and residual
// records are copied or, where the frames they refer to are cut, rewritten:
//   - an interpolated transform record whose anchors and every frame between them stay on the
//     output timeline keeps its kind (anchors renumbered; the interpolation parameter is then
//     unchanged); any other interpolated record is *materialised*: its transforms are computed
//     as the decoder computes them and quantised into a stored record (anchor a's step), so
//     that frame differs from the source decode by the quantisation of its rotations
//     (smallest-three, ≤ 2.5e-4 rad) and translations (≤ step/2 per component): each vertex by
//     at most √3/2·step + 2.5e-4·|x − pivot|;
//   - a predicted residual record whose base frame is on the output keeps its kind (base
//     renumbered); otherwise it is re-coded intra from the decoded integer residual (exact).
// Every other frame decodes byte-identically to its source frame (canonical bytes; a texture
// ordinal is renumbered when unused textures were dropped, the image being the same).
//
// Public API (installed with t3dv::codec; stable within a major version, docs/architecture.md
// "Public API and internals"). Threading: independent calls (different inputs or outputs) may run
// concurrently; the call itself is single-threaded.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv {

/// `level` of a summary for an explicit timeline.
inline constexpr std::uint32_t kExplicitTimeline = 0xFFFFFFFFu;

/// What to keep: exactly one of `level` (0..3, the stored skim table's timeline),
/// `target_ratio` (>= 1, finite: skim_for_target_ratio on the stored dictionary) and `timeline`
/// (any non-empty, strictly increasing list of source frames, e.g. a frame range) must be set.
struct SkimTranscodeOptions {
  std::optional<std::uint32_t> level;
  std::optional<double> target_ratio;
  std::optional<std::vector<FrameIndex>> timeline;
  DecoderLimits limits;  ///< for reading the input (the output respects the baseline profile)
};

/// What skim_transcode did.
struct SkimTranscodeSummary {
  /// The level asked for, that of the target-ratio skim (1..3), or kExplicitTimeline.
  std::uint32_t level = 0;
  std::uint32_t frames_in = 0;
  std::uint32_t frames_out = 0;
  double ratio = 1.0;                      ///< frames_in / frames_out
  std::uint32_t stored_frames = 0;         ///< output frames with a stored transform record
  std::uint32_t materialised_frames = 0;   ///< of those, interpolated in the input
  std::uint32_t residuals_made_intra = 0;  ///< predicted residuals re-coded intra
  std::uint32_t keyframes_in = 0, keyframes_out = 0;
  std::uint32_t textures_in = 0, textures_out = 0;
  std::uint64_t bytes_in = 0, bytes_out = 0;
  std::vector<FrameIndex> timeline;  ///< per output frame, its source frame
  std::vector<bool> materialised;    ///< per output frame
};

/// Reads `input`, writes `output` (atomically: on any error nothing appears under `output`).
/// The input must carry `dict` and `skim` chunks (both are rewritten for the output: classes
/// and labels kept, leaders moved to each class's first output frame, transitions and cycles
/// recomputed, skim levels recomputed on the output). Ancillary chunks of other types are not
/// copied. Errors: kInvalidArgument (options, an explicit timeline not increasing or out of
/// range, output naming the input file), kNotFound (no
/// input, no dict or skim chunk), and those of opening, reading and writing the files — each
/// message names the file.
Result<SkimTranscodeSummary> skim_transcode(const std::string& input, const std::string& output,
                                            const SkimTranscodeOptions& options);

}  // namespace t3dv
