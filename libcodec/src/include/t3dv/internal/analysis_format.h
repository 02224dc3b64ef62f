// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The .t3da analysis file's bytes (spec/t3da-format.md): the aMRG of every frame of a capture,
// each with the XXH3-64 hash of its frame file so that a stale analysis is detected. Part of the
// topology module, which reads and writes no file: t3dv/internal/analysis_file.h (module analysis)
// reads captures and .t3da files and analyses captures in parallel.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "t3dv/internal/topology.h"
#include "t3dv/status.h"

namespace t3dv {

/// Format constants (spec/t3da-format.md).
inline constexpr char kT3daMagic[4] = {'T', '3', 'D', 'A'};
inline constexpr char kT3daTrailerMagic[4] = {'T', '3', 'D', 'E'};
inline constexpr std::uint16_t kT3daVersionMajor = 1;
inline constexpr std::uint16_t kT3daVersionMinor = 0;

/// One frame's analysis.
struct FrameAnalysis {
  std::uint64_t content_hash = 0;  ///< XXH3-64 of the frame file's bytes
  std::string name;                ///< the frame file's name (no directory), informative
  ReebGraph graph;
};

/// A whole capture's analysis.
struct AnalysisFile {
  int levels = kDefaultReebLevels;
  double fps = 25.0;
  std::vector<FrameAnalysis> frames;
};

/// Limits on what a reader accepts from an untrusted .t3da.
struct AnalysisReadLimits {
  std::uint64_t max_file_bytes = 1ull << 34;
  std::uint32_t max_frames = 10'000'000;
  std::uint32_t max_nodes_per_frame = 65'534;
  std::uint32_t max_vertices_per_frame = 50'000'000;
};

/// XXH3-64 of a byte range (the frame content hash).
std::uint64_t content_hash(const void* data, std::size_t size);

/// Rounds every vertex μ of `graph` to the precision a .t3da file stores (spec/t3da-format.md:
/// round(μ · 65534) / 65534, NaN kept), which is how analyze_capture leaves its frames: an
/// analysis made in memory equals the same analysis read back from its file, so an encode with
/// `--analysis` and one without give the same bytes. Idempotent.
void round_vertex_mu_to_stored(ReebGraph& graph);

/// Serialises an analysis. Errors: kInvalidArgument (a graph fails validate_reeb_graph, levels
/// differ between frames), kLimitExceeded (a frame with more than 65,534 finest nodes).
Result<std::vector<std::uint8_t>> serialize_analysis(const AnalysisFile& file);

/// Parses an analysis. Every count is checked against the remaining bytes and the limits, every
/// graph against validate_reeb_graph, and the trailer checksum covers the whole file.
/// Errors: kParseError / kCorrupt with "name: byte N: what", kUnsupported (newer major
/// version), kLimitExceeded.
Result<AnalysisFile> parse_analysis(const std::uint8_t* data, std::size_t size,
                                    const std::string& name, const AnalysisReadLimits& limits = {});

}  // namespace t3dv
