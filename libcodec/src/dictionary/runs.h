// Maximal runs of one class on a class timeline.
#pragma once

#include <vector>

#include "t3dv/index.h"

namespace t3dv::detail {

struct ClassRun {
  ClusterIndex cls;
  std::uint32_t first = 0;  // first frame
  std::uint32_t last = 0;   // last frame (inclusive)
};

inline std::vector<ClassRun> class_runs(const std::vector<ClusterIndex>& frame_class) {
  std::vector<ClassRun> runs;
  for (std::uint32_t t = 0; t < frame_class.size(); ++t) {
    if (runs.empty() || runs.back().cls != frame_class[t])
      runs.push_back({frame_class[t], t, t});
    else
      runs.back().last = t;
  }
  return runs;
}

}  // namespace t3dv::detail
