// The residual chain of spec/reconstruction.md §4, walked once for the decoder and for
// skim_transcode (which turns a predicted record whose base was cut into an intra record with
// the same integers): a frame's residual is its record's values plus, for a predicted record,
// the decoded residual of its base frame, back to an intra record.
#pragma once

#include <cstdint>
#include <vector>

#include "t3dv/container.h"

namespace t3dv {

/// One frame's decoded residual, and the cache of the last chain walked: chains run forward, so
/// the next frame usually predicts from this one and its walk stops here.
struct DecodedResidual {
  FrameIndex frame;  ///< whose residual this holds; invalid: none (or a walk failed)
  float step = 0;    ///< the chain's step (the same in every record of a chain)
  std::vector<std::int32_t> values;  ///< per keyframe vertex, units of `step`
  /// Frame `frame`'s own subdivision block (spec §4.1; never predicted, so only the frame's own
  /// record's: the bases' blocks are released as the walk reads them).
  std::uint8_t subdivision = 0;
  float midpoint_step = 0;
  std::vector<std::int32_t> midpoints;
};

/// Decodes frame i's residual into `r`, reusing r's previous frame when the chain reaches it
/// (and doing nothing when r already holds frame i). Precondition: frame i has a residual
/// record. `vertices` and `max_midpoints` are those of frame i's keyframe (the record parser's
/// bounds). Errors: the record's parse errors with the frame named, kCorrupt for a chain that
/// leaves the keyframe, a base that does not precede its frame, steps that differ, an intra
/// frame other than the index's, an accumulated value outside ±kResidualMaxUnits. On error `r`
/// holds no frame.
Status decode_residual_chain(const ContainerReader& reader, FrameIndex i, std::uint32_t vertices,
                             std::uint64_t max_midpoints, DecodedResidual& r);

}  // namespace t3dv
