// t3dv stat MESH|CAPTURE [--json]: per frame vertices, triangles, connected components, genus
// (sum over closed components), closed/manifold, degenerate triangles, bounding box and
// textures (with their size when the file exists), then a summary. Frames are read in parallel;
// the output is in frame order whatever the thread count.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <unordered_map>

#include "cli.h"
#include "t3dv/io.h"

namespace t3dv::cli {
namespace {

struct StatOptions {
  std::string input;
  bool json = false;
};

struct TextureStat {
  std::string path;  ///< as referenced by the material
  std::optional<ImageInfo> info;
};

struct FrameStat {
  std::string path;
  std::size_t vertices = 0, triangles = 0, components = 0, degenerate = 0;
  long genus = 0;
  std::size_t open_components = 0;
  bool closed = false, manifold = false;
  std::size_t non_manifold_vertices = 0;
  Bounds bbox;
  std::vector<TextureStat> textures;
};

/// The frame's facts; a texture that does not decode whole fails the frame (TextureChecks).
Result<FrameStat> stat_frame(const std::string& path, TextureChecks& textures) {
  T3DV_ASSIGN_OR_RETURN(const Mesh mesh, read_mesh(path));
  T3DV_ASSIGN_OR_RETURN(const MeshValidation v, validate_mesh(mesh, path));
  const MeshTopology topo = analyse_topology(mesh);
  FrameStat s;
  s.path = path;
  s.vertices = mesh.vertex_count();
  s.triangles = mesh.triangle_count();
  s.components = topo.components.size();
  s.genus = topo.total_genus();
  for (const ComponentTopology& c : topo.components) s.open_components += c.closed() ? 0 : 1;
  s.closed = s.open_components == 0;
  s.manifold = topo.closed_manifold();
  s.non_manifold_vertices = topo.non_manifold_vertices;
  s.degenerate = v.degenerate_triangles;
  s.bbox = bounding_box(mesh);
  for (const Material& m : mesh.materials) {
    if (m.texture.empty()) continue;
    bool seen = false;
    for (const TextureStat& t : s.textures) seen = seen || t.path == m.texture;
    if (seen) continue;
    const Result<ImageInfo> info = textures.check(resolve_texture_path(path, m.texture));
    if (!info.ok()) return info.status().with_context(path + ": texture " + m.texture);
    s.textures.push_back({m.texture, *info});
  }
  return s;
}

nlohmann::json vec_json(const Vec3f& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json frame_json(const FrameStat& f) {
  nlohmann::json tex = nlohmann::json::array();
  for (const TextureStat& t : f.textures) {
    nlohmann::json j = {{"path", t.path}, {"exists", t.info.has_value()}};
    if (t.info) {
      j["width"] = t.info->width;
      j["height"] = t.info->height;
      j["channels"] = t.info->channels;
    }
    tex.push_back(j);
  }
  return {{"path", f.path},
          {"vertices", f.vertices},
          {"triangles", f.triangles},
          {"components", f.components},
          {"genus", f.genus},
          {"closed", f.closed},
          {"manifold", f.manifold},
          {"open_components", f.open_components},
          {"non_manifold_vertices", f.non_manifold_vertices},
          {"degenerate_triangles", f.degenerate},
          {"bbox_min", vec_json(f.bbox.min)},
          {"bbox_max", vec_json(f.bbox.max)},
          {"textures", tex}};
}

struct Summary {
  std::size_t frames = 0;
  std::size_t min_v = std::numeric_limits<std::size_t>::max(), max_v = 0;
  std::size_t min_t = std::numeric_limits<std::size_t>::max(), max_t = 0;
  double mean_v = 0, mean_t = 0;
  long min_genus = std::numeric_limits<long>::max(), max_genus = std::numeric_limits<long>::min();
  std::size_t min_c = std::numeric_limits<std::size_t>::max(), max_c = 0;
  std::size_t closed_manifold_frames = 0, degenerate = 0;
  Bounds bbox{Vec3f::Constant(std::numeric_limits<float>::infinity()),
              Vec3f::Constant(-std::numeric_limits<float>::infinity())};
};

Summary summarise(const std::vector<FrameStat>& frames) {
  Summary s;
  s.frames = frames.size();
  for (const FrameStat& f : frames) {
    s.min_v = std::min(s.min_v, f.vertices);
    s.max_v = std::max(s.max_v, f.vertices);
    s.min_t = std::min(s.min_t, f.triangles);
    s.max_t = std::max(s.max_t, f.triangles);
    s.mean_v += double(f.vertices) / double(frames.size());
    s.mean_t += double(f.triangles) / double(frames.size());
    s.min_genus = std::min(s.min_genus, f.genus);
    s.max_genus = std::max(s.max_genus, f.genus);
    s.min_c = std::min(s.min_c, f.components);
    s.max_c = std::max(s.max_c, f.components);
    s.closed_manifold_frames += f.manifold ? 1 : 0;
    s.degenerate += f.degenerate;
    s.bbox.min = s.bbox.min.cwiseMin(f.bbox.min);
    s.bbox.max = s.bbox.max.cwiseMax(f.bbox.max);
  }
  return s;
}

nlohmann::json summary_json(const Summary& s, const Capture& cap) {
  return {{"frames", s.frames},
          {"fps", cap.fps},
          {"vertices", {{"min", s.min_v}, {"max", s.max_v}, {"mean", s.mean_v}}},
          {"triangles", {{"min", s.min_t}, {"max", s.max_t}, {"mean", s.mean_t}}},
          {"components", {{"min", s.min_c}, {"max", s.max_c}}},
          {"genus", {{"min", s.min_genus}, {"max", s.max_genus}}},
          {"closed_manifold_frames", s.closed_manifold_frames},
          {"degenerate_triangles", s.degenerate},
          {"bbox_min", vec_json(s.bbox.min)},
          {"bbox_max", vec_json(s.bbox.max)}};
}

void print_frame(const FrameStat& f) {
  const std::string name = std::filesystem::path(f.path).filename().string();
  std::printf(
      "%s: %zu vertices, %zu triangles, %zu component%s, genus %ld, %s, %zu degenerate, "
      "bbox [%.4g %.4g %.4g]..[%.4g %.4g %.4g]",
      name.c_str(), f.vertices, f.triangles, f.components, f.components == 1 ? "" : "s", f.genus,
      f.manifold ? "closed manifold"
      : f.closed ? "closed, non-manifold vertices"
                 : "open or non-manifold",
      f.degenerate, double(f.bbox.min.x()), double(f.bbox.min.y()), double(f.bbox.min.z()),
      double(f.bbox.max.x()), double(f.bbox.max.y()), double(f.bbox.max.z()));
  for (std::size_t i = 0; i < f.textures.size(); ++i) {
    const TextureStat& t = f.textures[i];
    std::printf("%s%s", i == 0 ? ", textures: " : ", ", t.path.c_str());
    if (t.info) {
      std::printf(" (%dx%d)", t.info->width, t.info->height);
    } else {
      std::printf(" (missing or unreadable)");
    }
  }
  std::printf("\n");
}

void print_summary(const Summary& s, const Capture& cap) {
  std::printf(
      "summary: %zu frame%s at %g fps; vertices %zu..%zu (mean %.0f), triangles %zu..%zu "
      "(mean %.0f), components %zu..%zu, genus %ld..%ld, %zu/%zu closed manifold, "
      "%zu degenerate triangles\n",
      s.frames, s.frames == 1 ? "" : "s", cap.fps, s.min_v, s.max_v, s.mean_v, s.min_t, s.max_t,
      s.mean_t, s.min_c, s.max_c, s.min_genus, s.max_genus, s.closed_manifold_frames, s.frames,
      s.degenerate);
}

int run_stat(const StatOptions& opts, const CommonOptions& common) {
  Result<Capture> cap = open_capture(opts.input, common.fps);
  if (!cap.ok()) return fail("stat", cap.status());
  const std::size_t n = cap->frame_paths.size();
  std::vector<std::optional<FrameStat>> stats(n);
  std::vector<Status> errors(n);
  TextureChecks textures;
  {
    Progress progress("stat", n, common.quiet);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
      Result<FrameStat> r = stat_frame(cap->frame_paths[i], textures);
      if (r.ok()) {
        stats[i] = std::move(*r);
      } else {
        errors[i] = r.status();
      }
      progress.advance();
    });
  }
  // The first failing frame in capture order, so the message does not depend on scheduling.
  for (const Status& e : errors) {
    if (!e.ok()) return fail("stat", e);
  }
  std::vector<FrameStat> frames;
  frames.reserve(n);
  for (auto& s : stats) frames.push_back(std::move(*s));
  const Summary sum = summarise(frames);
  if (opts.json) {
    nlohmann::json j;
    j["frames"] = nlohmann::json::array();
    for (const FrameStat& f : frames) j["frames"].push_back(frame_json(f));
    j["summary"] = summary_json(sum, *cap);
    const Status st = write_text_output("-", j.dump(2) + "\n");
    return st.ok() ? kExitOk : fail("stat", st);
  }
  for (const FrameStat& f : frames) print_frame(f);
  print_summary(sum, *cap);
  std::fflush(stdout);
  return kExitOk;
}

CommandRegistration reg("stat", [](CLI::App& root, const CommonOptions& common) -> CommandRun {
  auto* sub = root.add_subcommand(
      "stat", "Per-frame vertices, triangles, components, genus, bounding box, textures");
  auto opts = std::make_shared<StatOptions>();
  sub->add_option("input", opts->input, "A mesh (.obj/.ply), a frame directory or a list file")
      ->required();
  sub->add_flag("--json", opts->json, "Machine-readable output");
  return [opts, &common]() { return run_stat(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
