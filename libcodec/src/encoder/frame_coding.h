// Per-frame side of the encoder: node transforms fitted to the frame's surface, quantised as
// the decoder will read them, and the residual layer computed on the decoder's exact skinned
// positions (closed loop), kept only where it makes the frame better.
#pragma once

#include <cstdint>
#include <vector>

#include "keyframes.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/fitting.h"
#include "t3dv/quality.h"

namespace t3dv::encoder_detail {

struct FrameResult {
  TransformRecord record;              ///< quantised stored transforms
  std::vector<RigidTransform> fitted;  ///< unquantised fit (the next frame's starting point)
  /// Absolute residual values per keyframe vertex (units of residual_step); empty when the
  /// frame carries no residual (quality 0, or the guard rejected it).
  std::vector<std::int32_t> residual;
  float residual_step = 0;
  /// Level-1 subdivision midpoint values (units of midpoint_step), empty when the frame is not
  /// subdivided (the encode does not use it, or the guard rejected it).
  std::vector<std::int32_t> midpoints;
  float midpoint_step = 0;
  double fit_error_mm = 0;  ///< mean distance of the skinned keyframe to the frame's surface
  double psnr_db = 0;       ///< metric PSNR of what the decoder outputs for this frame if stored
  double psnr_without_residual_db = 0;
  double plain_mse = 0;  ///< metric MSE without residual (the residual guard's bound)
};

/// The frame's voxels on its own metric grid: what every coding of the frame is measured against
/// (the same for every keyframe tried, so the encoder may keep it across trials).
struct FrameReference {
  MetricGrid grid;
  VoxelSet voxels;
};

/// Voxelises `frame` on its own grid. Errors: the metric's (grid_for_reference, voxelize).
Result<FrameReference> frame_reference(const Mesh& frame);

/// The sequential half of coding a frame: node transforms fitted to the frame's surface, from
/// `previous` (the previous frame's fit when it used the same keyframe; may be null) or a rigid
/// alignment. Sets record, fitted and fit_error_mm. Deterministic.
Result<FrameResult> fit_frame(const SurfaceTarget& target, const ReebGraph& frame_graph,
                              const EncodedKeyframe& kf, const ReebGraph& key_graph,
                              const std::vector<RigidTransform>* previous,
                              const EncoderOptions& options);

/// The independent half: the metric of the skinned keyframe (measure_plain), then the residual
/// layer with its guard (add_residual), on top of a fit_frame result. Frames of one run may be
/// finished in any order and in parallel. Deterministic.
Status finish_frame(const SurfaceTarget& target, const FrameReference& reference,
                    const EncodedKeyframe& kf, const EncoderOptions& options, FrameResult& r);

/// Sets psnr_db, psnr_without_residual_db and plain_mse of a fit_frame result: what the fit
/// alone scores (all a trial judged by the fit needs).
Status measure_plain(const FrameReference& reference, const EncodedKeyframe& kf, FrameResult& r);

/// The residual layer of a measure_plain result (nothing at quality 0).
Status add_residual(const SurfaceTarget& target, const FrameReference& reference,
                    const EncodedKeyframe& kf, const EncoderOptions& options, FrameResult& r);

/// The bytes of the frame's residual coded as an intra record (0 without residual): the
/// estimate trials compare residual layers by.
double intra_residual_bytes(const FrameResult& r);

/// Decoder-exact skinning of `kf` by the transforms of a stored record (or any dequantized
/// set): bone matrices, then skin_positions.
void skin_keyframe(const EncodedKeyframe& kf, const std::vector<RigidTransform>& transforms,
                   std::vector<Vec3f>& out);

}  // namespace t3dv::encoder_detail
