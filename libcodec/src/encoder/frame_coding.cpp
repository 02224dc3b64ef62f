#include "frame_coding.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "t3dv/internal/residual.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/internal/subdivision.h"
#include "t3dv/quality.h"

namespace t3dv::encoder_detail {

namespace {

/// Residuals beyond this are not surface detail but a wrong correspondence (self-contact, a
/// limb the fit lost): such vertices keep their skinned position.
constexpr float kMaxResidualMetres = 0.03f;

Mesh as_mesh(const std::vector<Vec3f>& positions, const std::vector<Triangle>& triangles) {
  Mesh m;
  m.positions = positions;
  m.triangles = triangles;
  return m;
}

/// A rigid motion p' = R p + t of the whole keyframe.
struct Rigid {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

/// A rigid alignment of the keyframe in progress: its motion, each sample's last closest
/// triangle (the next query starts from it), and the mean distance of the last iteration.
struct RigidSearch {
  Rigid m;
  std::vector<TriangleIndex> hint;
  double mean = 0;
  int iterations = 0;
  bool converged = false;
};

/// Rigid point-to-plane ICP of the sampled keyframe vertices onto the target, continued up to
/// `until` iterations in all (a search stopped and resumed takes exactly the same steps).
void rigid_icp(const EncodedKeyframe& kf, const SurfaceTarget& target, RigidSearch& s, int until) {
  Rigid& m = s.m;
  s.hint.resize(kf.sample.size());
  std::vector<double> d;
  for (; s.iterations < until && !s.converged; ++s.iterations) {
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    d.clear();
    std::vector<std::pair<Eigen::Vector3d, SurfaceHit>> pairs;
    for (std::size_t i = 0; i < kf.sample.size(); ++i) {
      const std::uint32_t v = kf.sample[i];
      const Eigen::Vector3d p = m.r * kf.rest[v].cast<double>() + m.t;
      const SurfaceHit h = target.closest(p.cast<float>(), s.hint[i]);
      s.hint[i] = h.triangle;
      pairs.push_back({p, h});
      d.push_back(h.distance);
    }
    if (d.empty()) {
      s.mean = 0;
      s.converged = true;
      return;
    }
    std::vector<double> sorted = d;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cut = std::max(3.0 * sorted[sorted.size() / 2], 0.004);
    s.mean = 0;
    for (double x : d) s.mean += x;
    s.mean /= double(d.size());
    for (const auto& [p, h] : pairs) {
      if (h.distance > cut) continue;
      const Eigen::Vector3d n = h.normal.cast<double>();
      Eigen::Matrix<double, 6, 1> j;
      j << p.cross(n), n;
      const double res = (p - h.point.cast<double>()).dot(n);
      a += j * j.transpose();
      b -= j * res;
    }
    a.diagonal().array() += 1e-9;
    const Eigen::Matrix<double, 6, 1> x = a.ldlt().solve(b);
    const Eigen::Vector3d w = x.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dr = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
    m.r = dr * m.r;
    m.t = dr * m.t + x.tail<3>();
    if (angle < 1e-5 && x.tail<3>().norm() < 1e-6) s.converged = true;
  }
}

/// Iterations of the rigid alignment: all of them for the candidates that stay in the running
/// after the screening iterations, those within kRigidKeepFactor of the best mean distance.
/// A wrong half turn is typically 4-40 times worse after two iterations; the winner after all
/// ten was within 1.5 times of the best after two in all 170 run starts of a 300-frame sample
/// encode (and it takes the same steps either way, so the start is the same as without
/// screening).
constexpr int kRigidIterations = 10;
constexpr int kRigidScreenIterations = 2;
constexpr double kRigidKeepFactor = 2.0;

/// Starting transforms of a run's first frame: the whole keyframe aligned rigidly to the frame
/// (the body may have walked or turned), trying the principal-axis flips so that a turned body
/// is found too; every bone starts from that motion. Later frames of a run start from the
/// previous frame's fit.
std::vector<RigidTransform> starting_transforms(const EncodedKeyframe& kf,
                                                const ReebGraph& key_graph,
                                                const ReebGraph& frame_graph,
                                                const SurfaceTarget& target,
                                                const std::vector<RigidTransform>* previous) {
  const std::size_t bones = kf.skin.bone_count();
  if (previous && previous->size() == bones) return *previous;
  Eigen::Vector3d ck = Eigen::Vector3d::Zero(), cf = Eigen::Vector3d::Zero();
  if (!key_graph.components.empty()) ck = key_graph.components[0].centroid.cast<double>();
  if (!frame_graph.components.empty()) cf = frame_graph.components[0].centroid.cast<double>();
  // Rotations about the centroid: identity and the half turns about each axis (the sign
  // ambiguities of a body's principal axes), then the best after ICP.
  std::vector<Eigen::Matrix3d> rotations = {Eigen::Matrix3d::Identity()};
  for (int axis = 0; axis < 3; ++axis)
    rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(axis)).toRotationMatrix());
  std::vector<RigidSearch> searches(rotations.size());
  double screened = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < rotations.size(); ++c) {
    searches[c].m.r = rotations[c];
    searches[c].m.t = cf - rotations[c] * ck;
    rigid_icp(kf, target, searches[c], kRigidScreenIterations);
    screened = std::min(screened, searches[c].mean);
  }
  Rigid best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (RigidSearch& s : searches) {
    if (!(s.mean <= kRigidKeepFactor * screened)) continue;
    rigid_icp(kf, target, s, kRigidIterations);
    if (s.mean < best_cost) {
      best_cost = s.mean;
      best = s.m;
    }
  }
  RigidTransform body;
  body.rotation = quat_from_eigen(Eigen::Quaternionf(best.r.cast<float>()).normalized());
  std::vector<RigidTransform> out(bones, body);
  for (std::size_t b = 0; b < bones; ++b) {
    const Eigen::Vector3d pivot = kf.skin.bone_pivots[b].cast<double>();
    out[b].translation = (best.r * pivot + best.t - pivot).cast<float>();
  }
  return out;
}

/// The signed offset of the frame's surface along `dir` from `p` (within kMaxResidualMetres),
/// else the closest point's offset along it when that is within the bound.
std::optional<float> offset_to_surface(const SurfaceTarget& target, const Vec3f& p,
                                       const Vec3f& dir) {
  std::optional<float> s = target.along(p, dir, kMaxResidualMetres);
  if (!s) {
    const SurfaceHit hit = target.closest(p);
    const float d = (hit.point - p).dot(dir);
    if (std::abs(d) <= kMaxResidualMetres) s = d;
  }
  return s;
}

std::int32_t quantize(float s, float step) {
  const double units = std::nearbyint(double(s) / double(step));
  return std::int32_t(
      std::clamp(units, -double(format::kResidualMaxUnits), double(format::kResidualMaxUnits)));
}

/// Midpoint values of the subdivided, displaced keyframe (spec/reconstruction.md §4.1): each
/// midpoint moved along its direction onto the frame's surface, quantised by `step`.
std::vector<std::int32_t> midpoint_values(const SubdivisionTopology& st,
                                          const std::vector<Vec3f>& displaced,
                                          const std::vector<Vec3f>& normals,
                                          const SurfaceTarget& target, float step) {
  std::vector<Vec3f> mids, dirs;
  midpoint_predictions(st, displaced, normals, mids, dirs);
  std::vector<std::int32_t> values(st.midpoint_count(), 0);
  for (std::uint32_t e = 0; e < st.midpoint_count(); ++e) {
    if (dirs[e].squaredNorm() == 0.0f) continue;
    if (std::optional<float> s = offset_to_surface(target, mids[e], dirs[e]))
      values[e] = quantize(*s, step);
  }
  return values;
}

}  // namespace

void skin_keyframe(const EncodedKeyframe& kf, const std::vector<RigidTransform>& transforms,
                   std::vector<Vec3f>& out) {
  std::vector<BoneMatrix> bones(transforms.size());
  for (std::size_t b = 0; b < transforms.size(); ++b)
    bones[b] = bone_matrix(transforms[b], kf.skin.bone_pivots[b]);
  out.resize(kf.rest.size());
  skin_positions(kf.rest, kf.skin, bones, out);
}

Result<FrameReference> frame_reference(const Mesh& frame) {
  FrameReference ref;
  T3DV_ASSIGN_OR_RETURN(ref.grid, grid_for_reference(frame));
  T3DV_ASSIGN_OR_RETURN(ref.voxels, voxelize(frame, ref.grid));
  return ref;
}

Result<FrameResult> fit_frame(const SurfaceTarget& target, const ReebGraph& frame_graph,
                              const EncodedKeyframe& kf, const ReebGraph& key_graph,
                              const std::vector<RigidTransform>* previous,
                              const EncoderOptions& options) {
  FrameResult r;
  const std::vector<RigidTransform> initial =
      starting_transforms(kf, key_graph, frame_graph, target, previous);
  FitOptions fo;
  fo.rest_normals = kf.rest_normals;
  fo.adjacency = kf.adjacency;
  fo.translation_step = options.advanced.translation_step;
  fo.error_vertices = 2000;      // the reported error: an even subset is enough
  fo.exact_start_error = false;  // only the never-worse decision needs the start's error
  T3DV_ASSIGN_OR_RETURN(FrameFit fit, fit_node_transforms(kf.rest, kf.skin, target, initial, fo));
  r.fitted = fit.transforms;
  r.fit_error_mm = fit.mean_error * 1000.0;
  T3DV_ASSIGN_OR_RETURN(r.record,
                        quantize_transforms(fit.transforms, options.advanced.translation_step));
  return r;
}

namespace {

/// The decoder's positions of a fitted frame without residual.
std::vector<Vec3f> skinned_positions(const EncodedKeyframe& kf, const FrameResult& r) {
  std::vector<Vec3f> skinned;
  skin_keyframe(kf, dequantize_transforms(r.record), skinned);
  return skinned;
}

Status measure_skinned(const FrameReference& reference, const EncodedKeyframe& kf,
                       const std::vector<Vec3f>& skinned, FrameResult& r) {
  // The metric on the frame's own grid, for the guard and the summary.
  T3DV_ASSIGN_OR_RETURN(const VoxelSet plain,
                        voxelize(as_mesh(skinned, kf.triangles), reference.grid));
  T3DV_ASSIGN_OR_RETURN(const FrameMetric plain_metric,
                        compare_voxel_sets(reference.voxels, plain));
  r.psnr_without_residual_db = r.psnr_db = plain_metric.psnr_db;
  r.plain_mse = plain_metric.mse;
  return {};
}

/// The residual layer and its guard on the skinned positions of a measured frame.
Status residual_skinned(const SurfaceTarget& target, const FrameReference& reference,
                        const EncodedKeyframe& kf, const EncoderOptions& options,
                        const std::vector<Vec3f>& skinned, FrameResult& r) {
  const MetricGrid& grid = reference.grid;
  const VoxelSet& ref = reference.voxels;
  const float step = float(residual_step_mm(options.quality) / 1000.0);
  std::vector<Vec3f> normals(skinned.size());
  weld_normals(skinned, kf.triangles, kf.weld, normals);
  std::vector<std::int32_t> values(skinned.size(), 0);
  for (std::uint32_t v = 0; v < skinned.size(); ++v) {
    if (kf.weld[v] != v) {
      values[v] = values[kf.weld[v]];  // copies at seams move with their root
      continue;
    }
    if (normals[v].squaredNorm() == 0.0f) continue;
    if (std::optional<float> s = offset_to_surface(target, skinned[v], normals[v]))
      values[v] = quantize(*s, step);
  }
  std::vector<Vec3f> displaced = skinned;
  apply_residual(displaced, normals, values, step);
  T3DV_ASSIGN_OR_RETURN(const VoxelSet with, voxelize(as_mesh(displaced, kf.triangles), grid));
  T3DV_ASSIGN_OR_RETURN(const FrameMetric with_metric, compare_voxel_sets(ref, with));
  // The guard: a frame is never worse with its residual (and its subdivision) than without,
  // and is subdivided only when that makes it better still.
  double best_mse = r.plain_mse;
  bool keep_residual = false;
  if (with_metric.mse <= r.plain_mse) {
    keep_residual = true;
    r.psnr_db = with_metric.psnr_db;
    best_mse = with_metric.mse;
  }
  if (kf.subdivision) {
    const SubdivisionTopology& st = *kf.subdivision;
    const float mstep = float(double(step) * options.advanced.midpoint_step_factor);
    std::vector<std::int32_t> mids = midpoint_values(st, displaced, normals, target, mstep);
    std::vector<Vec3f> sub(st.vertex_count());
    subdivide_positions(st, displaced, normals, mids, mstep, sub);
    T3DV_ASSIGN_OR_RETURN(const VoxelSet sv, voxelize(as_mesh(sub, st.triangles), grid));
    T3DV_ASSIGN_OR_RETURN(const FrameMetric sm, compare_voxel_sets(ref, sv));
    if (sm.mse < best_mse) {  // best_mse <= the plain MSE: never worse than without
      keep_residual = true;
      r.midpoints = std::move(mids);
      r.midpoint_step = mstep;
      r.psnr_db = sm.psnr_db;
    }
  }
  if (keep_residual) {
    r.residual = std::move(values);
    r.residual_step = step;
  }
  return {};
}

}  // namespace

Status finish_frame(const SurfaceTarget& target, const FrameReference& reference,
                    const EncodedKeyframe& kf, const EncoderOptions& options, FrameResult& r) {
  const std::vector<Vec3f> skinned = skinned_positions(kf, r);
  T3DV_RETURN_IF_ERROR(measure_skinned(reference, kf, skinned, r));
  if (options.quality <= 0) return {};
  return residual_skinned(target, reference, kf, options, skinned, r);
}

Status measure_plain(const FrameReference& reference, const EncodedKeyframe& kf, FrameResult& r) {
  return measure_skinned(reference, kf, skinned_positions(kf, r), r);
}

Status add_residual(const SurfaceTarget& target, const FrameReference& reference,
                    const EncodedKeyframe& kf, const EncoderOptions& options, FrameResult& r) {
  if (options.quality <= 0) return {};
  return residual_skinned(target, reference, kf, options, skinned_positions(kf, r), r);
}

double intra_residual_bytes(const FrameResult& r) {
  if (r.residual.empty()) return 0;
  ResidualRecord rec;
  rec.kind = format::kResidualIntra;
  rec.step = r.residual_step;
  rec.values = r.residual;
  auto bytes = encode_residual_record(rec);
  return bytes.ok() ? double(bytes->size()) : 0.0;
}

}  // namespace t3dv::encoder_detail
