// t3dv decode IN.t3dv -o DIR [--frames A:B] [--skim L] [--format obj|ply]: frames of the
// output timeline as DIR/frame_%05d.obj|.ply (numbered by their timeline index), textures
// written once per directory; `--frames K -o F.ply|F.obj` writes frame K alone to that file.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "cli.h"
#include "t3dv/decoder.h"
#include "t3dv/io.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv::cli {
namespace {

namespace fs = std::filesystem;

struct DecodeCli {
  std::string input, output, frames, format = "obj";
  int skim = -1;
  bool json = false;
  bool normals = false;
};

/// "A:B" (half-open), "A:", ":B" or "K" over [0, n). Sets *single for the one-frame form.
Result<std::pair<std::uint32_t, std::uint32_t>> parse_range(const std::string& s, std::uint32_t n,
                                                            bool* single) {
  *single = false;
  auto number = [&](const std::string& t, std::uint32_t* out) {
    if (t.empty() || t.size() > 10 || t.find_first_not_of("0123456789") != std::string::npos)
      return false;
    const unsigned long long v = std::stoull(t);
    if (v > 0xFFFFFFFFull) return false;
    *out = std::uint32_t(v);
    return true;
  };
  std::uint32_t a = 0, b = n;
  const auto colon = s.find(':');
  if (colon == std::string::npos) {
    if (!number(s, &a)) return invalid_argument("--frames " + s + ": not K or A:B");
    b = a + 1;
    *single = true;
  } else {
    const std::string l = s.substr(0, colon), r = s.substr(colon + 1);
    if ((!l.empty() && !number(l, &a)) || (!r.empty() && !number(r, &b)))
      return invalid_argument("--frames " + s + ": not K or A:B");
  }
  if (a >= b || b > n)
    return invalid_argument("--frames " + s + ": outside the timeline's " + std::to_string(n) +
                            " frames (half-open A:B with A < B <= " + std::to_string(n) + ")");
  return std::make_pair(a, b);
}

/// The frames to write: a timeline (the file's, or a skim level's) and a range of it.
struct Selection {
  std::vector<FrameIndex> timeline;
  std::pair<std::uint32_t, std::uint32_t> range;
  std::uint32_t count() const { return range.second - range.first; }
};

Result<Selection> select_frames(Decoder& dec, const DecodeCli& o) {
  Selection sel;
  const std::uint32_t n = dec.frame_count();
  if (o.skim >= 0) {
    auto skims = read_stored_skims(dec);
    if (!skims.ok()) return skims.status().with_context(o.input);
    const SkimLevel* level = nullptr;
    for (const SkimLevel& l : *skims)
      if (int(l.level) == o.skim) level = &l;
    if (!level) return invalid_argument(o.input + ": no skim level " + std::to_string(o.skim));
    sel.timeline = level->timeline;
  } else {
    for (std::uint32_t f = 0; f < n; ++f) sel.timeline.push_back(FrameIndex(f));
  }
  sel.range = {0, std::uint32_t(sel.timeline.size())};
  if (!o.frames.empty()) {
    bool single = false;
    T3DV_ASSIGN_OR_RETURN(sel.range,
                          parse_range(o.frames, std::uint32_t(sel.timeline.size()), &single));
  }
  return sel;
}

/// Where the frames go: a directory of frame_%05d files, or one named file.
struct OutputPlan {
  fs::path dir;           // the directory that receives every file written
  std::string file_name;  // the one frame file's name, or empty for frame_%05d names
  std::string ext;        // "obj" or "ply"
};

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

/// -o names a file when it does not exist as a directory and ends like a mesh or t3dv file;
/// such a name with several frames, or with a type decode does not write, is bad usage (it
/// would otherwise become a directory called f.ply).
Result<OutputPlan> plan_output(const DecodeCli& o) {
  OutputPlan plan;
  std::error_code ec;
  const std::string ext = lower_extension(o.output);
  const bool file_like =
      !fs::is_directory(o.output, ec) &&
      (ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".off" || ext == ".gltf" ||
       ext == ".glb" || ext == ".fbx" || ext == ".t3dv" || ext == ".t3da");
  if (!file_like) {
    plan.dir = fs::path(o.output);
    plan.ext = o.format;
    return plan;
  }
  if (ext != ".obj" && ext != ".ply")
    return invalid_argument("-o " + o.output + ": decode writes .obj or .ply files, not " + ext);
  plan.dir = fs::path(o.output).parent_path();
  if (plan.dir.empty()) plan.dir = ".";
  plan.file_name = fs::path(o.output).filename().string();
  plan.ext = ext.substr(1);
  return plan;
}

/// Decodes the selected frames into `out` (not yet in place). Returns the decode time.
Result<double> write_frames(Decoder& dec, const Selection& sel, const OutputPlan& plan,
                            StagedDirectory& out, const DecodeCli& o, const CommonOptions& common) {
  Progress progress("decode", sel.count(), common.quiet);
  std::set<std::uint32_t> textures_written;
  DecodedFrame frame;
  double decode_ms = 0;
  for (std::uint32_t k = sel.range.first; k < sel.range.second; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = dec.decode(sel.timeline[k], frame, o.normals);
    decode_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!s.ok()) return s.with_context(o.input);
    Mesh mesh = frame.to_mesh(o.normals);
    for (std::size_t m = 0; m < frame.submeshes.size(); ++m) {
      const std::uint32_t t = frame.submeshes[m].texture;
      if (t == format::kNone) continue;
      auto tex = dec.texture(t);
      if (!tex.ok()) return tex.status().with_context(o.input);
      const std::string name = texture_name(t, tex->format);
      mesh.materials[m].texture = name;
      if (textures_written.insert(t).second)
        T3DV_RETURN_IF_ERROR(
            write_file_atomic(out.path_for(name), tex->bytes.data(), tex->bytes.size()));
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05u.%s", k, plan.ext.c_str());
    const std::string path = out.path_for(plan.file_name.empty() ? name : plan.file_name);
    if (plan.ext == "obj") {
      const std::string mtl =
          mesh.materials.empty()
              ? ""
              : out.path_for("keyframe_" + std::to_string(frame.keyframe.value()) + ".mtl");
      T3DV_RETURN_IF_ERROR(write_obj(mesh, path, mtl));
    } else {
      T3DV_RETURN_IF_ERROR(write_ply(mesh, path));
    }
    progress.advance();
  }
  progress.finish();
  return decode_ms;
}

int run_decode(const DecodeCli& o, const CommonOptions& common) {
  if (const Status s = check_output_not_input(o.output, {o.input}); !s.ok())
    return usage_error("decode", s);
  auto plan = plan_output(o);
  if (!plan.ok()) return usage_error("decode", plan.status());
  auto dec = Decoder::open(o.input);
  if (!dec.ok()) return fail("decode", dec.status());
  auto sel = select_frames(*dec, o);
  if (!sel.ok()) return fail("decode", sel.status());
  if (!plan->file_name.empty() && sel->count() != 1)
    return usage_error(
        "decode",
        invalid_argument("-o " + o.output + " names one file but --frames " + o.frames +
                         " selects " + std::to_string(sel->count()) + " frames: give a directory"));
  // Everything is written into a staging directory and moved into place at the end: a failed
  // decode leaves the output directory as it was (StagedDirectory).
  auto out = StagedDirectory::begin(plan->dir.string());
  if (!out.ok()) return fail("decode", out.status());
  auto decode_ms = write_frames(*dec, *sel, *plan, *out, o, common);
  if (!decode_ms.ok()) return fail("decode", decode_ms.status());
  for (const std::string& path : out->final_paths())
    if (const Status s = check_output_not_input(path, {o.input}); !s.ok())
      return usage_error("decode", s);
  if (const Status s = out->commit(); !s.ok()) return fail("decode", s);
  const std::uint32_t count = sel->count();
  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    j["frames"] = count;
    j["first"] = sel->range.first;
    j["skim"] = o.skim >= 0 ? nlohmann::json(o.skim) : nlohmann::json(nullptr);
    j["decode_ms_per_frame"] = *decode_ms / std::max(1u, count);
    j["keyframe_loads"] = dec->stats().keyframe_loads;
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::printf("%s: %u frames written (%.3f ms/frame decode, %llu keyframe loads)\n",
                o.output.c_str(), count, *decode_ms / std::max(1u, count),
                (unsigned long long)dec->stats().keyframe_loads);
  }
  return kExitOk;
}

CommandRegistration reg("decode", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand("decode", "Decode frames of a .t3dv file to OBJ or PLY");
  auto o = std::make_shared<DecodeCli>();
  sub->add_option("input", o->input, "the .t3dv file")->required();
  sub->add_option("-o,--output", o->output,
                  "output directory (or a .ply/.obj file with --frames K)")
      ->required();
  sub->add_option("--frames", o->frames, "K, or a half-open range A:B of the output timeline")
      ->check(check::non_empty());
  sub->add_option("--skim", o->skim, "output skim level L's timeline")->check(check::integer(0, 3));
  sub->add_option("--format", o->format, "obj or ply (binary little-endian)")
      ->check(CLI::IsMember({"obj", "ply"}));
  sub->add_flag("--normals", o->normals,
                "also write the decoded normals (spec/reconstruction.md §4): PLY nx ny nz, OBJ vn");
  sub->add_flag("--json", o->json, "print a JSON summary");
  return [o, &common]() -> int { return run_decode(*o, common); };
});

}  // namespace
}  // namespace t3dv::cli
