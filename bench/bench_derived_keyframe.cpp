// bench_derived_keyframe: what a keyframe would cost if it were derived from the decoder's state
// instead of coded from scratch (issue 23, docs/format-2.md), on an encoded file and its capture.
// At every frame i that switches to a keyframe not used before, a prediction of frame i is made
// from what the decoder holds at frame i − 1 (--base):
//   frame-inherit  frame i − 1's decoded positions with its keyframe's stored bone ids and weights
//                  (pivots: the centroids of the vertices each bone dominates), fitted onto frame
//                  i from no motion: what a record based on a decoded frame can reproduce;
//   keyframe       frame i − 1's keyframe as stored (rest positions, its binding), fitted from
//                  the tracked start (per-bone Kabsch onto frame i − 1's decoded positions);
//   frame          frame i − 1's decoded mesh with a fresh binding (the Reeb nodes of source
//                  frame i − 1, as the encoder binds a keyframe), fitted from no motion and from
//                  SIM's start: the best prediction, but the decoder cannot rebuild the binding.
//   rest           as keyframe, but the displacement is pulled back to the keyframe's rest
//                  space (rest + D, skinned by the keyframe's own bones): the derived rest of
//                  --follow is then tracked from the keyframe's fit at frame i.
// Fits are fit_node_transforms, skinning skin_as_decoded. The remaining 3D displacement onto the
// surface (two-sided smoothed closest-point rounds, then each vertex projected) is quantised with
// a step and coded as zstd byte planes of its residuals against the mean of already-coded
// neighbours (index order). Printed per switch and in sum: the real keyframe's KFRM + SKIN bytes
// and its decoded frame's PSNR, the prediction's PSNR and the derived mesh's bytes and PSNR per
// step, all by `t3dv metric`'s measure on frame i; with --floor, the bytes an encoder would save
// deriving only where the derived mesh reaches the floor; with --follow N, the derived rest and
// the real keyframe each fitted onto up to N later frames of the run (tracked, no residual).
//   bench_derived_keyframe CAPTURE FILE.t3dv [--base frame-inherit|keyframe|frame|rest]
//                          [--steps 0.5,1,2] [--fit-rounds 20] [--smooth 2] [--floor DB]
//                          [--follow N] [--follow-step MM]
#include <zstd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/SVD>
#include "keyframe_derive.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/format.h"

#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/fitting.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/topology.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

namespace {

using namespace t3dv;

struct Args {
  std::string capture, file;
  std::vector<double> steps_mm{0.5, 1.0, 2.0};
  int fit_rounds = 20;
  int smooth = 2;
  std::uint32_t max_switches = 0;
  double floor_db = 0;
  std::string base = "frame-inherit";
  std::uint32_t follow = 0;
  double follow_step_mm = 1.0;
  bool directions = false;
  bool two_sided = true;
  bool project = true;
  bool sim_start = true;
};

std::uint16_t zigzag(std::int32_t v) {
  return std::uint16_t((std::uint32_t(v) << 1) ^ std::uint32_t(v >> 31));
}

/// zstd-19 bytes of the quantised displacements' residuals against the rounded mean of the
/// lower-index neighbours' codes (three coordinates, low and high byte planes).
std::size_t coded_bytes(const std::vector<std::array<std::int32_t, 3>>& q,
                        const std::vector<std::vector<std::uint32_t>>& nb) {
  const std::size_t n = q.size();
  std::vector<std::uint8_t> planes(6 * n);
  for (std::size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) {
      std::int64_t sum = 0, count = 0;
      for (std::uint32_t u : nb[v]) {
        if (u >= v) break;
        sum += q[u][c];
        ++count;
      }
      const auto pred = count ? std::int32_t(std::llround(double(sum) / double(count))) : 0;
      const std::uint16_t z = zigzag(std::clamp(q[v][c] - pred, -32768, 32767));
      planes[std::size_t(2 * c) * n + v] = std::uint8_t(z & 255);
      planes[std::size_t(2 * c + 1) * n + v] = std::uint8_t(z >> 8);
    }
  }
  std::vector<std::uint8_t> out(ZSTD_compressBound(planes.size()));
  const std::size_t r = ZSTD_compress(out.data(), out.size(), planes.data(), planes.size(), 19);
  return ZSTD_isError(r) ? 0 : r;
}

double psnr_of(const Mesh& ref, const Mesh& test) {
  auto m = compare_meshes(ref, test);
  return m.ok() ? m->psnr_db : std::nan("");
}

int fail(const Status& s) {
  std::fprintf(stderr, "bench_derived_keyframe: %s\n", s.to_string().c_str());
  return 1;
}

/// The prediction of frame i from the previous frame's decoded mesh: bound as the encoder binds
/// a keyframe (its positions to the Reeb nodes of the source frame they reconstruct), fitted
/// onto frame i from two starts as the encoder has (no motion, and SIM's matched nodes between
/// the two frames' Reeb graphs), skinned as the decoder skins with the better fit.
struct Prediction {
  Mesh mesh;
  std::size_t bones = 0;
  SkinBinding skin;  ///< the binding a derived rest would inherit (pivots included)
  std::vector<RigidTransform> transforms;  ///< the fit that posed it (rest mode: of the keyframe)
};

Result<Prediction> predict(const Mesh& rest, const Mesh& previous_source, const Mesh& source,
                           const SurfaceTarget& target, const Args& a) {
  T3DV_ASSIGN_OR_RETURN(ReebGraph graph, analyze_mesh(previous_source));
  T3DV_ASSIGN_OR_RETURN(SkinBinding binding,
                        build_skin_binding(rest.positions, previous_source, graph));
  // FitOptions holds spans: the normals and adjacency must outlive the fit.
  const std::vector<Vec3f> rest_normals = vertex_normals(rest);
  const BoneAdjacency adjacency = bone_adjacency(graph);
  FitOptions fo;
  fo.rest_normals = rest_normals;
  fo.adjacency = adjacency;
  const std::vector<RigidTransform> identity(binding.bone_count());
  T3DV_ASSIGN_OR_RETURN(FrameFit fit,
                        fit_node_transforms(rest.positions, binding, target, identity, fo));
  if (a.sim_start) {
    T3DV_ASSIGN_OR_RETURN(ReebGraph graph_i, analyze_mesh(source));
    const SimResult sim = compare_reeb_graphs(graph, graph_i);
    const std::vector<RigidTransform> start = initial_transforms(graph, graph_i, sim.pairs);
    T3DV_ASSIGN_OR_RETURN(FrameFit from_sim,
                          fit_node_transforms(rest.positions, binding, target, start, fo));
    if (from_sim.mean_error < fit.mean_error) fit = std::move(from_sim);
  }
  Prediction p{rest, binding.bone_count(), binding, fit.transforms};
  p.mesh.positions = skin_as_decoded(rest.positions, binding, fit.transforms);
  return p;
}

/// A keyframe as the file holds it: rest positions and triangles in the canonical decoded layout
/// (submeshes concatenated) and its skin binding.
struct StoredKeyframe {
  Mesh mesh;
  SkinBinding skin;
};

Result<StoredKeyframe> load_keyframe(const ContainerReader& reader, std::uint32_t k) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> payload, reader.read_keyframe(KeyframeIndex(k)));
  T3DV_ASSIGN_OR_RETURN(KeyframeChunk chunk, parse_keyframe_chunk(payload, reader.texture_count()));
  StoredKeyframe kf;
  for (const SubmeshEntry& e : chunk.submeshes) {
    T3DV_ASSIGN_OR_RETURN(Mesh sub, decode_keyframe_mesh(e.draco, KeyframeLimits{}));
    const auto base = std::uint32_t(kf.mesh.positions.size());
    kf.mesh.positions.insert(kf.mesh.positions.end(), sub.positions.begin(), sub.positions.end());
    for (const Triangle& t : sub.triangles)
      kf.mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  const std::uint32_t c = reader.find_chunk(format::kChunkSkin, k);
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> skin, reader.read_chunk(c));
  T3DV_ASSIGN_OR_RETURN(kf.skin, parse_skin_chunk(skin, std::uint32_t(kf.mesh.positions.size())));
  return kf;
}

/// The vertices each bone dominates (its largest-weight slot; ties: the lower slot).
std::vector<std::vector<std::uint32_t>> dominated_vertices(const SkinBinding& skin,
                                                           std::size_t vertex_count) {
  std::vector<std::vector<std::uint32_t>> owned(skin.bone_count());
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    int best = 0;
    for (int k = 1; k < kMaxBonesPerVertex; ++k)
      if (skin.weights[v][k] > skin.weights[v][best]) best = k;
    owned[skin.bones[v][best]].push_back(v);
  }
  return owned;
}

/// Per bone, the rigid transform (about its pivot) that best maps the rest positions of the
/// vertices it dominates onto their decoded positions at the previous frame (Kabsch): the
/// tracked start the encoder has for the next frame.
std::vector<RigidTransform> tracked_start(const StoredKeyframe& kf,
                                          const std::vector<Vec3f>& decoded) {
  const std::size_t B = kf.skin.bone_count();
  const auto owned = dominated_vertices(kf.skin, kf.mesh.positions.size());
  std::vector<RigidTransform> out(B);
  for (std::size_t b = 0; b < B; ++b) {
    if (owned[b].size() < 3) continue;
    Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
    for (std::uint32_t v : owned[b]) {
      ca += kf.mesh.positions[v].cast<double>();
      cb += decoded[v].cast<double>();
    }
    ca /= double(owned[b].size());
    cb /= double(owned[b].size());
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (std::uint32_t v : owned[b])
      h +=
          (kf.mesh.positions[v].cast<double>() - ca) * (decoded[v].cast<double>() - cb).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d r = svd.matrixV() * svd.matrixU().transpose();
    if (r.determinant() < 0) {
      Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
      fix(2, 2) = -1;
      r = svd.matrixV() * fix * svd.matrixU().transpose();
    }
    // p' = r (p − ca) + cb = r (p − c) + c + t with c the bone's pivot.
    const Eigen::Vector3d c = kf.skin.bone_pivots[b].cast<double>();
    out[b].rotation = quat_from_eigen(Eigen::Quaternionf(r.cast<float>()));
    out[b].translation = (cb - r * ca + r * c - c).cast<float>();
  }
  return out;
}

/// The 2.0 record's prediction: the previous frame's keyframe as stored (rest positions, its
/// own skin binding), its bones fitted onto frame i from the tracked start, skinned as the
/// decoder skins.
Result<Prediction> predict_from_keyframe(const StoredKeyframe& kf,
                                         const std::vector<Vec3f>& previous_decoded,
                                         const SurfaceTarget& target) {
  const std::vector<Vec3f> rest_normals = vertex_normals(kf.mesh);
  FitOptions fo;
  fo.rest_normals = rest_normals;  // adjacency: bones sharing a vertex (the graph is not stored)
  const std::vector<RigidTransform> start = tracked_start(kf, previous_decoded);
  T3DV_ASSIGN_OR_RETURN(FrameFit fit,
                        fit_node_transforms(kf.mesh.positions, kf.skin, target, start, fo));
  Prediction p{kf.mesh, kf.skin.bone_count(), kf.skin, fit.transforms};
  p.mesh.positions = skin_as_decoded(kf.mesh.positions, kf.skin, fit.transforms);
  return p;
}

/// `skin` with each bone's pivot moved to the centroid of the vertices it dominates in
/// `positions`.
SkinBinding with_centroid_pivots(SkinBinding skin, const std::vector<Vec3f>& positions) {
  const auto owned = dominated_vertices(skin, positions.size());
  for (std::size_t b = 0; b < owned.size(); ++b) {
    if (owned[b].empty()) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::uint32_t v : owned[b]) sum += positions[v].cast<double>();
    skin.bone_pivots[b] = (sum / double(owned[b].size())).cast<float>();
  }
  return skin;
}

/// The prediction a record based on a decoded frame could make: the previous frame's decoded
/// positions (its keyframe's vertices and triangles) with the keyframe's stored bone ids and
/// weights, each bone's pivot moved to the centroid of the vertices it dominates, fitted onto
/// frame i from no motion and skinned as the decoder skins.
Result<Prediction> predict_from_frame_inherited(const StoredKeyframe& kf,
                                                const std::vector<Vec3f>& previous_decoded,
                                                const SurfaceTarget& target) {
  StoredKeyframe posed = kf;
  posed.mesh.positions.assign(previous_decoded.begin(),
                              previous_decoded.begin() + std::ptrdiff_t(kf.mesh.positions.size()));
  posed.skin = with_centroid_pivots(kf.skin, posed.mesh.positions);
  const std::vector<Vec3f> rest_normals = vertex_normals(posed.mesh);
  FitOptions fo;
  fo.rest_normals = rest_normals;
  const std::vector<RigidTransform> identity(posed.skin.bone_count());
  T3DV_ASSIGN_OR_RETURN(
      FrameFit fit, fit_node_transforms(posed.mesh.positions, posed.skin, target, identity, fo));
  Prediction p{posed.mesh, posed.skin.bone_count(), posed.skin, fit.transforms};
  p.mesh.positions = skin_as_decoded(posed.mesh.positions, posed.skin, fit.transforms);
  return p;
}

/// The base moved by the quantised displacement toward `fitted` (codes in `q`).
std::vector<Vec3f> derived_positions(const std::vector<Vec3f>& base,
                                     const std::vector<Vec3f>& fitted, double step_mm,
                                     std::vector<std::array<std::int32_t, 3>>& q) {
  const auto step = float(step_mm * 1e-3);
  q.assign(fitted.size(), {});
  std::vector<Vec3f> out = base;
  for (std::size_t v = 0; v < fitted.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      q[v][c] = std::int32_t(std::lround((fitted[v][c] - base[v][c]) / step));
      out[v][c] = base[v][c] + float(q[v][c]) * step;
    }
  }
  return out;
}

/// One quantisation step's derived mesh: its coded bytes and PSNR against the source frame.
struct StepResult {
  double bytes = 0, psnr = 0, ref_to_test = 0, test_to_ref = 0;
};

/// The coded bytes of the codes `q` and the PSNR of `derived` against the source frame.
StepResult step_result(const std::vector<std::array<std::int32_t, 3>>& q,
                       const std::vector<std::vector<std::uint32_t>>& nb, const Mesh& source,
                       const Mesh& derived) {
  StepResult r;
  r.bytes = double(coded_bytes(q, nb));
  if (auto m = compare_meshes(source, derived); m.ok()) {
    r.psnr = m->psnr_db;
    r.ref_to_test = psnr_from_mse(m->mse_ref_to_test);
    r.test_to_ref = psnr_from_mse(m->mse_test_to_ref);
  }
  return r;
}

StepResult measure_step(const Mesh& base, const std::vector<Vec3f>& fitted,
                        const std::vector<std::vector<std::uint32_t>>& nb, const Mesh& source,
                        double step_mm) {
  std::vector<std::array<std::int32_t, 3>> q;
  Mesh derived = base;
  derived.positions = derived_positions(base.positions, fitted, step_mm, q);
  return step_result(q, nb, source, derived);
}

/// measure_step for a displacement carried in rest space: `rest_target` is the rest that skins
/// onto the fitted surface; the quantised rest is skinned by `transforms` and measured.
StepResult measure_step_rest(const Mesh& rest, const std::vector<Vec3f>& rest_target,
                             const SkinBinding& skin, const std::vector<RigidTransform>& transforms,
                             const std::vector<std::vector<std::uint32_t>>& nb, const Mesh& source,
                             double step_mm) {
  std::vector<std::array<std::int32_t, 3>> q;
  Mesh posed = rest;
  posed.positions =
      skin_as_decoded(derived_positions(rest.positions, rest_target, step_mm, q), skin, transforms);
  return step_result(q, nb, source, posed);
}

/// One switch to a new keyframe: the real keyframe's bytes and PSNR, the prediction's PSNR and
/// each step's derived result.
struct Switch {
  std::uint32_t frame = 0, keyframe = 0;
  std::size_t vertices = 0, bones = 0;
  double real_bytes = 0, real_psnr = 0, predicted_psnr = 0;
  std::vector<StepResult> steps;
  /// Later frames of the new keyframe's run (--follow), each fitted from the previous one's
  /// transforms with no residual: the derived rest (at --follow-step) and the real keyframe.
  std::vector<double> later_derived, later_real;
};

/// The posed positions `fitted` pulled back to rest space under the skinning of `rest` by
/// `transforms`: rest + A⁻¹ (fitted − skinned) per vertex, A the blend of the bones' rotations
/// (linear blend skinning is affine in the rest position, so skinning the result gives `fitted`
/// up to rounding).
std::vector<Vec3f> rest_space(const std::vector<Vec3f>& rest, const SkinBinding& skin,
                              const std::vector<RigidTransform>& transforms,
                              const std::vector<Vec3f>& skinned, const std::vector<Vec3f>& fitted) {
  std::vector<Eigen::Matrix3f> rot(transforms.size());
  for (std::size_t b = 0; b < transforms.size(); ++b) {
    const Quat q = dequantize_rotation(quantize_rotation(transforms[b].rotation));
    rot[b] = quat_to_eigen(q).toRotationMatrix();
  }
  std::vector<Vec3f> out(rest.size());
  for (std::size_t v = 0; v < rest.size(); ++v) {
    Eigen::Matrix3f a = Eigen::Matrix3f::Zero();
    for (int k = 0; k < kMaxBonesPerVertex; ++k)
      a += (float(skin.weights[v][k]) / float(kSkinWeightSum)) * rot[skin.bones[v][k]];
    out[v] = rest[v] + a.inverse() * (fitted[v] - skinned[v]);
  }
  return out;
}

/// Fits `rest` (bound by `skin`) onto the frames `later` one after the other, each from the
/// previous fit, and returns each skinned result's PSNR against its source frame.
Result<std::vector<double>> track(const Mesh& rest, const SkinBinding& skin,
                                  std::vector<RigidTransform> start,
                                  const std::vector<std::uint32_t>& later, const Capture& cap) {
  const std::vector<Vec3f> rest_normals = vertex_normals(rest);
  FitOptions fo;
  fo.rest_normals = rest_normals;
  std::vector<double> psnr;
  Mesh posed = rest;
  for (std::uint32_t f : later) {
    T3DV_ASSIGN_OR_RETURN(Mesh source, read_mesh(cap.frame_paths[f]));
    T3DV_ASSIGN_OR_RETURN(SurfaceTarget target, SurfaceTarget::build(source));
    T3DV_ASSIGN_OR_RETURN(FrameFit fit,
                          fit_node_transforms(rest.positions, skin, target, start, fo));
    posed.positions = skin_as_decoded(rest.positions, skin, fit.transforms);
    psnr.push_back(psnr_of(source, posed));
    start = fit.transforms;
  }
  return psnr;
}

/// The frames after `i` in the new keyframe's run, at most `count`.
std::vector<std::uint32_t> run_after(const std::vector<std::uint32_t>& keyframe_of, std::uint32_t i,
                                     std::uint32_t count) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t f = i + 1; f < keyframe_of.size() && out.size() < count; ++f) {
    if (keyframe_of[f] != keyframe_of[i]) break;
    out.push_back(f);
  }
  return out;
}

Result<Switch> measure_switch(const Capture& cap, const ContainerReader& reader, std::uint32_t i,
                              const DecodedFrame& prev, const DecodedFrame& cur, double real_bytes,
                              const std::vector<std::uint32_t>& keyframe_of, const Args& a) {
  T3DV_ASSIGN_OR_RETURN(Mesh source, read_mesh(cap.frame_paths[i]));
  T3DV_ASSIGN_OR_RETURN(SurfaceTarget target, SurfaceTarget::build(source));
  Prediction pred;
  const bool rest_mode = a.base == "rest";
  std::optional<StoredKeyframe> base_kf;
  if (a.base == "keyframe" || a.base == "frame-inherit" || rest_mode) {
    T3DV_ASSIGN_OR_RETURN(StoredKeyframe kf, load_keyframe(reader, prev.keyframe.value()));
    if (prev.positions.size() < kf.mesh.positions.size())
      return internal_error("the previous frame has fewer vertices than its keyframe");
    if (a.base == "keyframe" || rest_mode) {
      T3DV_ASSIGN_OR_RETURN(pred, predict_from_keyframe(kf, prev.positions, target));
      base_kf = kf;
    } else {
      T3DV_ASSIGN_OR_RETURN(pred, predict_from_frame_inherited(kf, prev.positions, target));
    }
  } else {
    T3DV_ASSIGN_OR_RETURN(Mesh previous_source, read_mesh(cap.frame_paths[i - 1]));
    T3DV_ASSIGN_OR_RETURN(pred, predict(prev.to_mesh(), previous_source, source, target, a));
  }
  const auto nb =
      encoder_detail::vertex_neighbours(pred.mesh.triangles, pred.mesh.positions.size());
  encoder_detail::DeriveOptions fit_options;
  fit_options.rounds = a.fit_rounds;
  fit_options.smooth = a.smooth;
  fit_options.two_sided = a.two_sided;
  fit_options.project = a.project;
  T3DV_ASSIGN_OR_RETURN(std::vector<Vec3f> fitted,
                        encoder_detail::move_onto(pred.mesh.positions, pred.mesh.triangles, source,
                                                  target, fit_options));
  Switch s;
  s.frame = i;
  s.keyframe = cur.keyframe.value();
  s.vertices = pred.mesh.positions.size();
  s.bones = pred.bones;
  s.real_bytes = real_bytes;
  s.real_psnr = psnr_of(source, cur.to_mesh());
  s.predicted_psnr = psnr_of(source, pred.mesh);
  // Rest mode: the displacement pulled back to the base keyframe's rest.
  std::vector<Vec3f> rest_target;
  if (rest_mode)
    rest_target = rest_space(base_kf->mesh.positions, pred.skin, pred.transforms,
                             pred.mesh.positions, fitted);
  for (double step : a.steps_mm) {
    s.steps.push_back(rest_mode ? measure_step_rest(base_kf->mesh, rest_target, pred.skin,
                                                    pred.transforms, nb, source, step)
                                : measure_step(pred.mesh, fitted, nb, source, step));
  }
  const std::vector<std::uint32_t> later = run_after(keyframe_of, i, a.follow);
  if (!later.empty()) {
    std::vector<std::array<std::int32_t, 3>> q;
    if (rest_mode) {
      // The base keyframe's rest plus the quantised rest-space displacement, with the base's
      // binding and pivots, tracked from its fit at frame i.
      Mesh derived = base_kf->mesh;
      derived.positions =
          derived_positions(base_kf->mesh.positions, rest_target, a.follow_step_mm, q);
      T3DV_ASSIGN_OR_RETURN(s.later_derived,
                            track(derived, pred.skin, pred.transforms, later, cap));
    } else {
      Mesh derived = pred.mesh;
      derived.positions = derived_positions(pred.mesh.positions, fitted, a.follow_step_mm, q);
      // The derived rest is frame i's pose: its start is no motion. As a rest, its pivots are
      // its bones' centroids (the KDRV would carry them).
      const SkinBinding skin = with_centroid_pivots(pred.skin, derived.positions);
      T3DV_ASSIGN_OR_RETURN(
          s.later_derived,
          track(derived, skin, std::vector<RigidTransform>(skin.bone_count()), later, cap));
    }
    // The real keyframe starts from its tracked transforms at frame i (Kabsch onto frame i's
    // decoded positions).
    T3DV_ASSIGN_OR_RETURN(StoredKeyframe real, load_keyframe(reader, s.keyframe));
    T3DV_ASSIGN_OR_RETURN(
        s.later_real, track(real.mesh, real.skin, tracked_start(real, cur.positions), later, cap));
  }
  return s;
}

void print_switch(const Switch& s, bool directions) {
  std::printf("%5u %3u %6zu %5zu %7.0f %8.2f %8.2f", s.frame, s.keyframe, s.vertices, s.bones,
              s.real_bytes, s.real_psnr, s.predicted_psnr);
  for (const StepResult& r : s.steps) {
    if (directions) std::printf(" [ref>test %.2f test>ref %.2f]", r.ref_to_test, r.test_to_ref);
    std::printf("  %8.0f %6.2f", r.bytes, r.psnr);
  }
  if (!s.later_derived.empty()) {
    double d = 0, r = 0;
    for (std::size_t k = 0; k < s.later_derived.size(); ++k) {
      d += s.later_derived[k];
      r += s.later_real[k];
    }
    const double n = double(s.later_derived.size());
    std::printf("  later %zu: derived %.2f real %.2f", s.later_derived.size(), d / n, r / n);
  }
  std::printf("\n");
}

void print_summary(const std::vector<Switch>& all, const Args& a, double geometry_bytes) {
  const double n = double(all.size());
  double real_b = 0, real_db = 0, pred_db = 0;
  for (const Switch& s : all) {
    real_b += s.real_bytes;
    real_db += s.real_psnr;
    pred_db += s.predicted_psnr;
  }
  std::printf("mean of %zu switches: real %.0f B at %.2f dB (predicted %.2f dB)", all.size(),
              real_b / n, real_db / n, pred_db / n);
  for (std::size_t k = 0; k < a.steps_mm.size(); ++k) {
    double b = 0, db = 0;
    for (const Switch& s : all) {
      b += s.steps[k].bytes;
      db += s.steps[k].psnr;
    }
    std::printf("; %.2f mm: %.0f B (%.2fx) at %.2f dB", a.steps_mm[k], b / n, b / real_b, db / n);
  }
  std::printf("\n");
  double ld = 0, lr = 0;
  std::size_t ln = 0;
  for (const Switch& s : all) {
    for (std::size_t k = 0; k < s.later_derived.size(); ++k) {
      ld += s.later_derived[k];
      lr += s.later_real[k];
      ++ln;
    }
  }
  if (ln > 0) {
    std::printf(
        "later frames of the new keyframes' runs (%zu), fitted without residual: derived "
        "rest (%.2f mm) %.2f dB, real keyframe %.2f dB\n",
        ln, a.follow_step_mm, ld / double(ln), lr / double(ln));
  }
  if (!(a.floor_db > 0)) return;
  // An encoder choosing per switch: derived where it reaches the floor, coded elsewhere.
  for (std::size_t k = 0; k < a.steps_mm.size(); ++k) {
    std::size_t taken = 0;
    double saved = 0;
    for (const Switch& s : all) {
      if (s.steps[k].psnr < a.floor_db) continue;
      ++taken;
      saved += s.real_bytes - s.steps[k].bytes;
    }
    std::printf(
        "%.2f mm, derived where >= %.2f dB: %zu of %zu switches, %.0f B saved = %.1f %% of "
        "the file's bytes without textures\n",
        a.steps_mm[k], a.floor_db, taken, all.size(), saved, 100 * saved / geometry_bytes);
  }
}

Result<double> geometry_bytes_of(const ContainerReader& reader) {
  double b = 0;
  for (const ChunkInfo& c : reader.chunks()) {
    if (c.type != format::kChunkTexture) b += double(c.payload_bytes);
  }
  return b;
}

int run(const Args& a) {
  auto cap = open_capture(a.capture);
  if (!cap.ok()) return fail(cap.status());
  auto dec = Decoder::open(a.file);
  if (!dec.ok()) return fail(dec.status());
  auto reader = ContainerReader::open(a.file);
  if (!reader.ok()) return fail(reader.status());
  const std::uint32_t frames =
      std::min<std::uint32_t>(dec->frame_count(), std::uint32_t(cap->frame_paths.size()));
  auto keyframe_bytes = [&](std::uint32_t k) {
    double b = 0;
    for (std::uint32_t type : {format::kChunkKeyframe, format::kChunkSkin}) {
      const std::uint32_t c = reader->find_chunk(type, k);
      if (c < reader->chunks().size()) b += double(reader->chunks()[c].payload_bytes);
    }
    return b;
  };
  std::printf("%s: %u frames, %u keyframes\n", a.file.c_str(), frames, dec->keyframe_count());
  std::printf("frame  kf  verts bones  real B  real dB  pred dB");
  for (double s : a.steps_mm) std::printf("  %4.2fmm B  dB   ", s);
  std::printf("\n");
  std::vector<std::uint32_t> keyframe_of(frames);
  if (a.follow > 0) {
    DecodedFrame f;
    for (std::uint32_t i = 0; i < frames; ++i) {
      if (Status st = dec->decode(FrameIndex(i), f, false); !st.ok()) return fail(st);
      keyframe_of[i] = f.keyframe.value();
    }
  }
  std::vector<Switch> all;
  std::vector<bool> seen(dec->keyframe_count(), false);
  DecodedFrame prev, cur;
  for (std::uint32_t i = 0; i < frames; ++i) {
    if (Status st = dec->decode(FrameIndex(i), cur, false); !st.ok()) return fail(st);
    const std::uint32_t k = cur.keyframe.value();
    const bool fresh = !seen[k];
    seen[k] = true;
    if (i > 0 && fresh && (a.max_switches == 0 || all.size() < a.max_switches)) {
      auto s = measure_switch(*cap, *reader, i, prev, cur, keyframe_bytes(k), keyframe_of, a);
      if (!s.ok()) return fail(s.status().with_context("frame " + std::to_string(i)));
      print_switch(*s, a.directions);
      all.push_back(std::move(s).value());
    }
    std::swap(prev, cur);
  }
  if (all.empty()) {
    std::printf("no keyframe switch to a new keyframe\n");
    return 0;
  }
  print_summary(all, a, *geometry_bytes_of(*reader));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"cost of keyframes derived from the previous frame's decoded mesh"};
  app.add_option("capture", a.capture, "the capture the file was encoded from")->required();
  app.add_option("file", a.file, "the encoded .t3dv")->required();
  app.add_option("--steps", a.steps_mm, "displacement quantisation steps in mm")->delimiter(',');
  app.add_option("--fit-rounds", a.fit_rounds, "closest-point rounds")->check(CLI::Range(0, 50));
  app.add_option("--smooth", a.smooth, "smoothing rounds per fit round")->check(CLI::Range(0, 100));
  app.add_option("--max-switches", a.max_switches, "stop after N switches (0: all)");
  app.add_option("--two-sided", a.two_sided, "target vertices pull their nearest base vertex");
  app.add_option("--project", a.project, "project each vertex to the surface at the end");
  app.add_option("--sim-start", a.sim_start, "also fit from SIM's start, keep the better");
  app.add_option(
         "--base", a.base,
         "frame-inherit (default): the previous frame's decoded positions with its keyframe's "
         "binding; keyframe: that keyframe as stored, tracked start; frame: the previous "
         "frame's decoded mesh with a fresh binding; rest: as keyframe, the displacement carried "
         "in "
         "the keyframe's rest space")
      ->check(CLI::IsMember({"keyframe", "frame-inherit", "frame", "rest"}));
  app.add_option("--follow", a.follow,
                 "also fit the derived rest and the real keyframe onto up to N later frames of "
                 "the new keyframe's run (no residual), to compare them as rests");
  app.add_option("--follow-step", a.follow_step_mm, "the derived rest's step for --follow, mm");
  app.add_option("--floor", a.floor_db,
                 "also sum the switches whose derived PSNR reaches this (e.g. the encode's mean)");
  app.add_flag("--directions", a.directions, "print each direction's PSNR of the derived mesh");
  CLI11_PARSE(app, argc, argv);
  return run(a);
}
