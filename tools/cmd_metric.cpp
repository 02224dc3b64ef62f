// t3dv metric REF TEST [--json]: the conformance metric (spec/conformance.md) of a test mesh
// against a reference mesh, or of two captures (frame directories or list files) frame by frame,
// matched by order. Frames are measured in parallel; the output is in frame order and does not
// depend on the thread count.
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

namespace t3dv::cli {
namespace {

struct MetricOptions {
  std::string ref, test;
  bool json = false;
};

Result<FrameMetric> measure_frame(const std::string& ref_path, const std::string& test_path,
                                  TextureChecks& textures) {
  Result<Mesh> ref = read_mesh(ref_path);
  if (!ref.ok()) return ref.status();
  T3DV_RETURN_IF_ERROR(textures.check_mesh(*ref, ref_path));
  Result<Mesh> test = read_mesh(test_path);
  if (!test.ok()) return test.status();
  T3DV_RETURN_IF_ERROR(textures.check_mesh(*test, test_path));
  Result<FrameMetric> m = compare_meshes(*ref, *test);
  if (!m.ok()) return m.status().with_context(ref_path + " vs " + test_path);
  return m;
}

/// JSON number, or null when infinite (identical sets).
nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json to_json(const SequenceMetric& s, const Capture& ref, const Capture& test) {
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < s.frames.size(); ++k) {
    const FrameMetric& f = s.frames[k];
    frames.push_back({{"frame", k},
                      {"ref", ref.frame_paths[k]},
                      {"test", test.frame_paths[k]},
                      {"mse", f.mse},
                      {"mse_ref_to_test", f.mse_ref_to_test},
                      {"mse_test_to_ref", f.mse_test_to_ref},
                      {"psnr_db", finite_or_null(f.psnr_db)},
                      {"rms_mm", f.rms_mm},
                      {"hausdorff_mm", f.hausdorff_mm},
                      {"identical", f.identical()},
                      {"ref_voxels", f.ref_voxels},
                      {"test_voxels", f.test_voxels}});
  }
  nlohmann::ordered_json j;
  j["frames"] = frames;
  j["frame_count"] = s.frames.size();
  j["mean_psnr_db"] = finite_or_null(s.mean_psnr_db);
  j["min_psnr_db"] = finite_or_null(s.min_psnr_db);
  j["psnr_of_mean_mse_db"] = finite_or_null(s.psnr_of_mean_mse_db);
  j["mean_mse"] = s.mean_mse;
  j["identical_frames"] = s.identical_frames;
  return j;
}

std::string db(double v) {
  char buf[32];
  if (std::isfinite(v)) {
    std::snprintf(buf, sizeof buf, "%.3f", v);
  } else {
    std::snprintf(buf, sizeof buf, "inf");
  }
  return buf;
}

void print_text(const SequenceMetric& s) {
  std::printf("%6s %14s %10s %10s %13s %11s %11s\n", "frame", "mse_voxel2", "psnr_db", "rms_mm",
              "hausdorff_mm", "ref_voxels", "test_voxels");
  for (std::size_t k = 0; k < s.frames.size(); ++k) {
    const FrameMetric& f = s.frames[k];
    std::printf("%6zu %14.6f %10s %10.3f %13.3f %11zu %11zu%s\n", k, f.mse, db(f.psnr_db).c_str(),
                f.rms_mm, f.hausdorff_mm, f.ref_voxels, f.test_voxels,
                f.identical() ? "  identical" : "");
  }
  const std::size_t finite = s.frames.size() - s.identical_frames;
  std::printf("mean_psnr_db        %s dB (mean over %zu frames with finite PSNR; %zu identical)\n",
              db(s.mean_psnr_db).c_str(), finite, s.identical_frames);
  std::printf("min_psnr_db         %s dB\n", db(s.min_psnr_db).c_str());
  std::printf("psnr_of_mean_mse_db %s dB (mean MSE %.6f voxel²)\n",
              db(s.psnr_of_mean_mse_db).c_str(), s.mean_mse);
}

int run(const MetricOptions& o, const CommonOptions& common) {
  Result<Capture> ref = open_capture(o.ref, common.fps);
  if (!ref.ok()) return fail("metric", ref.status().with_context("reference"));
  Result<Capture> test = open_capture(o.test, common.fps);
  if (!test.ok()) return fail("metric", test.status().with_context("test"));
  const std::size_t n = ref->frame_paths.size();
  if (n != test->frame_paths.size()) {
    return fail("metric", invalid_argument("frame counts differ: reference " + o.ref + " has " +
                                           std::to_string(n) + " frames, test " + o.test + " has " +
                                           std::to_string(test->frame_paths.size())));
  }
  std::vector<std::optional<Result<FrameMetric>>> results(n);
  TextureChecks textures;
  {
    Progress progress("metric", n, common.quiet);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) {
      results[k] = measure_frame(ref->frame_paths[k], test->frame_paths[k], textures);
      progress.advance();
    });
  }
  std::vector<FrameMetric> frames;
  frames.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    // Report the first failure in frame order, whatever order the threads finished in.
    if (!results[k]->ok()) {
      return fail("metric", results[k]->status().with_context("frame " + std::to_string(k)));
    }
    frames.push_back(results[k]->value());
  }
  Result<SequenceMetric> s = summarize_sequence(std::move(frames));
  if (!s.ok()) return fail("metric", s.status());
  if (o.json) {
    const Status w = write_text_output("-", to_json(*s, *ref, *test).dump(2) + "\n");
    if (!w.ok()) return fail("metric", w);
  } else {
    print_text(*s);
  }
  return kExitOk;
}

CommandRegistration reg("metric", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "metric",
      "Conformance metric (5 mm voxel grid) of TEST against REF: two meshes, or two captures "
      "frame by frame");
  auto opts = std::make_shared<MetricOptions>();
  sub->add_option("ref", opts->ref, "reference mesh, frame directory or capture list")->required();
  sub->add_option("test", opts->test, "test mesh, frame directory or capture list")->required();
  sub->add_flag("--json", opts->json,
                "print JSON (frames: mse, psnr_db, rms_mm, hausdorff_mm, identical; "
                "mean_psnr_db, min_psnr_db, psnr_of_mean_mse_db, identical_frames)");
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
