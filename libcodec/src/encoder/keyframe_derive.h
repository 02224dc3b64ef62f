// Derived keyframes (format 2.0, docs/format-2.md; t3dv/internal/derived_keyframe.h): a
// new keyframe built from an earlier one instead of coded from scratch. The base's bones are
// fitted onto the new keyframe's source frame, the skinned base is moved onto that frame's
// surface, and the move is pulled back into the base's rest space and quantised. The result
// keeps the base's connectivity, UVs, textures and skin binding, and costs one zstd frame.
#pragma once

#include <cstdint>
#include <vector>

#include "frame_coding.h"
#include "keyframes.h"
#include "t3dv/internal/derived_keyframe.h"
#include "t3dv/internal/fitting.h"

namespace t3dv::encoder_detail {

struct DeriveOptions {
  float step_m = 1e-3f;    ///< metres per displacement unit
  int rounds = 20;         ///< rounds of the two-sided closest-point displacement
  int smooth = 2;          ///< Jacobi smoothing passes of each round's displacement
  bool two_sided = true;   ///< surface points pull their nearest vertex too (move_onto)
  bool project = true;     ///< each vertex projected onto the surface at the end
  int balance_rounds = 3;  ///< rounds of chord balancing after the projection (move_onto)
  int threads = 0;         ///< for the closest-point queries; 0 = all cores (no effect on output)
};

/// Each vertex's neighbours (sharing a triangle), sorted, unique.
std::vector<std::vector<std::uint32_t>> vertex_neighbours(const std::vector<Triangle>& triangles,
                                                          std::size_t vertex_count);

/// The mesh (`positions`, `triangles`) moved onto the surface of `source` (`target`): rounds of
/// a closest-point displacement, smoothed; with two_sided, each source vertex also pulls the
/// nearest corner of its closest moved triangle, so that surface no vertex is nearest to is
/// covered too (pulled one way only, a limb's new surface is left uncovered); with project,
/// each vertex ends on its closest surface point; then balance_rounds rounds move the vertices
/// so that their triangles, not only their corners, lie on the surface on average (fast_dance
/// seeds 2 and 7, 60 frames: BD-rate −64.1 → −64.1 % and −48.1 → −49.9 %, q5 bytes −3 and −4 %
/// at −0.01 and −0.03 dB; the encode takes 6 % longer). Errors: SurfaceTarget::build's.
Result<std::vector<Vec3f>> move_onto(std::vector<Vec3f> positions,
                                     const std::vector<Triangle>& triangles, const Mesh& source,
                                     const SurfaceTarget& target, const DeriveOptions& options);

/// The keyframe derived from `base` (keyframe number `base_index` of the encoder's list) onto
/// frame `frame` (`source`, its surface `target`), the base's bones posed by `fit` (a
/// fit_frame result of the base onto that frame). The record's base_keyframe is `base_index`
/// (the writer renumbers it). Deterministic. Errors: the record's (a displacement beyond the
/// record's range).
Result<EncodedKeyframe> derive_keyframe(const EncodedKeyframe& base, std::uint32_t base_index,
                                        FrameIndex frame, const Mesh& source,
                                        const SurfaceTarget& target, const FrameResult& fit,
                                        const DeriveOptions& options);

/// The KDRV payload of a derived keyframe (base renumbered to `base_number`). Errors:
/// encode_derived_keyframe's.
Result<std::vector<std::uint8_t>> derived_payload(const EncodedKeyframe& kf,
                                                  std::uint32_t base_number);

}  // namespace t3dv::encoder_detail
