// t3dv synth -o DIR [--frames N] [--seed S] [--triangles T] [--script F] [--per-frame-atlas]
// [--json]: writes the built-in sample capture and prints what was made.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "t3dv/internal/synth.h"

namespace t3dv::cli {
namespace {

struct SynthCommandOptions {
  std::string output;
  SynthOptions synth;
  bool json = false;
};

std::string histogram_text(const std::map<long, std::size_t>& h) {
  std::string s;
  for (const auto& [k, n] : h) {
    if (!s.empty()) s += ", ";
    s += std::to_string(k) + ": " + std::to_string(n);
  }
  return s;
}

/// The script would be replaced by the capture when it lies in the output directory under a name
/// synth writes (frame_*, texture*, capture.mtl, labels.json).
Status check_script_not_output(const SynthCommandOptions& o) {
  namespace fs = std::filesystem;
  if (o.synth.script_path.empty()) return {};
  std::error_code ec;
  const fs::path script(o.synth.script_path);
  fs::path dir = script.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::equivalent(dir, o.output, ec)) return {};
  const std::string name = script.filename().string();
  if (name == "labels.json" || name == "capture.mtl" || name.rfind("frame_", 0) == 0 ||
      name.rfind("texture", 0) == 0)
    return invalid_argument("the script " + o.synth.script_path + " is in the output directory " +
                            o.output + " under a name synth writes; writing would destroy it");
  return {};
}

int run_synth(SynthCommandOptions o, const CommonOptions& common) {
  if (common.fps) o.synth.fps = *common.fps;
  if (const Status s = check_script_not_output(o); !s.ok()) return usage_error("synth", s);
  Progress progress("synth", o.synth.frames, common.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  SynthWriteSummary summary;
  const Status st = write_synth_capture(
      o.synth, o.output, [&progress](std::size_t, std::size_t) { progress.advance(); }, &summary);
  progress.finish();
  if (!st.ok()) return fail("synth", st);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::size_t tmin = SIZE_MAX, tmax = 0, vsum = 0, tsum = 0, manifold = 0;
  std::map<long, std::size_t> comps, genus;
  for (const auto& f : summary.frames) {
    tmin = std::min(tmin, f.triangles);
    tmax = std::max(tmax, f.triangles);
    tsum += f.triangles;
    vsum += f.vertices;
    manifold += f.closed_manifold;
    ++comps[long(f.components)];
    ++genus[f.genus];
  }
  const double n = double(std::max<std::size_t>(1, summary.frames.size()));
  if (o.json) {
    nlohmann::ordered_json j;
    j["output"] = o.output;
    j["frame_count"] = summary.frames.size();
    j["fps"] = o.synth.fps;
    j["seed"] = o.synth.seed;
    j["per_frame_atlas"] = o.synth.per_frame_atlas;
    nlohmann::ordered_json actions = nlohmann::ordered_json::array();
    for (const SynthSegment& s : summary.segments) {
      actions.push_back(
          {{"label", s.action}, {"first", s.first}, {"last", s.last}, {"hold", s.hold}});
    }
    j["actions"] = actions;
    j["triangles"] = {{"min", tmin}, {"mean", double(tsum) / n}, {"max", tmax}};
    j["mean_vertices"] = double(vsum) / n;
    nlohmann::ordered_json ch, gh;
    for (const auto& [k, c] : comps) ch[std::to_string(k)] = c;
    for (const auto& [k, c] : genus) gh[std::to_string(k)] = c;
    j["components_histogram"] = ch;
    j["genus_histogram"] = gh;
    j["closed_manifold_frames"] = manifold;
    j["files_written"] = summary.files_written;
    j["bytes_written"] = summary.bytes_written;
    j["seconds"] = seconds;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s: %zu frames at %g fps (%.1f s), seed %llu%s\n", o.output.c_str(),
              summary.frames.size(), o.synth.fps, double(summary.frames.size()) / o.synth.fps,
              static_cast<unsigned long long>(o.synth.seed),
              o.synth.per_frame_atlas ? ", one atlas per frame" : "");
  std::printf("actions:");
  for (std::size_t i = 0; i < summary.segments.size(); ++i) {
    const SynthSegment& s = summary.segments[i];
    if (i == 12 && summary.segments.size() > 16) {
      std::printf(" ... (%zu more)", summary.segments.size() - 12);
      break;
    }
    std::printf("%s %s %u-%u", i ? "," : "", s.action.c_str(), s.first, s.last);
  }
  std::printf("\n");
  std::printf("triangles per frame: min %zu, mean %.0f, max %zu; mean vertices %.0f\n", tmin,
              double(tsum) / n, tmax, double(vsum) / n);
  std::printf("frames by components: {%s}; by genus: {%s}; closed 2-manifold: %zu/%zu\n",
              histogram_text(comps).c_str(), histogram_text(genus).c_str(), manifold,
              summary.frames.size());
  std::printf("wrote %zu files, %.1f MB in %.2f s\n", summary.files_written,
              double(summary.bytes_written) / 1e6, seconds);
  return kExitOk;
}

CommandRegistration reg("synth", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "synth", "Write the built-in sample capture (an animated, textured performer)");
  auto opts = std::make_shared<SynthCommandOptions>();
  sub->add_option("-o,--output", opts->output, "output directory (created if needed)")->required();
  sub->add_option("--frames", opts->synth.frames, "number of frames (default 750)")
      ->check(check::integer(1, 1'000'000));
  sub->add_option("--seed", opts->synth.seed,
                  "noise, grid offsets, script order and timing (default 1: script as written)")
      ->check(check::integer(0, 999'999'999'999'999'999));
  sub->add_option("--triangles", opts->synth.triangles,
                  "approximate triangles per frame (default 30000)")
      ->check(check::integer(500, 2'000'000));
  sub->add_option("--script", opts->synth.script_path,
                  "motion script: lines 'action seconds [speed=X] [amplitude=X] [blend=S]'");
  sub->add_flag("--per-frame-atlas", opts->synth.per_frame_atlas,
                "write one texture atlas per frame (shuffled tiles, tinted)");
  sub->add_flag("--json", opts->json, "print a JSON summary");
  sub->footer("Actions: " + [] {
    std::string s;
    for (const std::string& a : synth_action_names()) s += (s.empty() ? "" : " ") + a;
    return s;
  }());
  return [opts, &common]() -> int { return run_synth(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
