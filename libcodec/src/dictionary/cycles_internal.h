// Internal: derived fields of cycle occurrences (shared by find_cycles and the parser).
#pragma once

#include "t3dv/dictionary.h"

namespace t3dv::detail {

/// Given out.occurrences with valid first/last (real occurrences of frame_class, sorted), fills
/// junction, size, run_count, relevance and cycle, and rebuilds out.cycles.
void finish_cycles(const std::vector<ClusterIndex>& frame_class, const MarkovGraph& graph,
                   const CycleOptions& options, CycleSet& out);

}  // namespace t3dv::detail
