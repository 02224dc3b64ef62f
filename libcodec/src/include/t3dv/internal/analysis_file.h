// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The capture-level side of .t3da analysis files (module analysis): every frame of a capture
// analysed in parallel, a stored analysis checked against the capture's files, and the files
// read and written. Their bytes are t3dv/internal/analysis_format.h's (module topology).
#pragma once

#include <functional>
#include <string>

#include "t3dv/internal/analysis_format.h"
#include "t3dv/internal/topology.h"
#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv {

/// serialize_analysis + write_file_atomic.
Status write_analysis(const AnalysisFile& file, const std::string& path);
/// read_file_bytes + parse_analysis.
Result<AnalysisFile> read_analysis(const std::string& path, const AnalysisReadLimits& limits = {});

/// Options of a capture analysis.
struct CaptureAnalysisOptions {
  TopologyOptions topology;
  int threads = 0;  ///< 0 = all cores; the result is identical for any value
  /// Called after each frame (from worker threads; must be thread-safe), e.g. a progress bar.
  std::function<void()> on_frame;
};

/// Reads and analyses every frame of a capture (in parallel). Errors: the first failing
/// frame's read or analysis error, prefixed with its path.
Result<AnalysisFile> analyze_capture(const Capture& capture, const CaptureAnalysisOptions& options);

/// Checks that `file` describes `capture`: same frame count and every frame file's current
/// hash equal to the stored one. Errors: kInvalidArgument naming the first stale frame.
Status check_analysis_matches(const AnalysisFile& file, const Capture& capture);

}  // namespace t3dv
