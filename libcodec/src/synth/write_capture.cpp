// write_synth_capture: frames in parallel (TBB) into a staging directory, moved into place
// whole when every file is written (t3dv/io.h StagedDirectory).
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "capture_impl.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

double round_mm(float x) {
  return std::round(double(x) * 1e5) / 1e5;
}

// One frame per line: readable, diffable, and much smaller than a fully indented dump.
std::string labels_json(const SynthCapture& cap, const std::vector<std::vector<Vec3f>>& joints) {
  const double fps = cap.fps();
  const nlohmann::json fps_json =
      fps == std::round(fps) ? nlohmann::json(std::int64_t(fps)) : nlohmann::json(fps);
  std::string out = "{\"fps\": " + fps_json.dump() + ",\n \"frames\": [\n";
  const std::vector<std::string> names = cap.joint_names();
  for (std::uint32_t f = 0; f < cap.frame_count(); ++f) {
    nlohmann::ordered_json fr;
    fr["label"] = cap.label(FrameIndex(f));
    nlohmann::ordered_json js = nlohmann::ordered_json::object();
    for (std::size_t k = 0; k < names.size(); ++k) {
      const Vec3f& p = joints[f][k];
      js[names[k]] = {round_mm(p.x()), round_mm(p.y()), round_mm(p.z())};
    }
    fr["joints"] = std::move(js);
    out += "  " + fr.dump() + (f + 1 < cap.frame_count() ? ",\n" : "\n");
  }
  out += " ],\n \"actions\": [\n";
  const auto& segs = cap.segments();
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const nlohmann::ordered_json a = {
        {"label", segs[k].action}, {"first", segs[k].first}, {"last", segs[k].last}};
    out += "  " + a.dump() + (k + 1 < segs.size() ? ",\n" : "\n");
  }
  out += " ]\n}\n";
  return out;
}

}  // namespace

Status write_synth_capture(const SynthOptions& options, const std::string& dir,
                           const std::function<void(std::size_t, std::size_t)>& progress,
                           SynthWriteSummary* summary) {
  T3DV_ASSIGN_OR_RETURN(SynthCapture cap, SynthCapture::create(options));
  // Every file goes to a staging directory first: a failed or interrupted synth leaves neither
  // a half capture nor a changed one (StagedDirectory).
  T3DV_ASSIGN_OR_RETURN(StagedDirectory out, StagedDirectory::begin(dir));
  const std::size_t n = cap.frame_count();
  // Paths are made before the parallel loop: StagedDirectory is not thread-safe.
  std::vector<std::string> obj_paths(n), texture_paths(n), mtl_paths(n);
  for (std::size_t f = 0; f < n; ++f) {
    const FrameIndex fi{static_cast<std::uint32_t>(f)};
    obj_paths[f] = out.path_for(cap.frame_file_name(fi));
    if (options.per_frame_atlas) {
      texture_paths[f] = out.path_for(cap.texture_file_name(fi));
      mtl_paths[f] =
          out.path_for(fs::path(cap.frame_file_name(fi)).replace_extension(".mtl").string());
    }
  }
  const std::string shared_mtl = options.per_frame_atlas ? "" : out.path_for("capture.mtl");
  if (!options.per_frame_atlas) {
    T3DV_ASSIGN_OR_RETURN(Image atlas, cap.atlas(FrameIndex(0)));
    T3DV_RETURN_IF_ERROR(write_image(atlas, out.path_for(cap.texture_file_name(FrameIndex(0)))));
  }

  std::vector<std::vector<Vec3f>> joints(n);
  std::vector<SynthWriteSummary::FrameStats> stats(n);
  std::vector<Status> errors(n);
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  std::size_t done = 0;
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t f) {
    if (failed.load(std::memory_order_relaxed)) return;
    const FrameIndex fi{static_cast<std::uint32_t>(f)};
    Status st = [&]() -> Status {
      T3DV_ASSIGN_OR_RETURN(SynthFrame frame, cap.frame(fi));
      const std::string& obj = obj_paths[f];
      if (options.per_frame_atlas) {
        T3DV_ASSIGN_OR_RETURN(Image atlas, cap.atlas(fi));
        T3DV_RETURN_IF_ERROR(write_image(atlas, texture_paths[f]));
        T3DV_RETURN_IF_ERROR(write_obj(frame.mesh, obj, mtl_paths[f]));
      } else {
        // write_obj (re)writes the shared MTL atomically; its content is the same every frame.
        T3DV_RETURN_IF_ERROR(write_obj(frame.mesh, obj, shared_mtl));
      }
      if (summary) {
        const MeshTopology topo = analyse_topology(frame.mesh);
        stats[f] = {frame.mesh.vertex_count(), frame.mesh.triangle_count(), topo.components.size(),
                    topo.total_genus(), topo.closed_manifold()};
      }
      joints[f] = std::move(frame.joints);
      return {};
    }();
    if (!st.ok()) {
      errors[f] = st;
      failed = true;
      return;
    }
    std::lock_guard lock(progress_mutex);
    ++done;
    if (progress) progress(done, n);
  });
  for (const Status& s : errors) {
    if (!s.ok()) return s;
  }
  const std::string labels = labels_json(cap, joints);
  T3DV_RETURN_IF_ERROR(
      write_file_atomic(out.path_for("labels.json"), labels.data(), labels.size()));
  T3DV_RETURN_IF_ERROR(out.commit());
  if (summary) {
    summary->frames = std::move(stats);
    summary->segments = cap.segments();
    const std::vector<std::string> written = out.final_paths();
    summary->files_written = written.size();
    summary->bytes_written = 0;
    for (const std::string& p : written) {
      std::error_code ec;
      const auto size = fs::file_size(p, ec);
      if (!ec) summary->bytes_written += size;
    }
  }
  return {};
}

}  // namespace t3dv
