// SynthCapture's state (shared by the in-memory generator and the capture writer).
#pragma once

#include <string>
#include <vector>

#include "t3dv/internal/synth.h"
#include "timeline.h"

namespace t3dv {

struct SynthCapture::Impl {
  SynthOptions options;
  synth::Timeline timeline;
  std::vector<SynthSegment> segments;
  std::vector<std::uint32_t> frame_segment;  ///< per frame, index into segments
  double spacing = 0.02;
  int name_digits = 5;
};

}  // namespace t3dv
