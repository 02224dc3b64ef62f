// t3dv encode CAPTURE -o OUT.t3dv [--analysis F.t3da] [--tau T] [--levels R] [--quality Q]
// [--store-level 0|1] [--labels L.json] [--faststart] [--json]: the whole encoder.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/topology.h"

namespace t3dv::cli {
namespace {

struct EncodeCli {
  std::string input, output;
  EncoderOptions encoder;
  bool json = false;
};

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// Before any work: the output replaces no input (a frame, its material or texture, the
/// labels, the analysis). That its directory takes a new file is encode_capture's own first
/// check (before any work too, with the message check_output_writable gives), so the directory
/// is probed once. The inputs are listed from `capture`, the one run_encode opened, so the
/// capture is opened and read once.
int check_encode_paths(const EncodeCli& o, const Capture& capture) {
  std::vector<std::string> inputs = capture_input_files(capture);
  for (const std::string& extra : {o.encoder.analysis_path, o.encoder.labels_path})
    if (!extra.empty()) inputs.push_back(extra);
  if (const Status s = check_output_not_input(o.output, inputs); !s.ok())
    return usage_error("encode", s);
  return kExitOk;
}

int run_encode(EncodeCli& o, const CommonOptions& common) {
  auto capture = open_capture(o.input, common.fps);
  if (!capture.ok()) return fail("encode", capture.status());
  if (const int code = check_encode_paths(o, *capture); code != kExitOk) return code;
  o.encoder.threads = common.threads;
  std::unique_ptr<Progress> bar;
  std::string stage;
  // Wall time per stage, for --json: where an encode spends its time differs by capture.
  std::vector<std::pair<std::string, double>> stage_seconds;
  auto stage_start = std::chrono::steady_clock::now();
  auto close_stage = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (!stage.empty())
      stage_seconds.push_back({stage, std::chrono::duration<double>(now - stage_start).count()});
    stage_start = now;
  };
  o.encoder.progress = [&](const std::string& name, std::size_t done, std::size_t total) {
    if (name != stage) {
      if (bar) bar->finish();
      close_stage();
      stage = name;
      bar = std::make_unique<Progress>("encode: " + name, total, common.quiet);
    }
    if (done > 0) bar->advance();
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto summary = encode_capture(*capture, o.output, o.encoder);
  if (bar) bar->finish();
  close_stage();  // the last stage runs to the end (the summary's decode check included)
  if (!summary.ok()) return fail("encode", summary.status());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const EncodeSummary& s = *summary;
  double fit_mean = 0;
  for (double e : s.fit_error_mm) fit_mean += e;
  if (!s.fit_error_mm.empty()) fit_mean /= double(s.fit_error_mm.size());
  if (o.json) {
    nlohmann::json j;
    j["output"] = o.output;
    j["frame_count"] = s.frame_count;
    j["class_count"] = s.class_count;
    j["keyframe_count"] = s.keyframe_count;
    j["derived_keyframe_count"] = s.derived_keyframe_count;
    j["stored_frames"] = s.stored_frames;
    j["residual_frames"] = s.residual_frames;
    j["file_bytes"] = s.file_bytes;
    j["texture_bytes"] = s.texture_bytes;
    j["geometry_bytes"] = s.file_bytes - s.texture_bytes;
    j["chunk_bytes"] = s.chunk_bytes;
    j["fit_error_mm"] = s.fit_error_mm;
    j["sampled_psnr_db"] = finite_or_null(s.sampled_psnr_db);
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& [f, p] : s.sampled_psnr)
      samples.push_back({{"frame", f}, {"psnr_db", finite_or_null(p)}});
    j["sampled_frames"] = samples;
    nlohmann::json psnr = nlohmann::json::array();
    for (double p : s.psnr_db) psnr.push_back(finite_or_null(p));
    j["frame_psnr_db"] = psnr;
    j["seconds"] = seconds;
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& [name, sec] : stage_seconds)
      stages.push_back({{"stage", name}, {"seconds", sec}});
    j["stage_seconds"] = stages;
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::printf(
        "%s: %u frames, %u classes, %u keyframes, %u stored, %u with residuals\n"
        "  %llu bytes (%llu geometry, %llu texture), %.1f bytes/frame geometry\n"
        "  fit error %.2f mm mean; sampled PSNR %.2f dB; %.1f s (%.1f ms/frame)\n",
        o.output.c_str(), s.frame_count, s.class_count, s.keyframe_count, s.stored_frames,
        s.residual_frames, (unsigned long long)s.file_bytes,
        (unsigned long long)(s.file_bytes - s.texture_bytes), (unsigned long long)s.texture_bytes,
        double(s.file_bytes - s.texture_bytes) / std::max(1u, s.frame_count), fit_mean,
        s.sampled_psnr_db, seconds, 1000.0 * seconds / std::max(1u, s.frame_count));
  }
  return kExitOk;
}

CommandRegistration reg("encode", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand("encode", "Encode a capture into a .t3dv file");
  auto o = std::make_shared<EncodeCli>();
  sub->add_option("capture", o->input, "capture directory, frame list or mesh file")->required();
  sub->add_option("-o,--output", o->output, "the .t3dv file to write")->required();
  sub->add_option("--analysis", o->encoder.analysis_path,
                  "reuse a .t3da of this capture (its frame hashes must match)")
      ->check(check::non_empty());
  sub->add_option("--tau", o->encoder.tau, "topology-class threshold")
      ->check(check::real(0.0, 1.0, true));
  sub->add_option("--levels", o->encoder.levels, "finest Reeb graph level R")
      ->check(check::integer(kMinReebLevels, kMaxReebLevels));
  sub->add_option("--quality", o->encoder.quality,
                  "0 = keyframes + node transforms (the paper), 1..9 = residual layer, finer")
      ->check(check::integer(kMinQuality, kMaxQuality));
  sub->add_option("--store-level", o->encoder.store_level,
                  "0 = every frame stores transforms, 1 = only the skim level-1 frames")
      ->check(check::integer(0, 1));
  sub->add_option("--labels", o->encoder.labels_path, "labels.json to annotate classes with")
      ->check(check::non_empty());
  sub->add_option("--max-interpolation-error", o->encoder.advanced.max_interpolation_error_mm,
                  "level-1 skim: a frame is interpolated only within this RMS error, mm")
      ->check(check::real(0.0, 1000.0));
  sub->add_option("--merge-rounds", o->encoder.merge_rounds,
                  "rate-distortion keyframe merging rounds (0: off)")
      ->check(check::integer(0, 8));
  sub->add_option("--tail-rounds", o->encoder.advanced.tail_rounds,
                  "rounds of keyframes for frames far under the mean PSNR (0: off; default 3 "
                  "with residuals, off at --quality 0)")
      ->check(check::integer(0, 8));
  sub->add_option("--tail-margin", o->encoder.advanced.tail_margin_db,
                  "the tail: frames more than this many dB under the mean")
      ->check(check::real(0.0, 100.0));
  sub->add_option("--subdivision-quality", o->encoder.advanced.subdivision_quality,
                  "qualities at or above this subdivide the residual layer once where it helps "
                  "(10: never)")
      ->check(check::integer(1, kMaxQuality + 1));
  sub->add_option("--keyframe-error", o->encoder.keyframe_error_mm,
                  "keyframes are simplified while their surface stays within this many mm of "
                  "the frame's (0: keep every vertex; default: half the residual step, at "
                  "--quality 0 that of --quality 1: 2 mm)")
      ->check(check::real(0.0, 100.0));
  sub->add_flag("--faststart", o->encoder.faststart, "put the index before the data");
  sub->add_flag("--derive-keyframes", o->encoder.advanced.derive_keyframes,
                "derive keyframes from earlier ones where that is cheaper for its quality "
                "(writes format 2.0 when one is derived: 1.0 players cannot read it)");
  sub->add_flag("--json", o->json, "print a JSON summary");
  return [o, &common]() -> int { return run_encode(*o, common); };
});

}  // namespace
}  // namespace t3dv::cli
