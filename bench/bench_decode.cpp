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

struct Args {
  std::string input, given_t3dv;
  std::uint32_t max_frames = 0, seeks = 25, reps = 3;
  int quality = kDefaultQuality, qp = 11, threads = 2;
  bool json = false, cached_only = false;
};

/// --cached-only: the cached-keyframe frame decode of a .t3dv, with and without normals, `reps`
/// timed passes after a warm-up pass.
int cached_only_passes(const Args& a) {
  const std::string& input = a.input;
  if (!ends_with(input, ".t3dv"))
    return fail(input, invalid_argument("--cached-only takes a .t3dv file"));
  auto dec = Decoder::open(input);
  if (!dec.ok()) return fail(input, dec.status());
  for (const bool normals : {true, false}) {
    DecodedFrame frame;
    std::vector<double> ms;
    for (std::uint32_t i = 0; i < dec->frame_count(); ++i)
      if (Status s = dec->decode(FrameIndex(i), frame, normals); !s.ok()) return fail(input, s);
    for (std::uint32_t r = 0; r < a.reps; ++r) {
      for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
        const std::uint64_t loads = dec->stats().keyframe_loads;
        const double c0 = thread_cpu_ms();
        if (Status s = dec->decode(FrameIndex(i), frame, normals); !s.ok()) return fail(input, s);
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

/// The .t3dv decoded and the per-frame Draco streams it is compared with.
struct Inputs {
  std::string t3dv_path;
  std::vector<std::vector<std::uint8_t>> draco_streams;
  std::string draco_source;  ///< where the Draco frames come from, for the report
};

/// Fills `in`: for a .t3dv, the Draco frames are its decoded frames; for a capture, it is
/// encoded at --quality into `work` (or --t3dv names an encoding of it) and the Draco frames are
/// its source frames. Returns 0, or the exit code after printing the error.
int prepare_inputs(const Args& a, const std::string& work, Inputs& in) {
  const std::string& input = a.input;
  in.t3dv_path = input;
  const DracoFrameOptions dopt{a.qp, 10, 7};
  if (ends_with(input, ".t3dv")) {
    auto dec = Decoder::open(input);
    if (!dec.ok()) return fail(input, dec.status());
    DecodedFrame frame;
    for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
      if (Status s = dec->decode(FrameIndex(i), frame, false); !s.ok()) return fail(input, s);
      auto bits = draco_encode_frame(frame.to_mesh(), dopt);
      if (!bits.ok()) return fail("draco", bits.status());
      in.draco_streams.push_back(std::move(*bits));
    }
    in.draco_source = "the .t3dv's decoded frames";
    return 0;
  }
  auto capture = open_capture(input);
  if (!capture.ok()) return fail(input, capture.status());
  if (a.max_frames > 0 && a.max_frames < capture->frame_paths.size()) {
    capture->frame_paths.resize(a.max_frames);
    capture->labels_path.clear();
  }
  if (!a.given_t3dv.empty()) {
    in.t3dv_path = a.given_t3dv;
  } else {
    in.t3dv_path = work + "/capture.t3dv";
    EncoderOptions opt;
    opt.quality = a.quality;
    opt.threads = a.threads;
    std::fprintf(stderr, "  encoding %zu frames at --quality %d\n", capture->frame_paths.size(),
                 a.quality);
    auto summary = encode_capture(*capture, in.t3dv_path, opt);
    if (!summary.ok()) return fail("encode", summary.status());
  }
  for (const std::string& path : capture->frame_paths) {
    auto mesh = read_mesh(path);
    if (!mesh.ok()) return fail(path, mesh.status());
    auto bits = draco_encode_frame(*mesh, dopt);
    if (!bits.ok()) return fail("draco", bits.status());
    in.draco_streams.push_back(std::move(*bits));
  }
  in.draco_source = "the capture's source frames";
  return 0;
}

struct FrameTimes {
  std::vector<double> ms;
  std::uint32_t residual = 0, interpolated = 0;
  double vertices = 0;
};

/// Non-keyframe frames: a warm-up pass loads the keyframes, the second pass is timed (frames
/// that loaded a keyframe excluded).
Result<FrameTimes> steady_pass(Decoder& decoder, bool normals) {
  const std::uint32_t frames = decoder.frame_count();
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
}

/// One Draco decode per frame.
Result<std::vector<double>> draco_frame_times(
    const std::vector<std::vector<std::uint8_t>>& draco_streams) {
  std::vector<double> draco_frame_ms;
  Mesh mesh;
  for (const auto& s : draco_streams) {
    const double c0 = thread_cpu_ms();
    T3DV_RETURN_IF_ERROR(draco_decode_frame(s, mesh));
    draco_frame_ms.push_back(thread_cpu_ms() - c0);
  }
  return draco_frame_ms;
}

struct Playback {
  std::vector<double> t3dv_total, draco_total, t3dv_rss, draco_rss;
  std::uint64_t switches = 0, loads = 0;
};

/// Playback, each in its own process (bench_play), alternating, `reps` times.
Result<Playback> playback(const std::string& t3dv_path, const std::string& blob,
                          std::uint32_t reps) {
  const std::string play = play_exe_path();
  Playback p;
  for (std::uint32_t r = 0; r < reps; ++r) {
    T3DV_ASSIGN_OR_RETURN(const auto a, run_playback_child(play, "t3dv-normals", t3dv_path));
    T3DV_ASSIGN_OR_RETURN(const auto b, run_playback_child(play, "draco", blob));
    p.t3dv_total.push_back(a.cpu_ms_total);
    p.draco_total.push_back(b.cpu_ms_total);
    p.t3dv_rss.push_back(a.peak_rss_mib);
    p.draco_rss.push_back(b.peak_rss_mib);
    p.switches = a.keyframe_switches;
    p.loads = a.keyframe_loads;
  }
  return p;
}

struct Seeks {
  std::vector<double> ms, wall_ms;
};

/// Cold seeks: a new Decoder (the file opened and validated) and one random frame.
Result<Seeks> cold_seeks(const std::string& t3dv_path, std::uint32_t frames, std::uint32_t seeks) {
  Seeks out;
  std::mt19937_64 rng(20091);
  std::uniform_int_distribution<std::uint32_t> pick(0, frames - 1);
  DecodedFrame frame;
  for (std::uint32_t k = 0; k < seeks; ++k) {
    const std::uint32_t f = pick(rng);
    const double c0 = thread_cpu_ms(), w0 = wall_ms();
    auto d = Decoder::open(t3dv_path);
    if (!d.ok()) return d.status();
    T3DV_RETURN_IF_ERROR(d->decode(FrameIndex(f), frame, true));
    out.ms.push_back(thread_cpu_ms() - c0);
    out.wall_ms.push_back(wall_ms() - w0);
  }
  return out;
}

/// Everything the report prints.
struct Report {
  const Args& a;
  const Inputs& in;
  std::string work;
  std::uint32_t frames = 0;
  double fps = 0;
  const FrameTimes& with_normals;
  const FrameTimes& without_normals;
  const std::vector<double>& draco_frame_ms;
  const Playback& play;
  const Seeks& seeks;

  double t3dv_fps() const { return 1000.0 * frames / median(play.t3dv_total); }
  double draco_fps() const {
    return 1000.0 * double(in.draco_streams.size()) / median(play.draco_total);
  }
  double switches_per_s() const { return double(play.switches) / (double(frames) / fps); }
};

void print_json(const Report& r) {
  const double nk = median(r.with_normals.ms), nk_plain = median(r.without_normals.ms);
  const double dk = median(r.draco_frame_ms), seek = median(r.seeks.ms);
  const double t3dv_fps = r.t3dv_fps(), draco_fps = r.draco_fps();
  nlohmann::json j;
  j["input"] = r.a.input;
  j["t3dv"] = r.in.t3dv_path.rfind(r.work, 0) == 0
                  ? "encoded at --quality " + std::to_string(r.a.quality)
                  : r.in.t3dv_path;
  j["draco_frames_from"] = r.in.draco_source;
  j["draco_qp"] = r.a.qp;
  j["frames"] = r.frames;
  j["fps"] = r.fps;
  j["non_keyframe_decode_ms_median"] = nk;
  j["non_keyframe_decode_ms_p95"] = percentile(r.with_normals.ms, 95);
  j["non_keyframe_decode_no_normals_ms_median"] = nk_plain;
  j["non_keyframe_frames_timed"] = r.with_normals.ms.size();
  j["non_keyframe_residual_frames"] = r.with_normals.residual;
  j["non_keyframe_interpolated_frames"] = r.with_normals.interpolated;
  j["decoded_vertices_mean"] = r.with_normals.vertices;
  j["draco_frame_decode_ms_median"] = dk;
  j["playback_t3dv_fps"] = t3dv_fps;
  j["playback_draco_fps"] = draco_fps;
  j["playback_ratio"] = t3dv_fps / draco_fps;
  j["playback_t3dv_peak_rss_mib"] = median(r.play.t3dv_rss);
  j["playback_draco_peak_rss_mib"] = median(r.play.draco_rss);
  j["keyframe_switches"] = r.play.switches;
  j["keyframe_loads"] = r.play.loads;
  j["keyframe_switches_per_second"] = r.switches_per_s();
  j["cold_seek_ms_median"] = seek;
  j["cold_seek_wall_ms_median"] = median(r.seeks.wall_ms);
  j["cold_seek_ratio_to_draco_frame"] = seek / dk;
  std::printf("%s\n", j.dump(2).c_str());
}

void print_text(const Report& r) {
  const double nk = median(r.with_normals.ms), nk_plain = median(r.without_normals.ms);
  const double dk = median(r.draco_frame_ms), seek = median(r.seeks.ms);
  const double t3dv_fps = r.t3dv_fps(), draco_fps = r.draco_fps();
  std::printf(
      "%s: %u frames at %.0f fps; Draco qp %d (cl 7, qt 10) frames from %s\n"
      "CPU time on one thread, medians (playback: %u runs each, alternating)\n",
      r.a.input.c_str(), r.frames, r.fps, r.a.qp, r.in.draco_source.c_str(), r.a.reps);
  std::printf("%-44s %12s %12s %9s  %s\n", "", "t3dv", "Draco", "ratio", "target");
  std::printf("%-44s %12.3f %12.3f %9.2f  %s\n", "frame decode, keyframe cached (ms)", nk, dk,
              nk / dk, nk <= 0.5 ? "<= 0.5 ms PASS" : "<= 0.5 ms FAIL");
  std::printf("%-44s %12.3f %12s %9s\n", "  the same without normals (ms)", nk_plain, "", "");
  std::printf("%-44s %12.1f %12.1f %9.2f  %s\n", "sequential playback (fps)", t3dv_fps, draco_fps,
              t3dv_fps / draco_fps, t3dv_fps / draco_fps >= 16 ? ">= 16x PASS" : ">= 16x FAIL");
  std::printf("%-44s %12.1f %12.1f\n", "  playback peak RSS (MiB)", median(r.play.t3dv_rss),
              median(r.play.draco_rss));
  std::printf("%-44s %12.3f %12.3f %9.2f  %s\n", "cold seek: new Decoder + frame (ms)", seek, dk,
              seek / dk, seek / dk <= 2 ? "<= 2x PASS" : "<= 2x FAIL");
  std::printf(
      "timed non-keyframe frames: %zu (%u with residuals, %u interpolated), %.0f vertices mean\n"
      "keyframe switches in playback: %llu (%.2f per second of video), keyframe loads %llu\n"
      "cold seek wall time median %.3f ms\n",
      r.with_normals.ms.size(), r.with_normals.residual, r.with_normals.interpolated,
      r.with_normals.vertices, (unsigned long long)r.play.switches, r.switches_per_s(),
      (unsigned long long)r.play.loads, median(r.seeks.wall_ms));
}

}  // namespace

int main(int argc, char** argv) {
  t3dv::bench::configure_player_allocator();
  CLI::App app{"t3dv decode speed against per-frame Draco, side by side"};
  Args a;
  app.add_option("input", a.input, "a capture (encoded here) or a .t3dv file")->required();
  app.add_option("--frames", a.max_frames, "use the first N frames of a capture (0 = all)");
  app.add_option("--quality", a.quality, "t3dv --quality for a capture")
      ->check(CLI::Range(kMinQuality, kMaxQuality));
  app.add_option("--draco-qp", a.qp, "Draco position bits of the per-frame baseline")
      ->check(CLI::Range(1, 30));
  app.add_option("--seeks", a.seeks, "cold seeks (random frames)")->check(CLI::Range(1, 100000));
  app.add_option("--reps", a.reps, "playback repetitions (median)")->check(CLI::Range(1, 100));
  app.add_option("-j,--threads", a.threads, "encoder threads (decoding is single-threaded)")
      ->check(CLI::Range(1, 64));
  app.add_option("--t3dv", a.given_t3dv,
                 "with a capture: decode this encoding of it instead of encoding it here");
  app.add_flag("--json", a.json, "print JSON");
  app.add_flag("--cached-only", a.cached_only,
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

  if (a.cached_only) return cached_only_passes(a);

  Inputs in;
  if (const int code = prepare_inputs(a, work, in); code != 0) return code;
  const std::string blob = work + "/draco.bin";
  if (Status s = write_stream_blob(blob, in.draco_streams); !s.ok()) return fail("blob", s);

  auto opened = Decoder::open(in.t3dv_path);
  if (!opened.ok()) return fail(in.t3dv_path, opened.status());
  Decoder decoder = std::move(*opened);
  const std::uint32_t frames = decoder.frame_count();
  if (frames != in.draco_streams.size()) {
    return fail(in.t3dv_path,
                invalid_argument(std::to_string(frames) + " frames, the capture has " +
                                 std::to_string(in.draco_streams.size())));
  }

  auto with_normals = steady_pass(decoder, true);
  if (!with_normals.ok()) return fail("decode", with_normals.status());
  auto without_normals = steady_pass(decoder, false);
  if (!without_normals.ok()) return fail("decode", without_normals.status());
  auto draco_frame_ms = draco_frame_times(in.draco_streams);
  if (!draco_frame_ms.ok()) return fail("draco", draco_frame_ms.status());
  auto play = playback(in.t3dv_path, blob, a.reps);
  if (!play.ok()) return fail("playback", play.status());
  auto seeks = cold_seeks(in.t3dv_path, frames, a.seeks);
  if (!seeks.ok()) return fail("seek", seeks.status());

  const Report report{
      a,     in,    work, frames, decoder.fps(), *with_normals, *without_normals, *draco_frame_ms,
      *play, *seeks};
  if (a.json)
    print_json(report);
  else
    print_text(report);
  return 0;
}
