// t3dv decode IN.t3dv -o DIR [--frames A:B] [--skim L] [--format obj|ply]: frames of the
// output timeline as DIR/frame_%05d.obj|.ply (numbered by their timeline index), textures
// written once per directory; `--frames K -o F.ply|F.obj` writes frame K alone to that file.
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
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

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

int run_decode(const DecodeCli& o, const CommonOptions& common) {
  if (o.format != "obj" && o.format != "ply")
    return fail("decode", invalid_argument("--format must be obj or ply"));
  auto dec = Decoder::open(o.input);
  if (!dec.ok()) return fail("decode", dec.status());
  const std::uint32_t n = dec->frame_count();
  std::vector<FrameIndex> timeline;
  if (o.skim >= 0) {
    auto skims = read_stored_skims(dec->container(), n);
    if (!skims.ok()) return fail("decode", skims.status().with_context(o.input));
    const SkimLevel* level = nullptr;
    for (const SkimLevel& l : *skims)
      if (int(l.level) == o.skim) level = &l;
    if (!level)
      return fail("decode",
                  invalid_argument(o.input + ": no skim level " + std::to_string(o.skim)));
    timeline = level->timeline;
  } else {
    for (std::uint32_t f = 0; f < n; ++f) timeline.push_back(FrameIndex(f));
  }
  bool single = false;
  std::pair<std::uint32_t, std::uint32_t> range{0, std::uint32_t(timeline.size())};
  if (!o.frames.empty()) {
    auto r = parse_range(o.frames, std::uint32_t(timeline.size()), &single);
    if (!r.ok()) return fail("decode", r.status());
    range = *r;
  }
  const bool to_file = single && (ends_with(o.output, ".ply") || ends_with(o.output, ".obj"));
  const std::string ext = to_file ? o.output.substr(o.output.size() - 3) : o.format;
  fs::path dir = to_file ? fs::path(o.output).parent_path() : fs::path(o.output);
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!to_file) fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    return fail("decode", io_error(dir.string() + ": cannot create the output directory"));

  Progress progress("decode", range.second - range.first, common.quiet);
  std::set<std::uint32_t> textures_written;
  DecodedFrame frame;
  double decode_ms = 0;
  for (std::uint32_t k = range.first; k < range.second; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = dec->decode(timeline[k], frame, false);
    decode_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!s.ok()) return fail("decode", s.with_context(o.input));
    Mesh mesh = frame.to_mesh();
    for (std::size_t m = 0; m < frame.submeshes.size(); ++m) {
      const std::uint32_t t = frame.submeshes[m].texture;
      if (t == format::kNone) continue;
      auto tex = dec->texture(t);
      if (!tex.ok()) return fail("decode", tex.status().with_context(o.input));
      const std::string name = texture_name(t, tex->format);
      mesh.materials[m].texture = name;
      if (textures_written.insert(t).second) {
        const Status w =
            write_file_atomic((dir / name).string(), tex->bytes.data(), tex->bytes.size());
        if (!w.ok()) return fail("decode", w);
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05u.%s", k, ext.c_str());
    const std::string path = to_file ? o.output : (dir / name).string();
    Status w;
    if (ext == "obj") {
      const std::string mtl =
          (dir / ("keyframe_" + std::to_string(frame.keyframe.value()) + ".mtl")).string();
      w = write_obj(mesh, path, mesh.materials.empty() ? "" : mtl);
    } else {
      w = write_ply(mesh, path);
    }
    if (!w.ok()) return fail("decode", w);
    progress.advance();
  }
  progress.finish();
  const std::uint32_t count = range.second - range.first;
  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    j["frames"] = count;
    j["first"] = range.first;
    j["skim"] = o.skim >= 0 ? nlohmann::json(o.skim) : nlohmann::json(nullptr);
    j["decode_ms_per_frame"] = decode_ms / std::max(1u, count);
    j["keyframe_loads"] = dec->stats().keyframe_loads;
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::printf("%s: %u frames written (%.3f ms/frame decode, %llu keyframe loads)\n",
                o.output.c_str(), count, decode_ms / std::max(1u, count),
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
  sub->add_option("--frames", o->frames, "K, or a half-open range A:B of the output timeline");
  sub->add_option("--skim", o->skim, "output skim level L's timeline")->check(CLI::Range(0, 3));
  sub->add_option("--format", o->format, "obj or ply (binary little-endian)");
  sub->add_flag("--json", o->json, "print a JSON summary");
  return [o, &common]() -> int { return run_decode(*o, common); };
});

}  // namespace
}  // namespace t3dv::cli
