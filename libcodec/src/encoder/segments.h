// Segments: maximal runs of consecutive frames with one class and one keyframe — the unit the
// encoder fits in order (each frame starts from the previous frame's fit).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "frame_coding.h"
#include "t3dv/dictionary.h"
#include "t3dv/status.h"

namespace t3dv::encoder_detail {

struct Segment {
  std::uint32_t first = 0, last = 0, key = 0;
  std::uint32_t size() const { return last - first + 1; }
};

inline std::vector<Segment> segments_of(const std::vector<std::uint32_t>& key_of,
                                        const Dictionary& dict) {
  std::vector<Segment> segs;
  for (std::uint32_t f = 0; f < key_of.size(); ++f) {
    if (f == 0 || key_of[f] != key_of[f - 1] || dict.frame_class[f] != dict.frame_class[f - 1])
      segs.push_back({f, f, key_of[f]});
    segs.back().last = f;
  }
  return segs;
}

/// How much of a frame's coding a FitSegments call does.
enum class Coding {
  kFull,     ///< fit, metric and residual layer
  kFitOnly,  ///< fit and the metric without residual (a trial judged by the fit alone)
  kFinish,   ///< the residual layer of frames that hold a kFitOnly result
};

/// Codes every segment (frames first..last against keyframe `key`) into out[first..last].
using FitSegments =
    std::function<Status(const std::vector<Segment>&, std::vector<FrameResult>&, Coding)>;

}  // namespace t3dv::encoder_detail
