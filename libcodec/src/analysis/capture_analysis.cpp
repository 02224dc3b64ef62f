// Analysis of a whole capture, frames in parallel (TBB), and .t3da files on disk. Each frame is a
// pure function of its file's bytes, so the result does not depend on the thread count.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <filesystem>
#include <mutex>

#include "t3dv/internal/analysis_file.h"

namespace t3dv {
namespace {

Result<FrameAnalysis> analyze_frame(const std::string& path, const TopologyOptions& options) {
  FrameAnalysis fa;
  T3DV_ASSIGN_OR_RETURN(auto bytes, read_file_bytes(path));
  fa.content_hash = content_hash(bytes.data(), bytes.size());
  fa.name = std::filesystem::path(path).filename().string();
  T3DV_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(path));
  T3DV_ASSIGN_OR_RETURN(fa.graph, analyze_mesh(mesh, options));
  round_vertex_mu_to_stored(fa.graph);  // the file's precision: same result with or without it
  return fa;
}

}  // namespace

Result<AnalysisFile> analyze_capture(const Capture& capture,
                                     const CaptureAnalysisOptions& options) {
  if (options.threads < 0) return invalid_argument("thread count must be >= 0");
  AnalysisFile file;
  file.levels = options.topology.levels;
  file.fps = capture.fps;
  const std::size_t n = capture.frame_paths.size();
  file.frames.resize(n);
  std::vector<Status> errors(n);
  std::atomic<bool> failed{false};
  auto work = [&](std::size_t i) {
    if (failed.load(std::memory_order_relaxed)) return;
    auto r = analyze_frame(capture.frame_paths[i], options.topology);
    if (r.ok()) {
      file.frames[i] = std::move(r).value();
    } else {
      errors[i] = r.status().with_context(capture.frame_paths[i]);
      failed = true;
    }
    if (options.on_frame) options.on_frame();
  };
  if (options.threads == 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
  } else {
    const int threads =
        options.threads > 0 ? options.threads : int(tbb::info::default_concurrency());
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::parallel_for(std::size_t(0), n, work);
  }
  // Report the earliest failing frame (deterministic whatever the scheduling).
  for (std::size_t i = 0; i < n; ++i) {
    if (!errors[i].ok()) return errors[i];
  }
  if (failed) return internal_error("analysis stopped without an error");
  return file;
}

Status check_analysis_matches(const AnalysisFile& file, const Capture& capture) {
  if (file.frames.size() != capture.frame_paths.size()) {
    return invalid_argument("analysis has " + std::to_string(file.frames.size()) +
                            " frames, the capture " + std::to_string(capture.frame_paths.size()));
  }
  for (std::size_t i = 0; i < file.frames.size(); ++i) {
    T3DV_ASSIGN_OR_RETURN(auto bytes, read_file_bytes(capture.frame_paths[i]));
    if (content_hash(bytes.data(), bytes.size()) != file.frames[i].content_hash) {
      return invalid_argument("analysis is stale: frame " + std::to_string(i) + " (" +
                              capture.frame_paths[i] + ") changed since it was analysed");
    }
  }
  return {};
}

Status write_analysis(const AnalysisFile& file, const std::string& path) {
  T3DV_ASSIGN_OR_RETURN(auto bytes, serialize_analysis(file));
  return write_file_atomic(path, bytes.data(), bytes.size());
}

Result<AnalysisFile> read_analysis(const std::string& path, const AnalysisReadLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(auto bytes, read_file_bytes(path, limits.max_file_bytes));
  return parse_analysis(bytes.data(), bytes.size(), path, limits);
}

}  // namespace t3dv
