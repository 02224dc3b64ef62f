// encode_capture: the encoder's stages in order (docs/architecture.md "Data flow"). Parallel
// stages work on independent units whose results are stored by index and written in a fixed
// order, so the file does not depend on the thread count.
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>

#include "frame_cache.h"
#include "frame_coding.h"
#include "keyframe_derive.h"
#include "keyframe_merge.h"
#include "keyframes.h"
#include "segment_trials.h"
#include "segments.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/internal/reeb_descriptor.h"
#include "t3dv/internal/reeb_oracle.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"
#include "t3dv/skim.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv {

using namespace encoder_detail;

double residual_step_mm(int quality) {
  return 4.0 * std::pow(2.0, -(quality - 1) / 2.0);
}

namespace {

/// Frames of one segment being coded at once (each holds its mesh and surface target).
constexpr std::size_t kFramesInFlight = 4;
/// The reference voxels kept across stages: about 0.3 MB a frame, so a few thousand frames.
constexpr std::size_t kReferenceCacheBytes = std::size_t(1) << 30;
/// The surface targets kept across stages (about 3 MB a frame on 30k triangles): the frames of
/// one round of trials, which try each hard run against up to three keyframes.
constexpr std::size_t kTargetCacheBytes = std::size_t(512) << 20;

/// The error of the earliest failing frame (frames may fail in any order on threads; the
/// message must not depend on which came first).
class FirstError {
 public:
  void set(std::uint32_t frame, Status s) {
    std::lock_guard<std::mutex> lock(m_);
    if (!status_.ok() && frame_ <= frame) return;
    frame_ = frame;
    status_ = std::move(s);
    failed_ = true;
  }
  bool failed() const { return failed_.load(); }
  Status status() const {
    std::lock_guard<std::mutex> lock(m_);
    return status_;
  }

 private:
  mutable std::mutex m_;
  std::uint32_t frame_ = 0;
  Status status_;
  std::atomic<bool> failed_{false};
};

Status check_options(const EncoderOptions& o) {
  if (!(o.tau > 0.0 && o.tau <= 1.0)) return invalid_argument("tau must be in (0, 1]");
  if (o.levels < kMinReebLevels || o.levels > kMaxReebLevels)
    return invalid_argument("levels must be in 1..5");
  if (o.quality < kMinQuality || o.quality > kMaxQuality)
    return invalid_argument("quality must be in 0..9");
  if (o.store_level != 0 && o.store_level != 1)
    return invalid_argument("store level must be 0 or 1");
  if (o.advanced.intra_period == 0) return invalid_argument("intra period must be at least 1");
  if (!(o.advanced.max_interpolation_error_mm >= 0))
    return invalid_argument("bad interpolation bound");
  if (!(o.advanced.translation_step > 0) || !std::isfinite(o.advanced.translation_step))
    return invalid_argument("bad translation step");
  if (o.merge_rounds < 0) return invalid_argument("merge rounds must be >= 0");
  if (o.advanced.tail_rounds < -1)
    return invalid_argument("tail rounds must be >= 0 (or -1: automatic)");
  if (!(o.advanced.tail_margin_db >= 0) || !std::isfinite(o.advanced.tail_margin_db) ||
      !(o.advanced.tail_share >= 0) || !(o.advanced.tail_share <= 1))
    return invalid_argument("tail margin must be finite and >= 0, tail share in [0, 1]");
  if (!(o.keyframe_error_mm >= 0 || o.keyframe_error_mm == -1) ||
      !std::isfinite(o.keyframe_error_mm))
    return invalid_argument("keyframe error must be a finite value >= 0 mm (or -1: automatic)");
  if (!(o.advanced.merge_bytes_per_db_frame >= 0) ||
      !std::isfinite(o.advanced.merge_bytes_per_db_frame))
    return invalid_argument("merge bytes per dB must be a finite value >= 0");
  if (!(o.advanced.derive_step_mm > 0 && o.advanced.derive_step_mm <= 1000))
    return invalid_argument("derive step must be in (0, 1000] mm");
  if (!(o.advanced.coarse_keyframe_factor >= 0 && o.advanced.coarse_keyframe_factor <= 100))
    return invalid_argument("coarse keyframe factor must be in [0, 100]");
  return {};
}

/// The output can be written: checked before the work, not reported after it.
Status check_output_path(const std::string& out_path) {
  const std::filesystem::path target(out_path);
  std::error_code ec;
  if (out_path.empty()) return invalid_argument("the output path is empty");
  if (std::filesystem::is_directory(target, ec))
    return invalid_argument(out_path + ": is a directory; give a file name");
  return check_directory_writable(target.has_parent_path() ? target.parent_path().string() : ".")
      .with_context("cannot write " + out_path);
}

/// fps as a ratio of integers (exact for integer and 1/1000 rates).
std::pair<std::uint32_t, std::uint32_t> fps_ratio(double fps) {
  if (std::abs(fps - std::round(fps)) < 1e-9) return {std::uint32_t(std::round(fps)), 1};
  std::uint32_t num = std::uint32_t(std::llround(fps * 1000.0)), den = 1000;
  const std::uint32_t g = std::gcd(num, den);
  return {num / g, den / g};
}

/// A frame whose surface area differs from the capture's median by more than 100x (10x in
/// length) was written in other units.
Status check_units(const AnalysisFile& analysis, const Capture& capture) {
  std::vector<double> area;
  for (const auto& f : analysis.frames) area.push_back(f.graph.kept_area + f.graph.island_area);
  std::vector<double> sorted = area;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < area.size(); ++i) {
    if (!(area[i] > 0)) return invalid_argument(capture.frame_paths[i] + ": frame has no surface");
    if (area[i] > 100 * median || area[i] * 100 < median)
      return invalid_argument(capture.frame_paths[i] + ": surface area " + std::to_string(area[i]) +
                              " against the capture's median " + std::to_string(median) +
                              " (frames in mixed units?)");
  }
  return {};
}

/// The file number of each keyframe: in order of the first frame using it, unused ones last in
/// their own order.
std::vector<std::uint32_t> keyframes_in_first_use_order(const std::vector<std::uint32_t>& key_of,
                                                        std::size_t keyframe_count) {
  std::vector<std::uint32_t> number(keyframe_count, format::kNone);
  std::uint32_t next = 0;
  for (std::uint32_t k : key_of)
    if (number[k] == format::kNone) number[k] = next++;
  for (std::uint32_t& k : number)
    if (k == format::kNone) k = next++;
  return number;
}

/// RMS normal distance (mm) between the sampled vertices skinned by f's own quantised transforms
/// and by the transforms interpolated from stored frames a and b (decoder arithmetic).
double interpolation_error_mm(const EncodedKeyframe& kf, const TransformRecord& rf,
                              const TransformRecord& ra, const TransformRecord& rb, FrameIndex f,
                              FrameIndex a, FrameIndex b) {
  const auto tf = dequantize_transforms(rf), ta = dequantize_transforms(ra),
             tb = dequantize_transforms(rb);
  std::vector<RigidTransform> ti;
  interpolate_transforms(ta, tb, interpolation_parameter(f.value(), a.value(), b.value()), ti);
  std::vector<BoneMatrix> mf(tf.size()), mi(tf.size());
  for (std::size_t n = 0; n < tf.size(); ++n) {
    mf[n] = bone_matrix(tf[n], kf.skin.bone_pivots[n]);
    mi[n] = bone_matrix(ti[n], kf.skin.bone_pivots[n]);
  }
  double worst = 0;
  for (std::uint32_t v : kf.sample) {
    const Vec3f pf = skin_position(kf.rest[v], kf.skin, v, mf);
    const Vec3f pi = skin_position(kf.rest[v], kf.skin, v, mi);
    // Only the normal component counts: per-frame fits slide along the surface (a limb's
    // twist, a translation along it) by centimetres without changing the surface, so the
    // tangential difference says nothing about the interpolated frame's error.
    const Quat& q = tf[kf.skin.bones[v][0]].rotation;  // slot 0 is the dominant bone
    const Vec3f n = quat_to_eigen(q).normalized() * kf.rest_normals[v];
    const double d = double((pf - pi).dot(n));
    worst += d * d;
  }
  return kf.sample.empty() ? 0.0 : std::sqrt(worst / double(kf.sample.size())) * 1000.0;
}

class ProgressReporter {
 public:
  explicit ProgressReporter(const EncoderOptions& o) : o_(o) {}
  void stage(const std::string& name, std::size_t total) {
    std::lock_guard<std::mutex> lock(m_);
    name_ = name;
    total_ = total;
    done_ = 0;
    if (o_.progress) o_.progress(name_, 0, total_);
  }
  void step() {
    std::lock_guard<std::mutex> lock(m_);
    ++done_;
    if (o_.progress) o_.progress(name_, done_, total_);
  }

 private:
  const EncoderOptions& o_;
  std::mutex m_;
  std::string name_;
  std::size_t total_ = 0, done_ = 0;
};

struct Encoded {
  AnalysisFile analysis;
  Dictionary dict;
  std::vector<FrameIndex> keyframe_frame;  // per class
  std::vector<EncodedKeyframe> keyframes;
  TextureTable textures;
  std::vector<FrameResult> frames;
  std::vector<std::uint32_t> key_of;         // per frame: its keyframe
  std::vector<std::uint32_t> texture_order;  // per texture table entry: its TEXR ordinal or none
  SkimTables skims;
  std::vector<bool> stored;
};

/// What "badly fitted" means depends on what the capture allows (a coarse mesh re-meshed scores
/// lower against itself): the bound is the option, or 6 dB under the median fit when that is
/// lower.
double fit_bound(const std::vector<FrameResult>& frames, const EncoderOptions& o) {
  std::vector<double> plain;
  for (const FrameResult& r : frames) plain.push_back(frame_psnr(r, Measure::kFit));
  std::nth_element(plain.begin(), plain.begin() + plain.size() / 2, plain.end());
  return std::min(o.advanced.min_fit_psnr_db, plain[plain.size() / 2] - 6.0);
}

/// Frames the class keyframe cannot reach: the neighbouring segments' keyframes, then (runs
/// only) keyframes of their own.
Status refine_keyframes(Assignment& a, const EncoderOptions& o, const NewKeyframe& new_keyframe,
                        const FitSegments& fit, ProgressReporter& progress) {
  const double bound = fit_bound(a.frames, o);
  for (int round = 0; round < o.advanced.refine_rounds; ++round) {
    const std::vector<Segment> bad = frames_below(a, bound, Measure::kFit);
    if (bad.empty()) break;
    progress.stage("refine " + std::to_string(round + 1), 2 * frames_in(bad));
    T3DV_RETURN_IF_ERROR(try_neighbour_keyframes(a, bound, Measure::kFit, fit));
    // A keyframe for a single frame is that frame coded intra at several times the bytes of
    // its residual; here it is worth it only for runs (the tail guard may still spend it).
    std::vector<Segment> runs;
    for (const Segment& s : frames_below(a, bound, Measure::kFit))
      if (s.size() > 1) runs.push_back(s);
    T3DV_ASSIGN_OR_RETURN(std::size_t adopted,
                          try_own_keyframes(a, runs, Measure::kFit, new_keyframe, fit));
    if (adopted == 0) break;
  }
  return {};
}

/// Drops keyframes no frame uses (refinement trials that lost) and the textures only they used,
/// renumbering both in order.
Status compact_keyframes(Encoded& e) {
  std::vector<std::uint32_t> key_map(e.keyframes.size(), format::kNone);
  std::vector<EncodedKeyframe> kept;
  for (std::uint32_t k : e.key_of) key_map[k] = 0;
  // A derived keyframe's chain is kept with it (a base may sit anywhere in the list).
  for (std::size_t k = 0; k < e.keyframes.size(); ++k)
    for (std::size_t j = k; key_map[k] == 0 && e.keyframes[j].is_derived();) {
      j = e.keyframes[j].derived_from;
      key_map[j] = 0;
    }
  for (std::size_t k = 0; k < e.keyframes.size(); ++k) {
    if (key_map[k] == format::kNone) continue;
    key_map[k] = std::uint32_t(kept.size());
    kept.push_back(std::move(e.keyframes[k]));
  }
  for (std::uint32_t& k : e.key_of) k = key_map[k];
  for (EncodedKeyframe& k : kept)
    if (k.is_derived()) k.derived_from = key_map[k.derived_from];
  e.keyframes = std::move(kept);
  // Textures: keep those a kept coded keyframe references, in order (a derived keyframe uses
  // its base's).
  std::vector<std::uint32_t> tex_map(e.textures.payloads().size(), format::kNone);
  std::vector<KeyframeChunk> chunks(e.keyframes.size());
  for (std::size_t k = 0; k < e.keyframes.size(); ++k) {
    if (e.keyframes[k].is_derived()) continue;
    T3DV_ASSIGN_OR_RETURN(chunks[k],
                          parse_keyframe_chunk(e.keyframes[k].kfrm, std::uint32_t(tex_map.size())));
    for (const auto& s : chunks[k].submeshes)
      if (s.texture != format::kNone) tex_map[s.texture] = 0;
  }
  std::uint32_t next = 0;
  for (auto& t : tex_map)
    if (t != format::kNone) t = next++;
  for (std::size_t k = 0; k < e.keyframes.size(); ++k) {
    if (e.keyframes[k].is_derived()) continue;
    for (auto& s : chunks[k].submeshes)
      if (s.texture != format::kNone) s.texture = tex_map[s.texture];
    e.keyframes[k].kfrm = encode_keyframe_chunk(chunks[k]);
  }
  e.texture_order = tex_map;
  return {};
}

/// One encode, stage by stage (docs/architecture.md "Data flow"). Each stage reads what the
/// earlier ones left in `e_` and adds its own part; run() is the sequence.
class CaptureEncoder {
 public:
  CaptureEncoder(const Capture& capture, const std::string& out_path, const EncoderOptions& o)
      : capture_(capture),
        out_path_(out_path),
        o_(o),
        progress_(o),
        n_(std::uint32_t(capture.frame_paths.size())),
        references_(kReferenceCacheBytes,
                    [](const FrameReference& r) { return r.voxels.memory_bytes(); }),
        targets_(kTargetCacheBytes, [](const SurfaceTarget& t) { return t.memory_bytes(); }) {}

  Result<EncodeSummary> run() {
    T3DV_RETURN_IF_ERROR(check_frame_count());
    T3DV_RETURN_IF_ERROR(read_labels());  // a bad labels file fails before any expensive work
    T3DV_RETURN_IF_ERROR(analyse());
    T3DV_RETURN_IF_ERROR(learn_dictionary_of_poses());
    T3DV_RETURN_IF_ERROR(prepare_keyframes());
    T3DV_RETURN_IF_ERROR(fit_frames());
    T3DV_RETURN_IF_ERROR(refine());
    T3DV_RETURN_IF_ERROR(merge());
    T3DV_RETURN_IF_ERROR(lift_the_tail());
    T3DV_RETURN_IF_ERROR(coarsen_keyframes());
    T3DV_RETURN_IF_ERROR(derive_keyframes());
    // No more trials: the per-frame caches (up to 1.5 GB) are not needed by the stages below.
    references_.clear();
    targets_.clear();
    T3DV_RETURN_IF_ERROR(compact_keyframes(e_));
    T3DV_RETURN_IF_ERROR(compute_skim_tables());
    EncodeSummary summary;
    T3DV_RETURN_IF_ERROR(write(summary));
    T3DV_RETURN_IF_ERROR(summarise(summary));
    return summary;
  }

 private:
  Status check_frame_count() const {
    if (n_ == 0) return invalid_argument(capture_.source + ": capture has no frames");
    if (n_ > format::BaselineProfile::max_frames)
      return limit_exceeded(capture_.source + ": " + std::to_string(n_) +
                            " frames, over the baseline profile's " +
                            std::to_string(format::BaselineProfile::max_frames));
    return {};
  }

  Status read_labels() {
    if (o_.labels_path.empty()) return {};
    T3DV_ASSIGN_OR_RETURN(CaptureLabels l, read_capture_labels(o_.labels_path));
    if (l.labels.size() != n_)
      return invalid_argument(o_.labels_path + ": " + std::to_string(l.labels.size()) +
                              " labelled frames for a capture of " + std::to_string(n_));
    labels_ = std::move(l.labels);
    return {};
  }

  /// 1. Every frame's Reeb graph, or a stored analysis of the same capture.
  Status analyse() {
    if (!o_.analysis_path.empty()) {
      T3DV_ASSIGN_OR_RETURN(e_.analysis, read_analysis(o_.analysis_path));
      const Status match = check_analysis_matches(e_.analysis, capture_);
      if (!match.ok()) return match.with_context(o_.analysis_path);
      if (e_.analysis.levels != o_.levels)
        return invalid_argument(o_.analysis_path + ": analysed with " +
                                std::to_string(e_.analysis.levels) + " levels, the encode uses " +
                                std::to_string(o_.levels));
    } else {
      progress_.stage("analyse", n_);
      CaptureAnalysisOptions ao;
      ao.topology.levels = o_.levels;
      ao.threads = o_.threads;
      ao.on_frame = [&] { progress_.step(); };
      T3DV_ASSIGN_OR_RETURN(e_.analysis, analyze_capture(capture_, ao));
    }
    T3DV_RETURN_IF_ERROR(check_units(e_.analysis, capture_));
    for (const auto& f : e_.analysis.frames) graphs_.push_back(&f.graph);
    return {};
  }

  /// 2. The topology dictionary, its labels and every class leader's descriptor.
  Status learn_dictionary_of_poses() {
    progress_.stage("dictionary", 1);
    oracle_.emplace(graphs_);
    DictionaryOptions dopt;
    dopt.clustering.tau = o_.tau;
    dopt.fps = capture_.fps;
    T3DV_ASSIGN_OR_RETURN(e_.dict, learn_dictionary(*oracle_, dopt));
    if (!labels_.empty()) T3DV_RETURN_IF_ERROR(annotate_classes(e_.dict, labels_));
    for (auto& c : e_.dict.classes) {
      T3DV_ASSIGN_OR_RETURN(c.leader_descriptor,
                            serialize_reeb_descriptor(*graphs_[c.leader.value()]));
    }
    progress_.step();
    return {};
  }

  /// 3. Each class's most central frame, prepared in parallel; their textures join the table
  /// in keyframe order (texture ordinals follow it).
  Status prepare_keyframes() {
    e_.keyframe_frame = central_frames(e_.dict, graphs_);
    progress_.stage("keyframes", e_.keyframe_frame.size());
    const std::size_t count = e_.keyframe_frame.size();
    std::vector<std::optional<Result<PreparedKeyframe>>> prepared(count);
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), count, [&](std::size_t i) {
        const FrameIndex kf = e_.keyframe_frame[i];
        const std::string& path = capture_.frame_paths[kf.value()];
        Result<Mesh> mesh = read_mesh(path);
        if (!mesh.ok()) {
          prepared[i] = mesh.status();
        } else {
          prepared[i] = prepare_keyframe(*mesh, path, *graphs_[kf.value()], o_);
        }
        progress_.step();
      });
    });
    for (std::size_t i = 0; i < count; ++i) {  // the first error in keyframe order
      if (!prepared[i]->ok()) return prepared[i]->status();
      T3DV_ASSIGN_OR_RETURN(EncodedKeyframe k,
                            finish_keyframe(std::move(*prepared[i]).value(), e_.textures));
      k.frame = e_.keyframe_frame[i];
      e_.keyframes.push_back(std::move(k));
    }
    return {};
  }

  /// A keyframe of frame f's own, appended (refinement and the tail guard try them).
  Result<std::uint32_t> new_keyframe(FrameIndex f) {
    const std::string& path = capture_.frame_paths[f.value()];
    T3DV_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(path));
    T3DV_ASSIGN_OR_RETURN(EncodedKeyframe k,
                          encode_keyframe(mesh, path, *graphs_[f.value()], o_, e_.textures));
    k.frame = f;
    e_.keyframes.push_back(std::move(k));
    return std::uint32_t(e_.keyframes.size() - 1);
  }

  /// Codes the frames of `seg` with its keyframe into out[f]. Within a segment the fits are
  /// sequential (each starts from the previous frame's), but the rest of a frame's coding
  /// (metric, residual) depends only on its own fit: a pipeline fits frame f + 1 while frame f
  /// is finished, so even one long segment uses two cores.
  void code_segment(const Segment& seg, std::vector<FrameResult>& out, Coding coding,
                    FirstError& status) {
    const EncodedKeyframe& kf = e_.keyframes[seg.key];
    const ReebGraph& key_graph = *graphs_[bones_frame(kf).value()];
    struct Fitted {
      std::uint32_t frame = 0;
      std::optional<Mesh> mesh;  // read only when the frame's target or reference is not cached
      std::shared_ptr<const SurfaceTarget> target;
    };
    // The frame's mesh, read on first use (a read error names the file).
    auto mesh_of = [&](Fitted& item) -> Result<const Mesh*> {
      if (!item.mesh) {
        T3DV_ASSIGN_OR_RETURN(Mesh m, read_mesh(capture_.frame_paths[item.frame]));
        item.mesh = std::move(m);
      }
      return &*item.mesh;
    };
    std::uint32_t next = seg.first;
    std::vector<RigidTransform> previous;
    auto fit_next = [&](tbb::flow_control& fc) -> std::shared_ptr<Fitted> {
      if (next > seg.last || status.failed()) {
        fc.stop();
        return nullptr;
      }
      auto item = std::make_shared<Fitted>();
      item->frame = next++;
      const std::uint32_t f = item->frame;
      auto target = targets_.get(f, [&]() -> Result<SurfaceTarget> {
        T3DV_ASSIGN_OR_RETURN(const Mesh* mesh, mesh_of(*item));
        auto built = SurfaceTarget::build(*mesh);
        if (!built.ok()) return built.status().with_context(capture_.frame_paths[f]);
        return built;
      });
      if (!target.ok()) {
        status.set(f, target.status());
        fc.stop();
        return nullptr;
      }
      item->target = std::move(target).value();
      if (coding == Coding::kFinish) return item;  // out[f] holds the fit
      auto res = fit_frame(*item->target, *graphs_[f], kf, key_graph,
                           f > seg.first ? &previous : nullptr, o_);
      if (!res.ok()) {
        status.set(f, res.status().with_context(capture_.frame_paths[f]));
        fc.stop();
        return nullptr;
      }
      previous = res->fitted;
      out[f] = std::move(res).value();
      return item;
    };
    auto finish = [&](std::shared_ptr<Fitted> item) {
      if (!item) return;
      const std::uint32_t f = item->frame;
      auto ref = references_.get(f, [&]() -> Result<FrameReference> {
        T3DV_ASSIGN_OR_RETURN(const Mesh* mesh, mesh_of(*item));
        auto made = frame_reference(*mesh);
        if (!made.ok()) return made.status().with_context(capture_.frame_paths[f]);
        return made;
      });
      if (!ref.ok()) {
        status.set(f, ref.status());
        return;
      }
      const Status st = coding == Coding::kFull ? finish_frame(*item->target, **ref, kf, o_, out[f])
                        : coding == Coding::kFitOnly
                            ? measure_plain(**ref, kf, out[f])
                            : add_residual(*item->target, **ref, kf, o_, out[f]);
      if (!st.ok()) {
        status.set(f, st.with_context(capture_.frame_paths[f]));
        return;
      }
      if (coding != Coding::kFinish) progress_.step();  // finishing completes a counted trial
    };
    tbb::parallel_pipeline(kFramesInFlight, tbb::make_filter<void, std::shared_ptr<Fitted>>(
                                                tbb::filter_mode::serial_in_order, fit_next) &
                                                tbb::make_filter<std::shared_ptr<Fitted>, void>(
                                                    tbb::filter_mode::parallel, finish));
  }

  /// Segments (consecutive frames with one keyframe) are independent: coded in parallel.
  Status fit_segments(const std::vector<Segment>& segs, std::vector<FrameResult>& out,
                      Coding coding) {
    if (coding == Coding::kFinish && o_.quality <= 0) return {};  // no residual layer to add
    std::vector<FirstError> status(segs.size());
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(
          std::size_t(0), segs.size(),
          [&](std::size_t s) { code_segment(segs[s], out, coding, status[s]); },
          tbb::simple_partitioner());
    });
    for (const FirstError& st : status) T3DV_RETURN_IF_ERROR(st.status());
    return {};
  }

  FitSegments fit_function() {
    return [this](const std::vector<Segment>& segs, std::vector<FrameResult>& out, Coding coding) {
      return fit_segments(segs, out, coding);
    };
  }
  NewKeyframe new_keyframe_function() {
    return [this](FrameIndex f) { return new_keyframe(f); };
  }
  Assignment assignment() { return Assignment{e_.dict, e_.key_of, e_.frames}; }

  /// 4. Every frame against its class's keyframe.
  Status fit_frames() {
    e_.key_of.resize(n_);
    for (std::uint32_t f = 0; f < n_; ++f) e_.key_of[f] = e_.dict.frame_class[f].value();
    e_.frames.resize(n_);
    progress_.stage("fit", n_);
    return fit_segments(segments_of(e_.key_of, e_.dict), e_.frames, Coding::kFull);
  }

  /// Frames the class keyframe cannot reach (their fit stays below min_fit_psnr_db) are served
  /// by a neighbouring run's keyframe or a keyframe of their own: the codec measures what SIM
  /// only predicts.
  Status refine() {
    Assignment a = assignment();
    return refine_keyframes(a, o_, new_keyframe_function(), fit_function(), progress_);
  }

  /// The rate–distortion trade of the keyframe trials (merging, deriving).
  MergeOptions merge_options() const {
    MergeOptions mo;
    mo.bytes_per_db_frame = o_.advanced.merge_bytes_per_db_frame > 0
                                ? o_.advanced.merge_bytes_per_db_frame
                                : 2000.0 * std::exp2(double(o_.quality) / 2.5);
    // The floor: the refinement bound, or 5 dB under the median frame when that is higher
    // (merging trades mean quality for bytes; it should not make the worst frames worse).
    std::vector<double> psnr;
    for (const FrameResult& r : e_.frames) psnr.push_back(std::min(r.psnr_db, 100.0));
    std::nth_element(psnr.begin(), psnr.begin() + psnr.size() / 2, psnr.end());
    mo.min_psnr_db = std::max(fit_bound(e_.frames, o_), psnr[psnr.size() / 2] - 5.0);
    mo.rounds = o_.merge_rounds;
    return mo;
  }

  Status merge() {
    if (o_.merge_rounds <= 0) return {};
    progress_.stage("merge keyframes", 1);
    const MergeOptions mo = merge_options();
    T3DV_RETURN_IF_ERROR(
        merge_keyframes(e_.dict, e_.keyframes, e_.key_of, e_.frames, fit_function(), mo).status());
    progress_.step();
    return {};
  }

  Status lift_the_tail() {
    const int tail_rounds =
        o_.advanced.tail_rounds >= 0 ? o_.advanced.tail_rounds : (o_.quality >= 1 ? 3 : 0);
    if (tail_rounds <= 0) return {};
    // One keyframe may serve hard frames across the capture (a gait passes the same pose each
    // cycle); SIM predicts which, within the class threshold.
    const ShapeDistance distance{
        [&](FrameIndex a, FrameIndex b) { return oracle_->dissimilarity(a, b); }, o_.tau};
    TailOptions to;
    to.margin_db = o_.advanced.tail_margin_db;
    to.share = o_.advanced.tail_share;
    to.rounds = tail_rounds;
    Assignment a = assignment();
    return lift_tail(a, to, new_keyframe_function(), fit_function(), distance,
                     [&](int round, std::size_t frames) {
                       progress_.stage("tail " + std::to_string(round + 1), 2 * frames);
                     })
        .status();
  }

  static FrameIndex bones_frame(const EncodedKeyframe& kf) {
    return kf.bones_frame.valid() ? kf.bones_frame : kf.frame;
  }

  /// The base's fit onto frame r for deriving: from the base's fit at frame p (tracked) and
  /// from a rigid alignment, the one closer to the surface.
  Result<FrameResult> fit_for_derivation(std::uint32_t b, std::uint32_t p, FrameIndex r,
                                         const SurfaceTarget& target) {
    const EncodedKeyframe& base = e_.keyframes[b];
    const ReebGraph& key_graph = *graphs_[bones_frame(base).value()];
    T3DV_ASSIGN_OR_RETURN(FrameResult best,
                          fit_frame(target, *graphs_[r.value()], base, key_graph, nullptr, o_));
    if (e_.key_of[p] == b && !e_.frames[p].fitted.empty()) {
      T3DV_ASSIGN_OR_RETURN(FrameResult tracked, fit_frame(target, *graphs_[r.value()], base,
                                                           key_graph, &e_.frames[p].fitted, o_));
      if (tracked.fit_error_mm < best.fit_error_mm) best = std::move(tracked);
    }
    return best;
  }

  /// What re-coding some of a keyframe's segments against a candidate changes: the residual
  /// bytes saved, the dB lost (summed over frames) and whether a frame falls under the floor.
  struct TrialTally {
    double residual_saved = 0, db_lost = 0;
    bool breaks_floor = false;

    /// The keyframe merge's rule: no frame under min(floor, its PSNR before) and
    ///   key_saved + residual_saved > λ · db_lost.
    bool pays(double key_saved, const MergeOptions& mo) const {
      return !breaks_floor && key_saved + residual_saved - mo.bytes_per_db_frame * db_lost > 0;
    }
  };
  void tally(const std::vector<Segment>& segs, const std::vector<FrameResult>& out,
             const MergeOptions& mo, TrialTally& t) const {
    for (const Segment& s : segs) {
      for (std::uint32_t f = s.first; f <= s.last; ++f) {
        t.residual_saved += intra_residual_bytes(e_.frames[f]) - intra_residual_bytes(out[f]);
        t.db_lost +=
            frame_psnr(e_.frames[f], Measure::kOutput) - frame_psnr(out[f], Measure::kOutput);
        t.breaks_floor |= out[f].psnr_db < std::min(mo.min_psnr_db, e_.frames[f].psnr_db);
      }
    }
  }

  /// Segments longer than this are tried at the keyframe's own frame first (trial_pays).
  static constexpr std::uint32_t kLongSegmentFrames = 4;

  /// Whether the candidate keyframe (own.front().key) pays, its segments coded into `out` in
  /// stages, each dropped when the trial does not pay by then: the segment holding k's own
  /// frame r (a long one tried at r alone before, fitted from no motion as a segment's first
  /// frame is), then the others. A candidate (derived, or coarser) is closest to its frame at
  /// r; frames tracked from farther poses lose more.
  Result<bool> trial_pays(FrameIndex r, const std::vector<Segment>& own,
                          const std::vector<Segment>& others, double key_saved,
                          const MergeOptions& mo, std::vector<FrameResult>& out) {
    auto code = [&](const std::vector<Segment>& segs, TrialTally& t) -> Status {
      T3DV_RETURN_IF_ERROR(fit_segments(segs, out, Coding::kFull));
      tally(segs, out, mo, t);
      return {};
    };
    const Segment& first = own.front();
    if (first.size() > kLongSegmentFrames && first.first <= r.value() && r.value() <= first.last) {
      TrialTally at_r;
      T3DV_RETURN_IF_ERROR(code({{r.value(), r.value(), first.key}}, at_r));
      if (!at_r.pays(key_saved, mo)) return false;
    }
    TrialTally t;
    T3DV_RETURN_IF_ERROR(code(own, t));
    if (!t.pays(key_saved, mo)) return false;
    T3DV_RETURN_IF_ERROR(code(others, t));
    return t.pays(key_saved, mo);
  }

  /// Tries keyframe k derived from keyframe b (the one frame p, just before k's first frame,
  /// uses) onto k's own frame r, re-codes k's segments against it and keeps it when
  ///   (B_k + Σ residual bytes before) − (B_derived + Σ residual bytes after) > λ · Σ dB lost
  /// under merging's λ and floor (no frame below min(floor, its PSNR before)).
  /// The segments are coded in stages (trial_pays), so that a hopeless trial costs little.
  Result<bool> try_derived(std::uint32_t k, std::uint32_t b, std::uint32_t p,
                           const MergeOptions& mo) {
    const FrameIndex r = e_.keyframes[k].frame;
    T3DV_ASSIGN_OR_RETURN(Mesh source, read_mesh(capture_.frame_paths[r.value()]));
    T3DV_ASSIGN_OR_RETURN(std::shared_ptr<const SurfaceTarget> target,
                          targets_.get(r.value(), [&] { return SurfaceTarget::build(source); }));
    T3DV_ASSIGN_OR_RETURN(FrameResult fit, fit_for_derivation(b, p, r, *target));
    DeriveOptions dopt;
    dopt.step_m = float(o_.advanced.derive_step_mm / 1000.0);
    dopt.threads = o_.threads;
    T3DV_ASSIGN_OR_RETURN(EncodedKeyframe derived,
                          derive_keyframe(e_.keyframes[b], b, r, source, *target, fit, dopt));
    return try_replacement(k, std::move(derived), mo);
  }

  /// Tries `candidate` in place of keyframe k: re-codes k's segments against it and keeps it
  /// (and the re-coded frames) when trial_pays.
  Result<bool> try_replacement(std::uint32_t k, EncodedKeyframe candidate, const MergeOptions& mo) {
    const FrameIndex r = e_.keyframes[k].frame;
    const double key_saved =
        double(e_.keyframes[k].stored_bytes()) - double(candidate.stored_bytes());
    const std::uint32_t d = std::uint32_t(e_.keyframes.size());
    std::vector<Segment> own, others;
    for (const Segment& s : segments_of(e_.key_of, e_.dict))
      if (s.key == k)
        (s.first <= r.value() && r.value() <= s.last ? own : others)
            .push_back({s.first, s.last, d});
    if (own.empty()) {  // r is served by another keyframe: k's first segment stands in
      if (others.empty()) return false;
      own.push_back(others.front());
      others.erase(others.begin());
    }
    e_.keyframes.push_back(std::move(candidate));
    std::vector<FrameResult> out(n_);
    const Result<bool> pays = trial_pays(r, own, others, key_saved, mo, out);
    candidate = std::move(e_.keyframes.back());
    e_.keyframes.pop_back();
    T3DV_ASSIGN_OR_RETURN(const bool keep, pays);
    if (!keep) return false;
    e_.keyframes[k] = std::move(candidate);
    for (const std::vector<Segment>* segs : {&own, &others})
      for (const Segment& s : *segs)
        for (std::uint32_t f = s.first; f <= s.last; ++f) e_.frames[f] = std::move(out[f]);
    return true;
  }

  /// 5. (EncoderAdvancedOptions::coarse_keyframe_factor.) Each keyframe serving at most
  /// coarse_keyframe_frames frames, tried again simplified at the factor times its bound. The
  /// trials are independent (each re-codes only its own keyframe's frames).
  Status coarsen_keyframes() {
    const EncoderAdvancedOptions& a = o_.advanced;
    if (o_.quality < 1 || !(a.coarse_keyframe_factor > 1) || a.coarse_keyframe_frames == 0 ||
        !(keyframe_simplify_error(o_) > 0))  // every vertex kept: nothing to coarsen
      return {};
    const MergeOptions mo = merge_options();
    EncoderOptions coarse = o_;
    coarse.keyframe_error_mm = a.coarse_keyframe_factor * 1000.0 * keyframe_simplify_error(o_);
    std::vector<std::uint32_t> frames(e_.keyframes.size());
    for (std::uint32_t f = 0; f < n_; ++f) ++frames[e_.key_of[f]];
    progress_.stage("coarser keyframes", e_.keyframes.size());
    for (std::uint32_t k = 0; k < e_.keyframes.size(); ++k) {
      progress_.step();
      if (frames[k] == 0 || frames[k] > a.coarse_keyframe_frames) continue;
      const FrameIndex r = e_.keyframes[k].frame;
      const std::string& path = capture_.frame_paths[r.value()];
      T3DV_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(path));
      T3DV_ASSIGN_OR_RETURN(EncodedKeyframe candidate,
                            encode_keyframe(mesh, path, *graphs_[r.value()], coarse, e_.textures));
      candidate.frame = r;
      T3DV_RETURN_IF_ERROR(try_replacement(k, std::move(candidate), mo).status());
    }
    return {};
  }

  /// Derived keyframes from keyframe k back to its coded root.
  std::uint32_t derivation_depth(std::uint32_t k) const {
    std::uint32_t depth = 0;
    for (; e_.keyframes[k].is_derived(); k = e_.keyframes[k].derived_from) ++depth;
    return depth;
  }

  /// 6. (Format 2.0, EncoderAdvancedOptions::derive_keyframes.) Each keyframe after the first,
  /// in the order frames first use them, tried derived from the keyframe of the frame before
  /// its first run (an earlier keyframe, which the decoder holds by then).
  Status derive_keyframes() {
    if (!o_.advanced.derive_keyframes) return {};
    const MergeOptions mo = merge_options();
    const std::vector<std::uint32_t> number =
        keyframes_in_first_use_order(e_.key_of, e_.keyframes.size());
    std::vector<std::uint32_t> by_number(number.size());
    for (std::uint32_t k = 0; k < number.size(); ++k) by_number[number[k]] = k;
    std::vector<std::uint32_t> first_frame(e_.keyframes.size(), format::kNone);
    for (std::uint32_t f = n_; f-- > 0;) first_frame[e_.key_of[f]] = f;
    progress_.stage("derive keyframes", number.size());
    for (std::uint32_t i = 1; i < by_number.size(); ++i) {
      const std::uint32_t k = by_number[i];
      if (first_frame[k] == format::kNone) break;  // unused ones come last
      const std::uint32_t p = first_frame[k] - 1;
      // The profile bounds a chain (a seek decodes every link of it).
      if (derivation_depth(e_.key_of[p]) >= format::BaselineProfile::max_derivation_depth) continue;
      T3DV_RETURN_IF_ERROR(try_derived(k, e_.key_of[p], p, mo).status());
      progress_.step();
    }
    return {};
  }

  /// 7. Skims with the real interpolation error.
  Status compute_skim_tables() {
    SkimOptions sopt;
    sopt.max_error = o_.advanced.max_interpolation_error_mm;
    std::vector<ClusterIndex> interpolation_runs(n_);
    std::uint32_t id = 0;
    for (const Segment& s : segments_of(e_.key_of, e_.dict)) {
      for (std::uint32_t f = s.first; f <= s.last; ++f) interpolation_runs[f] = ClusterIndex(id);
      ++id;
    }
    sopt.interpolation_runs = &interpolation_runs;
    auto error = [&](FrameIndex f, FrameIndex a, FrameIndex b) {
      const EncodedKeyframe& kf = e_.keyframes[e_.key_of[f.value()]];
      return interpolation_error_mm(kf, e_.frames[f.value()].record, e_.frames[a.value()].record,
                                    e_.frames[b.value()].record, f, a, b);
    };
    T3DV_ASSIGN_OR_RETURN(e_.skims, compute_skims(e_.dict, sopt, error, &*oracle_));
    e_.stored.assign(n_, o_.store_level == 0);
    if (o_.store_level == 1)
      for (FrameIndex f : e_.skims.levels[1].stored) e_.stored[f.value()] = true;
    return {};
  }

  bool run_start(std::uint32_t f) const {
    return f == 0 || e_.dict.frame_class[f] != e_.dict.frame_class[f - 1] ||
           e_.key_of[f] != e_.key_of[f - 1];
  }

  /// Both codings of every stored residual: intra, and predicted from the previous stored
  /// residual of the run (the base the chain would use) when its step is the same and every
  /// difference fits (else empty).
  struct ResidualCodings {
    std::vector<std::vector<std::uint8_t>> intra, predicted;
  };
  Result<ResidualCodings> code_residuals() const {
    std::vector<FrameIndex> base(n_);
    FrameIndex prev;
    for (std::uint32_t f = 0; f < n_; ++f) {
      if (run_start(f)) prev = FrameIndex::invalid();
      if (!e_.stored[f] || e_.frames[f].residual.empty()) continue;
      if (prev.valid() && e_.frames[prev.value()].residual_step == e_.frames[f].residual_step)
        base[f] = prev;
      prev = FrameIndex(f);
    }
    ResidualCodings out;
    out.intra.resize(n_);
    out.predicted.resize(n_);
    std::vector<FirstError> status(n_);
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::uint32_t(0), n_, [&](std::uint32_t f) {
        const FrameResult& fr = e_.frames[f];
        if (!e_.stored[f] || fr.residual.empty()) return;
        ResidualRecord intra;
        intra.kind = format::kResidualIntra;
        intra.step = fr.residual_step;
        intra.values = fr.residual;
        if (!fr.midpoints.empty()) {
          intra.subdivision = 1;
          intra.midpoint_step = fr.midpoint_step;
          intra.midpoints = fr.midpoints;
        }
        auto bytes = encode_residual_record(intra);
        if (!bytes.ok()) return status[f].set(f, bytes.status());
        out.intra[f] = std::move(bytes).value();
        if (!base[f].valid()) return;
        ResidualRecord pr;
        pr.kind = format::kResidualPredicted;
        pr.step = fr.residual_step;
        pr.base = base[f];
        pr.subdivision = intra.subdivision;
        pr.midpoint_step = intra.midpoint_step;
        pr.midpoints = std::move(intra.midpoints);
        pr.values.resize(fr.residual.size());
        const auto& base_values = e_.frames[base[f].value()].residual;
        for (std::size_t v = 0; v < pr.values.size(); ++v) {
          pr.values[v] = fr.residual[v] - base_values[v];
          if (std::abs(pr.values[v]) > format::kResidualMaxUnits) return;  // intra only
        }
        auto pbytes = encode_residual_record(pr);
        if (!pbytes.ok()) return status[f].set(f, pbytes.status());
        out.predicted[f] = std::move(pbytes).value();
      });
    });
    for (const FirstError& st : status) T3DV_RETURN_IF_ERROR(st.status());
    return out;
  }

  /// Whether frame f's residual is stored predicted, `chain_length` records into its chain:
  /// while the chain is shorter than intra_period and the predicted record is smaller.
  bool stores_predicted(std::uint32_t chain_length, const ResidualCodings& r,
                        std::uint32_t f) const {
    return chain_length < o_.advanced.intra_period && !r.predicted[f].empty() &&
           r.predicted[f].size() < r.intra[f].size();
  }

  /// Every frame's records: its transforms (or interpolation anchors) and its residual, which
  /// predicts from the previous stored frame's within a run (same step) unless the chain is
  /// intra_period long or intra codes smaller.
  Status write_frames(ContainerWriter& w, const std::vector<std::uint32_t>& file_keyframe,
                      const ResidualCodings& residuals, EncodeSummary& summary) {
    T3DV_ASSIGN_OR_RETURN(StreamHandle xfrm, w.begin_stream(format::kChunkTransforms));
    T3DV_ASSIGN_OR_RETURN(StreamHandle resd, w.begin_stream(format::kChunkResiduals));
    summary.psnr_db.assign(n_, std::numeric_limits<double>::quiet_NaN());
    summary.psnr_without_residual_db = summary.psnr_db;
    FrameIndex chain_intra;
    std::uint32_t chain_length = 0;
    for (std::uint32_t f = 0; f < n_; ++f) {
      if (run_start(f)) {
        chain_intra = FrameIndex::invalid();
        chain_length = 0;
      }
      FrameRecordSpec spec;
      spec.keyframe = KeyframeIndex(file_keyframe[e_.key_of[f]]);
      spec.records.resize(format::kRecordSlots);
      const FrameResult& fr = e_.frames[f];
      if (e_.stored[f]) {
        T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> rec, encode_transform_record(fr.record));
        T3DV_ASSIGN_OR_RETURN(spec.records[format::kSlotTransforms], w.append_record(xfrm, rec));
        ++summary.stored_frames;
        summary.fit_error_mm.push_back(fr.fit_error_mm);
        summary.psnr_db[f] = fr.psnr_db;
        summary.psnr_without_residual_db[f] =
            fr.residual.empty() ? fr.psnr_db : fr.psnr_without_residual_db;
        if (!fr.residual.empty()) {
          // `predicted` is empty unless the chain's base is valid.
          const std::vector<std::uint8_t>& predicted = residuals.predicted[f];
          const std::vector<std::uint8_t>& intra = residuals.intra[f];
          const bool use_predicted = stores_predicted(chain_length, residuals, f);
          if (!use_predicted) {
            chain_intra = FrameIndex(f);
            chain_length = 0;
          }
          ++chain_length;
          T3DV_ASSIGN_OR_RETURN(spec.records[format::kSlotResiduals],
                                w.append_record(resd, use_predicted ? predicted : intra));
          spec.residual_intra = chain_intra;
          ++summary.residual_frames;
        }
      } else {
        // Anchors: the nearest stored frames of the run (level 1 always stores run ends).
        std::uint32_t a = f, b = f;
        while (!e_.stored[a]) --a;
        while (!e_.stored[b]) ++b;
        TransformRecord rec;
        rec.kind = format::kTransformInterpolated;
        rec.from = FrameIndex(a);
        rec.to = FrameIndex(b);
        T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, encode_transform_record(rec));
        T3DV_ASSIGN_OR_RETURN(spec.records[format::kSlotTransforms], w.append_record(xfrm, bytes));
      }
      T3DV_RETURN_IF_ERROR(w.add_frame(spec));
      progress_.step();
    }
    T3DV_RETURN_IF_ERROR(w.end_stream(xfrm));
    return w.end_stream(resd);
  }

  /// 8. The file: textures, keyframes and their skins, the frames' records, dictionary, skims.
  Status write(EncodeSummary& summary) {
    progress_.stage("write", n_);
    WriterOptions wo;
    std::tie(wo.fps_num, wo.fps_den) = fps_ratio(capture_.fps);
    wo.frame_count = n_;
    wo.faststart = o_.faststart;
    // Format 2.0 only when a keyframe is derived: every other file stays readable by 1.0 players.
    const bool derived = std::any_of(e_.keyframes.begin(), e_.keyframes.end(),
                                     [](const EncodedKeyframe& k) { return k.is_derived(); });
    wo.version_major = derived ? format::kVersionMajorDerived : format::kVersionMajor;
    T3DV_ASSIGN_OR_RETURN(ContainerWriter w, ContainerWriter::create(out_path_, wo));
    for (std::size_t t = 0; t < e_.textures.payloads().size(); ++t)
      if (e_.texture_order[t] != format::kNone)
        T3DV_RETURN_IF_ERROR(
            w.add_chunk(format::kChunkTexture, e_.textures.payloads()[t]).status());
    // Keyframes are numbered in the order frames first use them, so that a faststart file can
    // place each one just before its first frame (keyframe k is the k-th KFRM, §2.2).
    const std::vector<std::uint32_t> file_keyframe =
        keyframes_in_first_use_order(e_.key_of, e_.keyframes.size());
    std::vector<std::uint32_t> write_order(e_.keyframes.size());
    for (std::uint32_t k = 0; k < write_order.size(); ++k) write_order[file_keyframe[k]] = k;
    for (std::uint32_t k : write_order) {
      const EncodedKeyframe& kf = e_.keyframes[k];
      if (kf.is_derived()) {
        const std::uint32_t base = file_keyframe[kf.derived_from];
        if (base >= file_keyframe[k])
          return internal_error("derived keyframe " + std::to_string(file_keyframe[k]) +
                                " would precede its base " + std::to_string(base));
        T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> kdrv, derived_payload(kf, base));
        T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkDerivedKeyframe, kdrv).status());
        continue;
      }
      T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkKeyframe, kf.kfrm).status());
      T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkSkin, kf.skin_payload).status());
    }
    T3DV_ASSIGN_OR_RETURN(const ResidualCodings residuals, code_residuals());
    T3DV_RETURN_IF_ERROR(write_frames(w, file_keyframe, residuals, summary));
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> dict_bytes, encode_dictionary_chunk(e_.dict));
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkDictionary, dict_bytes).status());
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skim_bytes, encode_skim_chunk(e_.skims.levels));
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkSkim, skim_bytes).status());
    return w.finish();
  }

  /// 9. The summary, from the written file. The sampled check decodes it as a player would:
  /// one decoder per sample, in parallel; results by index.
  Status summarise(EncodeSummary& summary) const {
    summary.frame_count = n_;
    summary.class_count = e_.dict.class_count();
    summary.keyframe_count = std::uint32_t(e_.keyframes.size());
    for (const EncodedKeyframe& kf : e_.keyframes)
      summary.derived_keyframe_count += kf.is_derived();
    T3DV_ASSIGN_OR_RETURN(Decoder dec, Decoder::open(out_path_));
    summary.file_bytes = internal::decoder_container(dec).file_bytes();
    for (const ChunkInfo& c : internal::decoder_container(dec).chunks())
      if (c.type == format::kChunkTexture)
        summary.texture_bytes += c.payload_bytes - format::kTexturePrefixBytes;
    for (const ChunkInfo& c : internal::decoder_container(dec).chunks())
      summary.chunk_bytes[format::type_name(c.type)] += c.payload_bytes;
    const std::uint32_t samples = std::min(o_.advanced.psnr_samples, n_);
    std::vector<std::optional<Result<FrameMetric>>> measured(samples);
    auto sample_frame = [&](std::uint32_t s) {
      return samples == 1 ? 0 : std::uint32_t(std::uint64_t(s) * (n_ - 1) / (samples - 1));
    };
    auto measure_sample = [&](std::uint32_t s) -> Result<FrameMetric> {
      const std::uint32_t f = sample_frame(s);
      T3DV_ASSIGN_OR_RETURN(Decoder d, Decoder::open(out_path_));
      DecodedFrame out;
      T3DV_RETURN_IF_ERROR(d.decode(FrameIndex(f), out, false));
      T3DV_ASSIGN_OR_RETURN(Mesh src, read_mesh(capture_.frame_paths[f]));
      return compare_meshes(src, out.to_mesh());
    };
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::uint32_t(0), samples,
                        [&](std::uint32_t s) { measured[s] = measure_sample(s); });
    });
    double sum = 0;
    for (std::uint32_t s = 0; s < samples; ++s) {
      if (!measured[s]->ok()) return measured[s]->status();
      summary.sampled_psnr.push_back({sample_frame(s), (*measured[s])->psnr_db});
      sum += (*measured[s])->psnr_db;
    }
    summary.sampled_psnr_db = samples ? sum / samples : 0;
    return {};
  }

  const Capture& capture_;
  const std::string& out_path_;
  const EncoderOptions& o_;
  ProgressReporter progress_;
  const std::uint32_t n_;
  Encoded e_;
  std::vector<std::string> labels_;
  std::vector<const ReebGraph*> graphs_;
  std::optional<ReebOracle> oracle_;
  FrameCache<FrameReference> references_;
  FrameCache<SurfaceTarget> targets_;
};

}  // namespace

Result<EncodeSummary> encode_capture(const Capture& capture, const std::string& out_path,
                                     const EncoderOptions& options) {
  T3DV_RETURN_IF_ERROR(check_options(options));
  T3DV_RETURN_IF_ERROR(check_output_path(out_path));
  return CaptureEncoder(capture, out_path, options).run();
}

}  // namespace t3dv
