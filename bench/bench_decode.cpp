// bench_decode CAPTURE_OR_T3DV [--frames N] [--quality Q] [--t3dv FILE] [--draco-qp QP]
// [--seeks N] [--reps N] [-j N] [--json] [--cached-only]
//
// Decode speed of t3dv against per-frame Draco, side by side in one run (CPU time on one
// thread; medians):
// - a non-keyframe frame (its keyframe cached): per-frame decode time over a second sequential
//   pass, frames that loaded a keyframe excluded; with and without normals;
// - whole-file sequential playback (default keyframe cache) against decoding the Draco frames
//   one by one: fps and their ratio, keyframe switches per second of video; each in a child
//   process (bench_play) so its peak RSS is a player's;
// - a cold seek (a new Decoder opened, then one random frame decoded) against one Draco frame
//   decode.
// Given a capture, it is encoded at --quality (or --t3dv names an encoding of it) and the Draco
// frames are its source frames at --draco-qp; given a .t3dv, the Draco frames are its decoded
// frames (same vertex count). --cached-only (a .t3dv): only the cached-keyframe passes, `reps`
// timed passes each, no Draco (for profiling and quick A/B runs).
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "compare_draco.h"
#include "compare_playback.h"
#include "compare_util.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/io.h"

namespace fs = std::filesystem;
using namespace t3dv;
using namespace t3dv::bench;

namespace {

int fail(const std::string& what, const Status& s) {
  std::fprintf(stderr, "bench_decode: %s: %s\n", what.c_str(), s.message().c_str());
  return 1;
}

std::string play_exe_path() {
  std::error_code ec;
  return (fs::read_symlink("/proc/self/exe", ec).parent_path() / "bench_play").string();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  t3dv::bench::configure_player_allocator();
  CLI::App app{"t3dv decode speed against per-frame Draco, side by side"};
  std::string input, given_t3dv;
  std::uint32_t max_frames = 0, seeks = 25, reps = 3;
  int quality = kDefaultQuality, qp = 11, threads = 2;
  bool json = false, cached_only = false;
  app.add_option("input", input, "a capture (encoded here) or a .t3dv file")->required();
  app.add_option("--frames", max_frames, "use the first N frames of a capture (0 = all)");
  app.add_option("--quality", quality, "t3dv --quality for a capture")
      ->check(CLI::Range(kMinQuality, kMaxQuality));
  app.add_option("--draco-qp", qp, "Draco position bits of the per-frame baseline")
      ->check(CLI::Range(1, 30));
  app.add_option("--seeks", seeks, "cold seeks (random frames)")->check(CLI::Range(1, 100000));
  app.add_option("--reps", reps, "playback repetitions (median)")->check(CLI::Range(1, 100));
  app.add_option("-j,--threads", threads, "encoder threads (decoding is single-threaded)")
      ->check(CLI::Range(1, 64));
  app.add_option("--t3dv", given_t3dv,
                 "with a capture: decode this encoding of it instead of encoding it here");
  app.add_flag("--json", json, "print JSON");
  app.add_flag("--cached-only", cached_only,
               "a .t3dv: only the cached-keyframe frame decode, --reps timed passes, no Draco");
  CLI11_PARSE(app, argc, argv);

  char tmpl[] = "/tmp/bench_decode.XXXXXX";
  if (!mkdtemp(tmpl)) return fail("work dir", io_error("mkdtemp failed"));
  const std::string work = tmpl;
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{work};

  if (cached_only) {
    if (!ends_with(input, ".t3dv"))
      return fail(input, invalid_argument("--cached-only takes a .t3dv file"));
    auto dec = Decoder::open(input);
    if (!dec.ok()) return fail(input, dec.status());
    for (const bool normals : {true, false}) {
      DecodedFrame frame;
      std::vector<double> ms;
      for (std::uint32_t i = 0; i < dec->frame_count(); ++i)
        if (Status s = dec->decode(FrameIndex(i), frame, normals); !s.ok()) return fail(input, s);
      for (std::uint32_t r = 0; r < reps; ++r) {
        for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
          const std::uint64_t loads = dec->stats().keyframe_loads;
          const double c0 = thread_cpu_ms();
          if (Status s = dec->decode(FrameIndex(i), frame, normals); !s.ok())
            return fail(input, s);
          const double elapsed = thread_cpu_ms() - c0;
          if (dec->stats().keyframe_loads == loads) ms.push_back(elapsed);
        }
      }
      std::printf("%-44s %12.3f  (p95 %.3f, %zu frames)\n",
                  normals ? "frame decode, keyframe cached (ms)" : "  the same without normals (ms)",
                  median(ms), percentile(ms, 95), ms.size());
    }
    return 0;
  }

  // The .t3dv and the Draco frames.
  std::string t3dv_path = input;
  std::vector<std::vector<std::uint8_t>> draco_streams;
  std::string draco_source;
  const DracoFrameOptions dopt{qp, 10, 7};
  if (ends_with(input, ".t3dv")) {
    auto dec = Decoder::open(input);
    if (!dec.ok()) return fail(input, dec.status());
    DecodedFrame frame;
    for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
      if (Status s = dec->decode(FrameIndex(i), frame, false); !s.ok()) return fail(input, s);
      auto bits = draco_encode_frame(frame.to_mesh(), dopt);
      if (!bits.ok()) return fail("draco", bits.status());
      draco_streams.push_back(std::move(*bits));
    }
    draco_source = "the .t3dv's decoded frames";
  } else {
    auto capture = open_capture(input);
    if (!capture.ok()) return fail(input, capture.status());
    if (max_frames > 0 && max_frames < capture->frame_paths.size()) {
      capture->frame_paths.resize(max_frames);
      capture->labels_path.clear();
    }
    if (!given_t3dv.empty()) {
      t3dv_path = given_t3dv;
    } else {
      t3dv_path = work + "/capture.t3dv";
      EncoderOptions opt;
      opt.quality = quality;
      opt.threads = threads;
      std::fprintf(stderr, "  encoding %zu frames at --quality %d\n", capture->frame_paths.size(),
                   quality);
      auto summary = encode_capture(*capture, t3dv_path, opt);
      if (!summary.ok()) return fail("encode", summary.status());
    }
    for (const std::string& path : capture->frame_paths) {
      auto mesh = read_mesh(path);
      if (!mesh.ok()) return fail(path, mesh.status());
      auto bits = draco_encode_frame(*mesh, dopt);
      if (!bits.ok()) return fail("draco", bits.status());
      draco_streams.push_back(std::move(*bits));
    }
    draco_source = "the capture's source frames";
  }
  const std::string blob = work + "/draco.bin";
  if (Status s = write_stream_blob(blob, draco_streams); !s.ok()) return fail("blob", s);

  auto opened = Decoder::open(t3dv_path);
  if (!opened.ok()) return fail(t3dv_path, opened.status());
  Decoder decoder = std::move(*opened);
  const std::uint32_t frames = decoder.frame_count();
  const double fps = decoder.fps();
  if (frames != draco_streams.size()) {
    return fail(t3dv_path, invalid_argument(std::to_string(frames) + " frames, the capture has " +
                                            std::to_string(draco_streams.size())));
  }

  // 1. Non-keyframe frames: a warm-up pass loads the keyframes, the second pass is timed.
  struct FrameTimes {
    std::vector<double> ms;
    std::uint32_t residual = 0, interpolated = 0;
    double vertices = 0;
  };
  auto steady_pass = [&](bool normals) -> Result<FrameTimes> {
    DecodedFrame frame;
    for (std::uint32_t i = 0; i < frames; ++i) {
      T3DV_RETURN_IF_ERROR(decoder.decode(FrameIndex(i), frame, normals));
    }
    FrameTimes t;
    for (std::uint32_t i = 0; i < frames; ++i) {
      const std::uint64_t loads = decoder.stats().keyframe_loads;
      const double c0 = thread_cpu_ms();
      T3DV_RETURN_IF_ERROR(decoder.decode(FrameIndex(i), frame, normals));
      const double ms = thread_cpu_ms() - c0;
      if (decoder.stats().keyframe_loads != loads) continue;  // not cached: excluded
      t.ms.push_back(ms);
      t.residual += frame.residual;
      t.interpolated += frame.interpolated;
      t.vertices += double(frame.positions.size());
    }
    if (!t.ms.empty()) t.vertices /= double(t.ms.size());
    return t;
  };
  auto with_normals = steady_pass(true);
  if (!with_normals.ok()) return fail("decode", with_normals.status());
  auto without_normals = steady_pass(false);
  if (!without_normals.ok()) return fail("decode", without_normals.status());
  std::vector<double> draco_frame_ms;
  {
    Mesh mesh;
    for (const auto& s : draco_streams) {
      const double c0 = thread_cpu_ms();
      if (Status st = draco_decode_frame(s, mesh); !st.ok()) return fail("draco", st);
      draco_frame_ms.push_back(thread_cpu_ms() - c0);
    }
  }

  // 2. Playback, each in its own process, alternating, `reps` times.
  const std::string play = play_exe_path();
  std::vector<double> t3dv_total, draco_total, t3dv_rss, draco_rss;
  std::uint64_t switches = 0, loads = 0;
  for (std::uint32_t r = 0; r < reps; ++r) {
    auto a = run_playback_child(play, "t3dv-normals", t3dv_path);
    if (!a.ok()) return fail("playback", a.status());
    auto b = run_playback_child(play, "draco", blob);
    if (!b.ok()) return fail("playback", b.status());
    t3dv_total.push_back(a->cpu_ms_total);
    draco_total.push_back(b->cpu_ms_total);
    t3dv_rss.push_back(a->peak_rss_mib);
    draco_rss.push_back(b->peak_rss_mib);
    switches = a->keyframe_switches;
    loads = a->keyframe_loads;
  }
  const double t3dv_fps = 1000.0 * frames / median(t3dv_total);
  const double draco_fps = 1000.0 * double(draco_streams.size()) / median(draco_total);
  const double switches_per_s = double(switches) / (double(frames) / fps);

  // 3. Cold seeks: a new Decoder (the file opened and validated) and one random frame.
  std::vector<double> seek_ms, seek_wall_ms;
  {
    std::mt19937_64 rng(20091);
    std::uniform_int_distribution<std::uint32_t> pick(0, frames - 1);
    DecodedFrame frame;
    for (std::uint32_t k = 0; k < seeks; ++k) {
      const std::uint32_t f = pick(rng);
      const double c0 = thread_cpu_ms(), w0 = wall_ms();
      auto d = Decoder::open(t3dv_path);
      if (!d.ok()) return fail("seek", d.status());
      if (Status s = d->decode(FrameIndex(f), frame, true); !s.ok()) return fail("seek", s);
      seek_ms.push_back(thread_cpu_ms() - c0);
      seek_wall_ms.push_back(wall_ms() - w0);
    }
  }

  const double nk = median(with_normals->ms), nk_plain = median(without_normals->ms);
  const double dk = median(draco_frame_ms), seek = median(seek_ms);
  if (json) {
    nlohmann::json j;
    j["input"] = input;
    j["t3dv"] = t3dv_path.rfind(work, 0) == 0 ? "encoded at --quality " + std::to_string(quality)
                                              : t3dv_path;
    j["draco_frames_from"] = draco_source;
    j["draco_qp"] = qp;
    j["frames"] = frames;
    j["fps"] = fps;
    j["non_keyframe_decode_ms_median"] = nk;
    j["non_keyframe_decode_ms_p95"] = percentile(with_normals->ms, 95);
    j["non_keyframe_decode_no_normals_ms_median"] = nk_plain;
    j["non_keyframe_frames_timed"] = with_normals->ms.size();
    j["non_keyframe_residual_frames"] = with_normals->residual;
    j["non_keyframe_interpolated_frames"] = with_normals->interpolated;
    j["decoded_vertices_mean"] = with_normals->vertices;
    j["draco_frame_decode_ms_median"] = dk;
    j["playback_t3dv_fps"] = t3dv_fps;
    j["playback_draco_fps"] = draco_fps;
    j["playback_ratio"] = t3dv_fps / draco_fps;
    j["playback_t3dv_peak_rss_mib"] = median(t3dv_rss);
    j["playback_draco_peak_rss_mib"] = median(draco_rss);
    j["keyframe_switches"] = switches;
    j["keyframe_loads"] = loads;
    j["keyframe_switches_per_second"] = switches_per_s;
    j["cold_seek_ms_median"] = seek;
    j["cold_seek_wall_ms_median"] = median(seek_wall_ms);
    j["cold_seek_ratio_to_draco_frame"] = seek / dk;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf(
      "%s: %u frames at %.0f fps; Draco qp %d (cl 7, qt 10) frames from %s\n"
      "CPU time on one thread, medians (playback: %u runs each, alternating)\n",
      input.c_str(), frames, fps, qp, draco_source.c_str(), reps);
  std::printf("%-44s %12s %12s %9s  %s\n", "", "t3dv", "Draco", "ratio", "target");
  std::printf("%-44s %12.3f %12.3f %9.2f  %s\n", "frame decode, keyframe cached (ms)", nk, dk,
              nk / dk, nk <= 0.5 ? "<= 0.5 ms PASS" : "<= 0.5 ms FAIL");
  std::printf("%-44s %12.3f %12s %9s\n", "  the same without normals (ms)", nk_plain, "", "");
  std::printf("%-44s %12.1f %12.1f %9.2f  %s\n", "sequential playback (fps)", t3dv_fps, draco_fps,
              t3dv_fps / draco_fps, t3dv_fps / draco_fps >= 16 ? ">= 16x PASS" : ">= 16x FAIL");
  std::printf("%-44s %12.1f %12.1f\n", "  playback peak RSS (MiB)", median(t3dv_rss),
              median(draco_rss));
  std::printf("%-44s %12.3f %12.3f %9.2f  %s\n", "cold seek: new Decoder + frame (ms)", seek, dk,
              seek / dk, seek / dk <= 2 ? "<= 2x PASS" : "<= 2x FAIL");
  std::printf(
      "timed non-keyframe frames: %zu (%u with residuals, %u interpolated), %.0f vertices mean\n"
      "keyframe switches in playback: %llu (%.2f per second of video), keyframe loads %llu\n"
      "cold seek wall time median %.3f ms\n",
      with_normals->ms.size(), with_normals->residual, with_normals->interpolated,
      with_normals->vertices, (unsigned long long)switches, switches_per_s,
      (unsigned long long)loads, median(seek_wall_ms));
  return 0;
}
