// The motion script: parsing, the built-in script, the seed's shuffle and retiming, and the
// layout of the actions over the frames (looping the script when it is shorter).
#pragma once

#include <string>
#include <vector>

#include "actions.h"
#include "t3dv/status.h"

namespace t3dv::synth {

struct ScriptEntry {
  Action action = Action::kStand;
  double seconds = 1.0;
  ActionParams params;
};

/// Parses the script text; `name` (the file path) prefixes errors as "name:line: ...".
Result<std::vector<ScriptEntry>> parse_script(const std::string& text, const std::string& name);

const std::string& default_script_text();

/// Seed 1: unchanged. Other seeds: shuffled (Fisher-Yates) and each duration scaled by a
/// factor in [0.7, 1.3].
std::vector<ScriptEntry> shuffle_script(std::vector<ScriptEntry> script, std::uint64_t seed);

/// One action laid out on the frames.
struct TimedSegment {
  ScriptEntry entry;
  std::uint32_t first = 0, last = 0;  ///< frames, inclusive
  double start = 0, duration = 0;     ///< seconds (start = first / fps)
  double yaw0 = 0;                    ///< heading at the start, radians
};

/// Repeats the script until `frames` frames are covered; segment k starts at the frame
/// nearest to its scripted start time (at least one frame each).
std::vector<TimedSegment> layout_script(const std::vector<ScriptEntry>& script,
                                        std::uint32_t frames, double fps);

}  // namespace t3dv::synth
