// Rate–distortion keyframe merging: a keyframe costs tens of kilobytes, so a class with few
// frames may be cheaper served by a neighbouring segment's keyframe at a slightly lower
// quality. The classes stay as they are (skims, labels); only the keyframe assignment changes.
#pragma once

#include <cstdint>
#include <vector>

#include "keyframes.h"
#include "segments.h"

namespace t3dv::encoder_detail {

struct MergeOptions {
  /// Bytes one dB of PSNR on one frame is worth (the Lagrangian λ of J = R + λ·D, D in
  /// dB·frames). > 0.
  double bytes_per_db_frame = 2000;
  /// A merge may not take a frame below this PSNR, nor lower a frame already below it.
  double min_psnr_db = 50;
  int rounds = 2;
};

/// For each keyframe, refits all its segments with the keyframe its segments' temporal
/// neighbours use most, and adopts the change, greedily by decreasing gain, when
///   (B_k + Σ residual bytes before) − (Σ residual bytes after) > λ · Σ (PSNR before − after)
/// (B_k: the keyframe's KFRM + SKIN bytes; residual bytes estimated as intra records), no frame
/// ends below min(min_psnr_db, its PSNR before), and within a round no keyframe both gives and
/// receives frames. Returns the number of keyframes left unused (compact them afterwards).
Result<std::size_t> merge_keyframes(const Dictionary& dict,
                                    const std::vector<EncodedKeyframe>& keyframes,
                                    std::vector<std::uint32_t>& key_of,
                                    std::vector<FrameResult>& frames, const FitSegments& fit,
                                    const MergeOptions& options);

}  // namespace t3dv::encoder_detail
