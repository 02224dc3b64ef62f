// The per-frame Draco baseline of bench_compare / bench_decode: one frame as one Draco
// bitstream with positions and per-corner UVs (what `draco_encoder -qp QP -qt 10 -cl 7` writes
// for a textured OBJ), and its decode back to positions and triangles for the metric.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv::bench {

struct DracoFrameOptions {
  int qp = 11;  ///< position quantisation bits
  int qt = 10;  ///< texture-coordinate quantisation bits (Draco's default)
  int cl = 7;   ///< compression level 0..10 (speed = 10 − cl), as Draco's tools
};

/// Encodes positions and (if the mesh has them) UVs with Edgebreaker. Materials are not
/// carried (a single-material frame needs none). Errors: kInvalidArgument (no triangles),
/// kInternal when Draco fails.
Result<std::vector<std::uint8_t>> draco_encode_frame(const Mesh& mesh,
                                                     const DracoFrameOptions& options);

/// Decodes a bitstream of draco_encode_frame into positions, UVs (uv_triangles = triangles) and
/// triangles: what a player needs to draw it. Reuses `out`'s buffers.
/// Errors: kCorrupt when Draco fails or the stream has no positions.
Status draco_decode_frame(std::span<const std::uint8_t> bytes, Mesh& out);

}  // namespace t3dv::bench
