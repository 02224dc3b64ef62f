// t3dv analyze CAPTURE -o FILE.t3da [--levels R] [--json]: the per-frame Reeb graphs (μ, aMRG)
// of a capture with each frame's content hash, saved for reuse by encode, describe, sim, ...
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "t3dv/internal/analysis_file.h"

namespace t3dv::cli {
namespace {

struct AnalyzeOptions {
  std::string input;
  std::string output;
  int levels = kDefaultReebLevels;
  bool json = false;
};

int run_analyze(const AnalyzeOptions& o, const CommonOptions& common) {
  auto capture = open_capture(o.input, common.fps);
  if (!capture.ok()) return fail("analyze", capture.status());
  if (const int code = check_output_paths("analyze", o.output, {o.input}); code != kExitOk)
    return code;
  CaptureAnalysisOptions opts;
  opts.topology.levels = o.levels;
  opts.threads = common.threads;
  Progress progress("analyze", capture->frame_paths.size(), common.quiet);
  opts.on_frame = [&progress] { progress.advance(); };
  const auto t0 = std::chrono::steady_clock::now();
  auto file = analyze_capture(*capture, opts);
  progress.finish();
  if (!file.ok()) return fail("analyze", file.status());
  const Status written = write_analysis(*file, o.output);
  if (!written.ok()) return fail("analyze", written);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t nodes = 0, components = 0;
  for (const FrameAnalysis& f : file->frames) {
    nodes += f.graph.node_count(f.graph.levels);
    components += f.graph.components.size();
  }
  const double n = double(std::max<std::size_t>(1, file->frames.size()));
  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    j["frame_count"] = file->frames.size();
    j["levels"] = file->levels;
    j["mean_finest_nodes"] = double(nodes) / n;
    j["mean_components"] = double(components) / n;
    j["seconds"] = seconds;
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::printf("%s: %zu frames, R = %d, %.1f finest nodes and %.2f components per frame, %.2f s\n",
                o.output.c_str(), file->frames.size(), file->levels, double(nodes) / n,
                double(components) / n, seconds);
  }
  return kExitOk;
}

CommandRegistration reg("analyze", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand("analyze",
                                  "Compute every frame's Reeb graph (mu, aMRG) into a .t3da file");
  auto opts = std::make_shared<AnalyzeOptions>();
  sub->add_option("capture", opts->input, "capture directory, frame list or mesh file")->required();
  sub->add_option("-o,--output", opts->output, "the .t3da file to write")->required();
  sub->add_option("--levels", opts->levels, "finest Reeb graph level R (2^R intervals)")
      ->check(check::integer(kMinReebLevels, kMaxReebLevels));
  sub->add_flag("--json", opts->json, "print a JSON summary");
  return [opts, &common]() -> int { return run_analyze(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
