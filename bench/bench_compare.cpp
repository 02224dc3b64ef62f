// bench_compare CAPTURE... [--frames N] [--qualities 0,1,3,5,7,9] [--draco-qp 7..14] [--json]
// [--svg rd.svg] [-j N] [--work DIR] [--keep]
//
// t3dv at each --quality against per-frame Draco (cl 7, qt 10, with UVs) at each qp, on the
// same frames in one run: every frame decoded back and measured with the conformance metric
// (compare_meshes(source, decoded)); one table of bytes, bits per vertex, PSNR, encode/decode
// time and playback memory; the BD-rate of t3dv against Draco; the issue #6 targets as
// PASS/FAIL lines; the rate–distortion plot as SVG; --json with all of it. With a labels.json
// carrying joints (t3dv synth), the script statistics of issue 23 beside the figures (longest
// hold, recurring poses, keyframe switches per second). Several captures: each in turn, then
// one table of all of them side by side.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "compare_bd_rate.h"
#include "compare_draco.h"
#include "compare_motion.h"
#include "compare_svg.h"
#include "compare_util.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

namespace fs = std::filesystem;
using namespace t3dv;
using namespace t3dv::bench;

namespace {

constexpr int kReferenceQp = 11;  // the yardstick

struct Mode {
  std::string name;
  bool t3dv = false;
  int param = 0;                      // quality or qp
  std::string path;                   // .t3dv file or Draco stream blob
  std::vector<double> psnr;           // per frame
  std::vector<std::uint64_t> bytes;   // per frame (Draco)
  std::vector<double> encode_cpu_ms;  // per frame (Draco)
  std::uint64_t geometry_bytes = 0, texture_bytes = 0;
  double encode_cpu_ms_per_frame = 0, encode_wall_ms_per_frame = 0;
  EncodeSummary summary;                                      // t3dv
  std::vector<std::pair<std::string, double>> stage_wall_ms;  // t3dv encode stages
  double summary_psnr_max_diff = 0;  // |encoder's own PSNR − measured|, over frames it reports
  Playback play;
  // Derived.
  double mean = NAN, p5 = NAN, min = NAN, bpv = NAN, ratio = NAN;
};

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t comma = s.find(',', pos);
    if (comma == std::string::npos) comma = s.size();
    const std::string item = s.substr(pos, comma - pos);
    const std::size_t dots = item.find("..");
    if (dots != std::string::npos) {
      const int a = std::stoi(item.substr(0, dots)), b = std::stoi(item.substr(dots + 2));
      for (int v = a; v <= b; ++v) out.push_back(v);
    } else if (!item.empty()) {
      out.push_back(std::stoi(item));
    }
    pos = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

nlohmann::json num_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// bench_play, next to this program.
std::string play_exe_path() {
  std::error_code ec;
  return (fs::read_symlink("/proc/self/exe", ec).parent_path() / "bench_play").string();
}

// One capture's figures for the side-by-side table.
struct CaptureRow {
  std::string capture;
  std::uint32_t frames = 0;
  double seconds = 0;
  std::optional<MotionStats> motion;
  struct ModeRow {
    std::string name;
    bool t3dv = false;
    double bytes_per_frame = 0, ratio = 0, mean = 0, switches_per_second = 0;
    std::uint32_t keyframes = 0;
  };
  std::vector<ModeRow> modes;
  double bd = NAN;
};

// "keyframe 61.8 %, skin 20.9 %, ..." of a t3dv mode's geometry bytes (its chunks but textures).
std::string chunk_shares(const EncodeSummary& s, std::uint64_t geometry_bytes) {
  std::vector<std::pair<std::uint64_t, std::string>> chunks;
  for (const auto& [name, bytes] : s.chunk_bytes) chunks.emplace_back(bytes, name);
  std::sort(chunks.rbegin(), chunks.rend());
  std::string out;
  char buf[96];
  for (const auto& [bytes, name] : chunks) {
    std::snprintf(buf, sizeof buf, "%s%s %llu B (%.1f %%)", out.empty() ? "" : ", ", name.c_str(),
                  (unsigned long long)bytes, 100.0 * double(bytes) / double(geometry_bytes));
    out += buf;
  }
  return out;
}

int fail(const std::string& what, const Status& s) {
  std::fprintf(stderr, "bench_compare: %s: %s\n", what.c_str(), s.message().c_str());
  return 1;
}

/// The command line, and the lists it names parsed.
struct Args {
  std::vector<std::string> capture_paths;
  std::string qualities_arg = "0,1,3,5,7,9", qp_arg = "7..14", svg_arg, work_arg;
  std::uint32_t max_frames = 0;
  int threads = 2;
  std::uint32_t reps = 3;
  double keyframe_error_mm = -1;
  bool derive_keyframes = false;
  bool json = false, keep = false;
  std::vector<int> qualities, qps;  ///< parse_lists: from qualities_arg and qp_arg
  std::string bd_check;             ///< bd_rate_self_check()'s failure; empty: it passed
};

/// Parses --qualities and --draco-qp into a.qualities and a.qps (the reference qp added: the
/// ratio column needs it). Returns 0, or 2 after printing what is wrong.
int parse_lists(Args& a) {
  try {
    a.qualities = parse_list(a.qualities_arg);
    a.qps = parse_list(a.qp_arg);
  } catch (const std::exception&) {
    std::fprintf(stderr, "bench_compare: bad --qualities or --draco-qp list\n");
    return 2;
  }
  for (int q : a.qualities) {
    if (q < kMinQuality || q > kMaxQuality) {
      std::fprintf(stderr, "bench_compare: quality %d outside %d..%d\n", q, kMinQuality,
                   kMaxQuality);
      return 2;
    }
  }
  for (int qp : a.qps) {
    if (qp < 1 || qp > 30) {
      std::fprintf(stderr, "bench_compare: qp %d outside 1..30\n", qp);
      return 2;
    }
  }
  if (std::find(a.qps.begin(), a.qps.end(), kReferenceQp) == a.qps.end()) {
    a.qps.push_back(kReferenceQp);  // the ratio column needs it
    std::sort(a.qps.begin(), a.qps.end());
  }
  return 0;
}

/// One line of the issue #6 targets.
struct Check {
  std::string name;
  bool measured = false, pass = false;
  std::string detail;
};

/// One capture's run: its frames, the modes measured on them, and what each stage adds.
struct CaptureRun {
  CaptureRun(const Args& args, std::string path, std::size_t i)
      : a(args), capture_path(std::move(path)), index(i) {}

  const Args& a;
  std::string capture_path;
  std::size_t index = 0;
  Capture capture;
  std::uint32_t frames = 0;
  std::string work;
  bool remove_work = false;
  std::vector<Mode> modes;
  double analysis_cpu_ms = 0, analysis_wall_ms = 0;
  std::vector<std::uint64_t> source_vertices;                   ///< per frame
  std::vector<std::vector<std::vector<std::uint8_t>>> streams;  ///< per mode: Draco's frames
  std::uint64_t total_vertices = 0;
  std::vector<RdPoint> t3dv_curve, draco_curve;
  double bd = NAN;
  std::vector<Check> checks;
  CaptureRow row;
};

/// The capture (cut to --frames), its script statistics, the work directory and the modes:
/// t3dv at each quality, then Draco at each qp.
int open_run(CaptureRun& run) {
  const Args& a = run.a;
  run.row.capture = run.capture_path;
  auto opened = open_capture(run.capture_path);
  if (!opened.ok()) return fail("capture", opened.status());
  run.capture = std::move(*opened);
  Capture& capture = run.capture;
  // The script statistics, from labels.json's joints (synth captures; others have none).
  if (!capture.labels_path.empty()) {
    auto motion = labels_motion_stats(capture.labels_path, a.max_frames);
    if (motion.ok()) {
      run.row.motion = *motion;
    } else {
      std::fprintf(stderr, "  no script statistics: %s\n", motion.status().message().c_str());
    }
  }
  if (a.max_frames > 0 && a.max_frames < capture.frame_paths.size()) {
    capture.frame_paths.resize(a.max_frames);
    capture.labels_path.clear();  // its frame count no longer matches
  }
  const std::uint32_t frames = run.frames = std::uint32_t(capture.frame_paths.size());

  run.work = a.work_arg.empty() || a.capture_paths.size() == 1
                 ? a.work_arg
                 : a.work_arg + "/" + std::to_string(run.index);
  if (run.work.empty()) {
    char tmpl[] = "/tmp/bench_compare.XXXXXX";
    if (!mkdtemp(tmpl)) return fail("work dir", io_error("mkdtemp failed"));
    run.work = tmpl;
    run.remove_work = !a.keep;
  } else {
    fs::create_directories(run.work);
  }

  std::vector<Mode>& modes = run.modes;
  for (int q : a.qualities) {
    Mode m;
    m.name = "t3dv q" + std::to_string(q);
    m.t3dv = true;
    m.param = q;
    m.path = run.work + "/q" + std::to_string(q) + ".t3dv";
    modes.push_back(std::move(m));
  }
  for (int qp : a.qps) {
    Mode m;
    m.name = "draco qp" + std::to_string(qp);
    m.param = qp;
    m.path = run.work + "/draco_qp" + std::to_string(qp) + ".bin";
    modes.push_back(std::move(m));
  }
  for (Mode& m : modes) {
    m.psnr.assign(frames, NAN);
    m.bytes.assign(frames, 0);
    m.encode_cpu_ms.assign(frames, NAN);
  }
  return 0;
}

/// 1. t3dv encodes (each with -j threads). The analysis (μ + aMRG of every frame) does not
///    depend on --quality: it runs once and every encode reuses it (--analysis); its time is
///    added to each mode's encode time.
int encode_t3dv_modes(CaptureRun& run) {
  const Args& a = run.a;
  const std::uint32_t frames = run.frames;
  const std::string analysis_path = run.work + "/analysis.t3da";
  if (!a.qualities.empty()) {
    std::fprintf(stderr, "  analyse %u frames\n", frames);
    const double c0 = process_cpu_ms(), w0 = wall_ms();
    CaptureAnalysisOptions ao;
    ao.topology.levels = EncoderOptions{}.levels;
    ao.threads = a.threads;
    auto analysis = analyze_capture(run.capture, ao);
    if (!analysis.ok()) return fail("analysis", analysis.status());
    const Status s = write_analysis(*analysis, analysis_path);
    if (!s.ok()) return fail("analysis", s);
    run.analysis_cpu_ms = process_cpu_ms() - c0;
    run.analysis_wall_ms = wall_ms() - w0;
  }
  for (Mode& m : run.modes) {
    if (!m.t3dv) continue;
    EncoderOptions opt;
    opt.quality = m.param;
    opt.threads = a.threads;
    opt.analysis_path = analysis_path;
    opt.keyframe_error_mm = a.keyframe_error_mm;
    opt.advanced.derive_keyframes = a.derive_keyframes;
    std::string stage;
    double stage_start = wall_ms();
    auto end_stage = [&] {
      if (!stage.empty()) m.stage_wall_ms.emplace_back(stage, wall_ms() - stage_start);
    };
    opt.progress = [&](const std::string& s, std::size_t, std::size_t) {
      if (s != stage) {
        end_stage();
        stage = s;
        stage_start = wall_ms();
        std::fprintf(stderr, "  %s: %s\n", m.name.c_str(), s.c_str());
      }
    };
    const double c0 = process_cpu_ms(), w0 = wall_ms();
    auto summary = encode_capture(run.capture, m.path, opt);
    end_stage();
    if (!summary.ok()) return fail(m.name + " encode", summary.status());
    m.encode_cpu_ms_per_frame = (process_cpu_ms() - c0 + run.analysis_cpu_ms) / frames;
    m.encode_wall_ms_per_frame = (wall_ms() - w0 + run.analysis_wall_ms) / frames;
    m.summary = *summary;
    m.geometry_bytes = summary->file_bytes - summary->texture_bytes;
    m.texture_bytes = summary->texture_bytes;
    std::fprintf(stderr, "%s: %llu geometry bytes, %.0f ms/frame wall\n", m.name.c_str(),
                 (unsigned long long)m.geometry_bytes, m.encode_wall_ms_per_frame);
  }
  return 0;
}

/// 2. Per frame, in parallel: the source's voxels once, Draco at every qp (encode, decode),
///    every t3dv file decoded; everything measured against the source. Returns the first error.
Status measure_frames(CaptureRun& run) {
  const std::uint32_t frames = run.frames;
  const Capture& capture = run.capture;
  std::vector<Mode>& modes = run.modes;
  std::vector<std::uint64_t>& source_vertices = run.source_vertices;
  std::vector<std::vector<std::vector<std::uint8_t>>>& streams = run.streams;
  source_vertices.assign(frames, 0);
  streams.assign(modes.size(), {});
  for (std::size_t k = 0; k < modes.size(); ++k) {
    if (!modes[k].t3dv) streams[k].resize(frames);
  }
  std::atomic<std::uint32_t> done{0};
  std::mutex error_mutex;
  Status first_error;
  auto worker = [&](std::uint32_t begin, std::uint32_t end) {
    auto record = [&](const Status& s) {
      std::lock_guard lock(error_mutex);
      if (first_error.ok()) first_error = s;
    };
    std::vector<std::optional<Decoder>> decoders(modes.size());
    for (std::size_t k = 0; k < modes.size(); ++k) {
      if (!modes[k].t3dv) continue;
      auto d = Decoder::open(modes[k].path);
      if (!d.ok()) return record(d.status().with_context(modes[k].name));
      decoders[k].emplace(std::move(*d));
    }
    DecodedFrame decoded;
    Mesh draco_mesh;
    for (std::uint32_t f = begin; f < end; ++f) {
      {
        std::lock_guard lock(error_mutex);
        if (!first_error.ok()) return;
      }
      auto src = read_mesh(capture.frame_paths[f]);
      if (!src.ok()) return record(src.status());
      source_vertices[f] = src->vertex_count();
      auto grid = grid_for_reference(*src);
      if (!grid.ok()) return record(grid.status());
      auto ref = voxelize(*src, *grid);
      if (!ref.ok()) return record(ref.status());
      auto measure = [&](const Mesh& test) -> Result<double> {
        T3DV_ASSIGN_OR_RETURN(VoxelSet t, voxelize(test, *grid));
        T3DV_ASSIGN_OR_RETURN(FrameMetric m, compare_voxel_sets(*ref, t, grid->voxel));
        return m.psnr_db;
      };
      for (std::size_t k = 0; k < modes.size(); ++k) {
        Mode& m = modes[k];
        Result<double> psnr = 0.0;
        if (m.t3dv) {
          const Status s = decoders[k]->decode(FrameIndex(f), decoded, false);
          if (!s.ok()) return record(s.with_context(m.name));
          psnr = measure(decoded.to_mesh());
        } else {
          const double c0 = thread_cpu_ms();
          auto bits = draco_encode_frame(*src, {m.param, 10, 7});
          m.encode_cpu_ms[f] = thread_cpu_ms() - c0;
          if (!bits.ok()) return record(bits.status().with_context(m.name));
          const Status s = draco_decode_frame(*bits, draco_mesh);
          if (!s.ok()) return record(s.with_context(m.name));
          m.bytes[f] = bits->size();
          streams[k][f] = std::move(*bits);
          psnr = measure(draco_mesh);
        }
        if (!psnr.ok()) return record(psnr.status().with_context(m.name));
        m.psnr[f] = *psnr;
      }
      const std::uint32_t d = ++done;
      if (d % std::max(1u, frames / 10) == 0 || d == frames) {
        std::fprintf(stderr, "  metric: %u / %u frames\n", d, frames);
      }
    }
  };
  const std::uint32_t n = std::uint32_t(std::min<std::uint32_t>(run.a.threads, frames));
  std::vector<std::thread> pool;
  for (std::uint32_t t = 0; t < n; ++t) {
    pool.emplace_back(worker, std::uint32_t(std::uint64_t(frames) * t / n),
                      std::uint32_t(std::uint64_t(frames) * (t + 1) / n));
  }
  for (auto& th : pool) th.join();
  return first_error;
}

/// Cross-check: the metric with compare_meshes itself on frame 0 (the cached reference voxels
/// must give the same number). False when it differs.
bool metric_cross_check(const CaptureRun& run) {
  auto src = read_mesh(run.capture.frame_paths[0]);
  Mesh dm;
  if (src.ok() && draco_decode_frame(run.streams[run.modes.size() - 1][0], dm).ok()) {
    auto m = compare_meshes(*src, dm);
    if (!m.ok() || m->psnr_db != run.modes.back().psnr[0]) return false;
  }
  return true;
}

/// 3. Draco totals, stream blobs, playback of every mode in its own process (the median of
///    --reps runs).
int totals_and_playback(CaptureRun& run) {
  const std::uint32_t frames = run.frames;
  const std::string exe = play_exe_path();
  for (std::size_t k = 0; k < run.modes.size(); ++k) {
    Mode& m = run.modes[k];
    if (!m.t3dv) {
      m.geometry_bytes = 0;
      for (auto b : m.bytes) m.geometry_bytes += b;
      double cpu = 0;
      for (double c : m.encode_cpu_ms) cpu += c;
      m.encode_cpu_ms_per_frame = cpu / frames;
      m.encode_wall_ms_per_frame = NAN;  // measured per frame inside the metric pass
      const Status s = write_stream_blob(m.path, run.streams[k]);
      if (!s.ok()) return fail(m.name, s);
      run.streams[k].clear();
      run.streams[k].shrink_to_fit();
    } else {
      for (std::uint32_t f = 0; f < frames && f < m.summary.psnr_db.size(); ++f) {
        const double a = m.summary.psnr_db[f], b = m.psnr[f];
        if (std::isfinite(a) && std::isfinite(b)) {
          m.summary_psnr_max_diff = std::max(m.summary_psnr_max_diff, std::abs(a - b));
        }
      }
    }
    std::vector<Playback> runs;
    for (std::uint32_t r = 0; r < run.a.reps; ++r) {
      auto play = run_playback_child(exe, m.t3dv ? "t3dv" : "draco", m.path);
      if (!play.ok()) return fail(m.name + " playback", play.status());
      runs.push_back(std::move(*play));
    }
    std::sort(runs.begin(), runs.end(),
              [](const Playback& a, const Playback& b) { return a.cpu_ms_total < b.cpu_ms_total; });
    m.play = std::move(runs[runs.size() / 2]);
  }
  return 0;
}

/// 4. Derived figures: PSNR statistics, bits per vertex, the ratio to Draco at the reference
///    qp, the two rate-distortion curves and the BD-rate between them.
void derive_figures(CaptureRun& run) {
  std::vector<Mode>& modes = run.modes;
  run.total_vertices = 0;
  for (auto v : run.source_vertices) run.total_vertices += v;
  const Mode* ref = nullptr;
  for (const Mode& m : modes) {
    if (!m.t3dv && m.param == kReferenceQp) ref = &m;
  }
  for (Mode& m : modes) {
    m.mean = mean_finite(m.psnr);
    m.p5 = percentile(m.psnr, 5);
    m.min = percentile(m.psnr, 0);
    m.bpv = 8.0 * double(m.geometry_bytes) / double(run.total_vertices);
    m.ratio = double(m.geometry_bytes) / double(ref->geometry_bytes);
  }
  for (const Mode& m : modes) {
    (m.t3dv ? run.t3dv_curve : run.draco_curve)
        .push_back({double(m.geometry_bytes) / run.frames, m.mean});
  }
  run.bd = bd_rate_percent(run.draco_curve, run.t3dv_curve);
}

/// 5. The issue #6 targets.
std::vector<Check> target_checks(const CaptureRun& run) {
  const std::vector<Mode>& modes = run.modes;
  const double bd = run.bd;
  std::vector<Check> checks;
  auto find_t3dv = [&](int q) -> const Mode* {
    for (const Mode& m : modes) {
      if (m.t3dv && m.param == q) return &m;
    }
    return nullptr;
  };
  char buf[256];
  auto size_check = [&](const std::string& name, const Mode* m, double max_ratio, double min_psnr) {
    Check c{name, false, false, ""};
    if (m) {
      c.measured = true;
      c.pass = m->ratio <= max_ratio && m->mean >= min_psnr;
      std::snprintf(buf, sizeof buf, "%s: %.3f x Draco qp11 (<= %.3f), mean %.2f dB (>= %.0f)",
                    m->name.c_str(), m->ratio, max_ratio, m->mean, min_psnr);
      c.detail = buf;
    } else {
      c.detail = "quality not in --qualities";
    }
    checks.push_back(c);
  };
  size_check("paper mode <= 1/6 of Draco qp11 at >= 55 dB", find_t3dv(0), 1.0 / 6, 55);
  size_check("default quality <= 1/3 of Draco qp11 at >= 60 dB", find_t3dv(kDefaultQuality),
             1.0 / 3, 60);
  {
    Check c{"highest quality >= 64 dB at <= 0.7x Draco qp11", false, false, ""};
    const Mode* m = find_t3dv(kMaxQuality);
    if (m) {
      c.measured = true;
      c.pass = m->mean >= 64 && m->ratio <= 0.7;
      std::snprintf(buf, sizeof buf, "%s: mean %.2f dB (>= 64), %.3f x Draco qp11 (<= 0.7)",
                    m->name.c_str(), m->mean, m->ratio);
      c.detail = buf;
    } else {
      c.detail = "quality 9 not in --qualities";
    }
    checks.push_back(c);
  }
  for (const Mode& m : modes) {
    if (!m.t3dv) continue;
    Check c{"p5 >= mean - 5 dB (" + m.name + ")", true, m.p5 >= m.mean - 5, ""};
    std::snprintf(buf, sizeof buf, "p5 %.2f dB, mean %.2f dB", m.p5, m.mean);
    c.detail = buf;
    checks.push_back(c);
  }
  // The residual guard, end to end: every decoded frame at least as good as its skinned
  // keyframe alone (the encoder's measurement of the same file). Paper mode is no reference
  // for this: each quality simplifies its keyframes to its own bound.
  for (const Mode& m : modes) {
    if (!m.t3dv || m.param == 0) continue;
    std::uint32_t worse = 0;
    for (std::uint32_t f = 0; f < run.frames && f < m.summary.psnr_without_residual_db.size(); ++f)
      worse += m.psnr[f] < m.summary.psnr_without_residual_db[f];
    Check c{"no frame worse with residuals than without (" + m.name + ")", true, worse == 0, ""};
    c.detail = std::to_string(worse) + " frames worse";
    checks.push_back(c);
  }
  {
    // No overlap means t3dv never reaches Draco's quality range (or the reverse): the goal is
    // not met, and the ranges say by how much.
    Check c{"BD-rate t3dv vs Draco <= -50 %", true, std::isfinite(bd) && bd <= -50, ""};
    auto range = [](const std::vector<RdPoint>& curve) {
      double lo = INFINITY, hi = -INFINITY;
      for (const RdPoint& p : curve) {
        if (std::isfinite(p.psnr_db)) lo = std::min(lo, p.psnr_db), hi = std::max(hi, p.psnr_db);
      }
      return std::pair(lo, hi);
    };
    const auto [tl, th] = range(run.t3dv_curve);
    const auto [dl, dh] = range(run.draco_curve);
    if (std::isfinite(bd)) {
      std::snprintf(buf, sizeof buf, "%.1f %% (over %.2f..%.2f dB)", bd, std::max(tl, dl),
                    std::min(th, dh));
    } else {
      std::snprintf(buf, sizeof buf,
                    "not measurable: PSNR ranges do not overlap (t3dv %.2f..%.2f dB, Draco "
                    "%.2f..%.2f dB)",
                    tl, th, dl, dh);
    }
    c.detail = buf;
    checks.push_back(c);
  }
  return checks;
}

/// --svg: the rate-distortion plot, one file per capture when there are several.
int write_plot(const CaptureRun& run) {
  const Args& a = run.a;
  const std::string svg_path =
      a.svg_arg.empty() || a.capture_paths.size() == 1
          ? a.svg_arg
          : (fs::path(a.svg_arg).parent_path() /
             (fs::path(a.svg_arg).stem().string() + "-" + std::to_string(run.index) +
              fs::path(a.svg_arg).extension().string()))
                .string();
  if (svg_path.empty()) return 0;
  PlotSeries t, d;
  t.name = "t3dv (--quality)", t.colour = "#d62728";
  d.name = "Draco per frame (qp)", d.colour = "#1f77b4";
  for (const Mode& m : run.modes) {
    PlotSeries& s = m.t3dv ? t : d;
    s.x.push_back(m.bpv);
    s.y.push_back(m.mean);
    s.point_labels.push_back((m.t3dv ? "q" : "qp") + std::to_string(m.param));
  }
  PlotOptions po;
  char buf[256];
  std::snprintf(buf, sizeof buf, "Rate-distortion, %u frames (BD-rate %.1f %%)", run.frames,
                run.bd);
  po.title = buf;
  po.x_label = "geometry bits per vertex per frame (log scale)";
  po.y_label = "mean PSNR, dB (t3dv metric)";
  po.log_x = true;
  const std::string svg = render_svg_plot({t, d}, po);
  const Status s = write_file_atomic(svg_path, svg.data(), svg.size());
  if (!s.ok()) return fail("svg", s);
  return 0;
}

/// The capture's line of the side-by-side table: the t3dv modes and Draco at the reference qp.
void fill_row(CaptureRun& run) {
  const double seconds = run.frames / run.capture.fps;
  CaptureRow& row = run.row;
  row.frames = run.frames;
  row.seconds = seconds;
  row.bd = run.bd;
  for (const Mode& m : run.modes) {
    if (!m.t3dv && m.param != kReferenceQp) continue;
    row.modes.push_back({m.name, m.t3dv, double(m.geometry_bytes) / run.frames, m.ratio, m.mean,
                         double(m.play.keyframe_switches) / seconds, m.summary.keyframe_count});
  }
}

/// --json: everything of one capture.
nlohmann::json capture_json(const CaptureRun& run) {
  const Args& a = run.a;
  const std::uint32_t frames = run.frames;
  const double vertices_per_frame = double(run.total_vertices) / frames;
  const double seconds = frames / run.capture.fps;
  nlohmann::json j;
  j["capture"] = run.capture_path;
  j["frames"] = frames;
  j["threads"] = a.threads;
  j["source_vertices_per_frame"] = vertices_per_frame;
  j["fps"] = run.capture.fps;
  if (run.row.motion) {
    const MotionStats& ms = *run.row.motion;
    j["script_stats"] = {{"longest_hold_s", ms.longest_hold_seconds},
                         {"still_fraction", ms.still_fraction},
                         {"recurring_fraction", ms.recurring_fraction},
                         {"exact_repeat_frames", ms.exact_repeat_frames},
                         {"nearest_far_pose_median_m", ms.nearest_far_median},
                         {"nearest_far_pose_min_m", ms.nearest_far_min},
                         {"mean_joint_speed_m_s", ms.mean_joint_speed}};
  }
  j["reference"] = "draco qp" + std::to_string(kReferenceQp);
  j["bd_rate_percent"] = num_or_null(run.bd);
  j["bd_rate_self_check"] = a.bd_check.empty() ? "pass" : a.bd_check;
  j["peak_rss_mib"] = peak_rss_mib();
  for (const Mode& m : run.modes) {
    nlohmann::json r;
    r["mode"] = m.name;
    r["codec"] = m.t3dv ? "t3dv" : "draco";
    r[m.t3dv ? "quality" : "qp"] = m.param;
    r["geometry_bytes"] = m.geometry_bytes;
    r["geometry_bytes_per_frame"] = double(m.geometry_bytes) / frames;
    r["texture_bytes"] = m.texture_bytes;
    r["bits_per_vertex"] = m.bpv;
    r["ratio_to_reference"] = m.ratio;
    r["mean_psnr_db"] = num_or_null(m.mean);
    r["p5_psnr_db"] = num_or_null(m.p5);
    r["min_psnr_db"] = num_or_null(m.min);
    r["encode_cpu_ms_per_frame"] = m.encode_cpu_ms_per_frame;
    r["encode_wall_ms_per_frame"] = num_or_null(m.encode_wall_ms_per_frame);
    r["decode_cpu_ms_per_frame"] = m.play.cpu_ms_total / frames;
    r["decode_wall_ms_per_frame"] = m.play.wall_ms_total / frames;
    r["playback_fps"] = 1000.0 * frames / m.play.cpu_ms_total;
    r["playback_peak_rss_mib"] = m.play.peak_rss_mib;
    r["keyframe_switches"] = m.play.keyframe_switches;
    r["keyframe_switches_per_second"] = double(m.play.keyframe_switches) / seconds;
    nlohmann::json psnr = nlohmann::json::array();
    for (double p : m.psnr) psnr.push_back(num_or_null(p));
    r["frame_psnr_db"] = psnr;
    if (m.t3dv) {
      r["chunk_bytes"] = m.summary.chunk_bytes;
      r["keyframes"] = m.summary.keyframe_count;
      r["derived_keyframes"] = m.summary.derived_keyframe_count;
      r["classes"] = m.summary.class_count;
      r["encoder_psnr_max_abs_diff_db"] = m.summary_psnr_max_diff;
      r["analysis_wall_ms"] = run.analysis_wall_ms;
      for (const auto& [name, ms] : m.stage_wall_ms) r["stage_wall_ms"][name] = ms;
    } else {
      r["frame_bytes"] = m.bytes;
    }
    j["modes"].push_back(r);
  }
  for (const Check& c : run.checks) {
    j["checks"].push_back({{"check", c.name},
                           {"result", c.measured ? (c.pass ? "PASS" : "FAIL") : "SKIP"},
                           {"detail", c.detail}});
  }
  return j;
}

/// The text report of one capture: the script statistics, the table of modes, the t3dv
/// modes' details, the BD-rate and the targets.
void print_capture_text(const CaptureRun& run) {
  const Args& a = run.a;
  const std::uint32_t frames = run.frames;
  const double vertices_per_frame = double(run.total_vertices) / frames;
  const double seconds = frames / run.capture.fps;
  std::printf("%s: %u frames, %.0f vertices/frame, -j %d\n", run.capture_path.c_str(), frames,
              vertices_per_frame, a.threads);
  const MotionStatsOptions mo;
  if (run.row.motion) {
    std::printf(
        "script statistics: %s (still: every joint < %.2f m/s; same pose / exact repeat: every "
        "joint within %.0f / %.0f mm, pelvis-centred and heading removed, of a frame > %.0f s "
        "away)\n",
        format_motion_stats(*run.row.motion).c_str(), mo.hold_speed, 1000 * mo.recur_distance,
        1000 * mo.exact_distance, mo.recur_gap);
  } else {
    std::printf("script statistics: none (no joints in a labels.json)\n");
  }
  std::printf("%-12s %12s %9s %7s %7s %10s %7s %7s %7s %8s %8s %8s %7s\n", "mode", "geom bytes",
              "B/frame", "bpv", "x qp11", "tex bytes", "mean dB", "p5 dB", "min dB", "enc ms/f",
              "dec ms/f", "fps", "RSS MiB");
  for (const Mode& m : run.modes) {
    std::printf("%-12s %12llu %9.0f %7.3f %7.3f %10llu %7.2f %7.2f %7.2f %8.1f %8.2f %8.1f %7.1f\n",
                m.name.c_str(), (unsigned long long)m.geometry_bytes,
                double(m.geometry_bytes) / frames, m.bpv, m.ratio,
                (unsigned long long)m.texture_bytes, m.mean, m.p5, m.min, m.encode_cpu_ms_per_frame,
                m.play.cpu_ms_total / frames, 1000.0 * frames / m.play.cpu_ms_total,
                m.play.peak_rss_mib);
  }
  std::printf(
      "enc ms/f: CPU time per frame (t3dv: the whole encode over all threads, including the "
      "shared analysis; Draco: one frame's encode).\n"
      "dec ms/f, fps: sequential playback on one thread, CPU time, median of %u runs (t3dv "
      "without normals; Draco decoded to positions, UVs, triangles); RSS: that playback "
      "process's peak.\n",
      a.reps);
  for (const Mode& m : run.modes) {
    if (!m.t3dv) continue;
    std::printf(
        "%s: encode %.1f ms/frame wall at -j %d; %u classes, %u keyframes (%u derived); %llu "
        "keyframe switches in playback (%.2f per second of video); encoder-reported PSNR "
        "differs from measured by <= %.3f dB\n",
        m.name.c_str(), m.encode_wall_ms_per_frame, a.threads, m.summary.class_count,
        m.summary.keyframe_count, m.summary.derived_keyframe_count,
        (unsigned long long)m.play.keyframe_switches, double(m.play.keyframe_switches) / seconds,
        m.summary_psnr_max_diff);
    std::printf("  bytes by chunk: %s\n", chunk_shares(m.summary, m.geometry_bytes).c_str());
    std::printf("  stages (wall s): analyse %.1f (shared)", run.analysis_wall_ms / 1000);
    for (const auto& [name, ms] : m.stage_wall_ms)
      std::printf(", %s %.1f", name.c_str(), ms / 1000);
    std::printf("\n");
  }
  std::printf("BD-rate t3dv vs Draco (geometry bytes/frame, mean PSNR): %.1f %%\n", run.bd);
  std::printf("peak RSS of this process: %.0f MiB\n", peak_rss_mib());
  for (const Check& c : run.checks) {
    std::printf("%s  %s: %s\n", c.measured ? (c.pass ? "PASS" : "FAIL") : "SKIP", c.name.c_str(),
                c.detail.c_str());
  }
}

/// One capture, stage by stage; its report is printed (text, or JSON for a single capture) or
/// added to `all_json`, and its row to `rows`. Returns 0, or the exit code of a failure.
int run_capture(const Args& a, std::size_t index, std::vector<CaptureRow>& rows,
                nlohmann::json& all_json) {
  CaptureRun run(a, a.capture_paths[index], index);
  if (const int rc = open_run(run); rc != 0) return rc;
  if (const int rc = encode_t3dv_modes(run); rc != 0) return rc;
  if (const Status s = measure_frames(run); !s.ok()) return fail("measure", s);
  if (!metric_cross_check(run)) {
    std::fprintf(stderr, "bench_compare: metric cross-check on frame 0 failed\n");
    return 1;
  }
  if (const int rc = totals_and_playback(run); rc != 0) return rc;
  derive_figures(run);
  run.checks = target_checks(run);
  if (const int rc = write_plot(run); rc != 0) return rc;
  fill_row(run);
  if (a.json) {
    nlohmann::json j = capture_json(run);
    if (a.capture_paths.size() == 1) {
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      all_json.push_back(std::move(j));
    }
  } else {
    print_capture_text(run);
  }
  if (run.remove_work) {
    std::error_code ec;
    fs::remove_all(run.work, ec);
  } else {
    std::fprintf(stderr, "encoded files kept in %s\n", run.work.c_str());
  }
  rows.push_back(std::move(run.row));
  return 0;
}

/// All captures side by side: the script statistics, then per mode the figures of issue 23.
void print_side_by_side(const std::vector<CaptureRow>& rows) {
  std::printf(
      "All captures side by side (hold: longest, s; recur: frames whose pose recurs > 1 s "
      "away; exact: exact repeats; sw/s: keyframe switches per second of video)\n");
  std::printf("%-28s %6s %7s %6s  %-12s %9s %7s %7s %9s %6s %8s\n", "capture", "hold s", "recur %",
              "exact", "mode", "B/frame", "x qp11", "mean dB", "kf/frames", "sw/s", "BD-rate");
  for (const CaptureRow& r : rows) {
    std::string name = r.capture;
    while (name.size() > 1 && name.back() == '/') name.pop_back();
    name = fs::path(name).filename().string();
    char stats[64] = "     -       -      -";
    if (r.motion) {
      std::snprintf(stats, sizeof stats, "%6.2f %7.1f %6u", r.motion->longest_hold_seconds,
                    100 * r.motion->recurring_fraction, r.motion->exact_repeat_frames);
    }
    for (std::size_t k = 0; k < r.modes.size(); ++k) {
      const auto& m = r.modes[k];
      char kf[32] = "-";
      if (m.t3dv) std::snprintf(kf, sizeof kf, "%u/%u", m.keyframes, r.frames);
      char bd[32] = "";
      if (k == 0) std::snprintf(bd, sizeof bd, "%.1f %%", r.bd);
      std::printf("%-28s %s  %-12s %9.0f %7.3f %7.2f %9s %6.2f %8s\n", k == 0 ? name.c_str() : "",
                  k == 0 ? stats : "                     ", m.name.c_str(), m.bytes_per_frame,
                  m.ratio, m.mean, kf,
                  m.t3dv ? m.switches_per_second : double(r.frames) / r.seconds, bd);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"t3dv against per-frame Draco on the same frames, in one run"};
  Args a;
  app.add_option("captures", a.capture_paths,
                 "capture directories, frame lists or meshes (several: one after the other, then "
                 "a table of all side by side)")
      ->required();
  app.add_option("--frames", a.max_frames, "use the first N frames (0 = all)");
  app.add_option("--qualities", a.qualities_arg, "t3dv --quality values, e.g. 0,1,3,5,7,9");
  app.add_option("--draco-qp", a.qp_arg, "Draco position bits, e.g. 7..14 or 9,11,13");
  app.add_flag("--json", a.json, "print the results as JSON instead of the table");
  app.add_option("--svg", a.svg_arg, "write the rate-distortion plot here");
  app.add_option("-j,--threads", a.threads, "threads (t3dv encode, metric, Draco encode)")
      ->check(CLI::Range(1, 64));
  app.add_option("--work", a.work_arg, "directory for the encoded files (default: a temp dir)");
  app.add_flag("--keep", a.keep, "keep the encoded files");
  app.add_flag("--derive-keyframes", a.derive_keyframes,
               "t3dv encodes derive keyframes (format 2.0 draft)");
  app.add_option("--keyframe-error", a.keyframe_error_mm,
                 "t3dv keyframe simplification bound, mm (0: off; default: the encoder's)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--reps", a.reps, "playback runs per mode (the median run is reported)")
      ->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);
  if (const int rc = parse_lists(a); rc != 0) return rc;

  a.bd_check = bd_rate_self_check();
  std::fprintf(stderr, "BD-rate self-check (half rate = -50 %%, ...): %s\n",
               a.bd_check.empty() ? "PASS" : ("FAIL: " + a.bd_check).c_str());
  if (!a.bd_check.empty()) return 1;

  std::vector<CaptureRow> rows;
  nlohmann::json all_json = nlohmann::json::array();
  for (std::size_t i = 0; i < a.capture_paths.size(); ++i) {
    if (const int rc = run_capture(a, i, rows, all_json); rc != 0) return rc;
    if (!a.json && a.capture_paths.size() > 1) std::printf("\n");
  }
  if (a.capture_paths.size() == 1) return 0;
  if (a.json) {
    std::printf("%s\n", all_json.dump(2).c_str());
    return 0;
  }
  print_side_by_side(rows);
  return 0;
}
