// t3dv skim IN.t3dv (--level L | --target-ratio X) -o OUT.t3dv [--json]: transcodes a file
// into one whose full timeline is skim level L's (or the skim nearest the time compression X),
// without re-encoding geometry (t3dv/skim_transcode.h, spec/dictionary.md §14). The output is
// written atomically: on failure no file appears.
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "t3dv/skim_transcode.h"

namespace t3dv::cli {
namespace {

struct SkimCliOptions {
  std::string input;
  std::string output;
  std::optional<std::uint32_t> level;
  std::optional<double> target_ratio;
  bool json = false;
};

int run_skim(const SkimCliOptions& o) {
  if (!o.level && !o.target_ratio) {
    std::fprintf(stderr, "t3dv skim: error: give --level L or --target-ratio X\n");
    return kExitUsage;
  }
  if (const int code = check_output_paths("skim", o.output, {o.input}); code != kExitOk)
    return code;
  SkimTranscodeOptions so;
  so.level = o.level;
  so.target_ratio = o.target_ratio;
  auto r = skim_transcode(o.input, o.output, so);
  if (!r.ok()) return fail("skim", r.status());
  const SkimTranscodeSummary& s = *r;
  if (o.json) {
    nlohmann::json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["level"] = s.level;
    j["frames_in"] = s.frames_in;
    j["frames_out"] = s.frames_out;
    j["ratio"] = s.ratio;
    j["stored_frames"] = s.stored_frames;
    j["materialised_frames"] = s.materialised_frames;
    j["residuals_made_intra"] = s.residuals_made_intra;
    j["keyframes_in"] = s.keyframes_in;
    j["keyframes_out"] = s.keyframes_out;
    j["textures_in"] = s.textures_in;
    j["textures_out"] = s.textures_out;
    j["bytes_in"] = s.bytes_in;
    j["bytes_out"] = s.bytes_out;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf(
      "%s: skim level %u, %u of %u frames (ratio %.2f:1), %u stored (%u materialised), "
      "%u of %u keyframes, %llu bytes (input %llu)\n",
      o.output.c_str(), s.level, s.frames_out, s.frames_in, s.ratio, s.stored_frames,
      s.materialised_frames, s.keyframes_out, s.keyframes_in,
      static_cast<unsigned long long>(s.bytes_out), static_cast<unsigned long long>(s.bytes_in));
  return kExitOk;
}

CommandRegistration reg("skim", [](CLI::App& root, const CommonOptions& /*common*/) {
  auto* sub = root.add_subcommand(
      "skim", "Write a .t3dv whose full timeline is a skim level's (no geometry re-encoding)");
  auto o = std::make_shared<SkimCliOptions>();
  sub->add_option("input", o->input, "the .t3dv file")->required();
  sub->add_option("-o,--output", o->output, "the skimmed .t3dv to write")->required();
  auto* level = sub->add_option("--level", o->level, "skim level L (0..3) of the stored tables")
                    ->check(check::integer(0, 3));
  auto* ratio = sub->add_option("--target-ratio", o->target_ratio,
                                "the skim whose time compression is nearest X (>= 1)")
                    ->check(check::real(1.0, 1e9));
  level->excludes(ratio);
  sub->add_flag("--json", o->json, "print the summary as JSON");
  return [o]() -> int { return run_skim(*o); };
});

}  // namespace
}  // namespace t3dv::cli
