// The texture: a 1024x1024 atlas of one tile per body part (5 x 4 tiles), and per-corner UVs
// from body-attached cylindrical coordinates (angle about the bone, position along it), so
// the pattern moves with the body.
#pragma once

#include <array>
#include <cstdint>

#include "body.h"
#include "mesher.h"
#include "t3dv/io.h"
#include "t3dv/mesh.h"

namespace t3dv::synth {

inline constexpr int kAtlasSize = 1024;
inline constexpr int kTileColumns = 5, kTileRows = 4;
static_assert(kTileColumns * kTileRows >= kPartCount);

/// Which tile holds each part, and a colour tint.
struct AtlasLayout {
  std::array<int, kPartCount> slot;
  std::array<float, 3> tint;
};
/// Identity layout, no tint — or, per frame, a shuffled layout and a tint from (seed, frame).
AtlasLayout atlas_layout(bool per_frame, std::uint64_t seed, std::uint32_t frame);

Image render_atlas(const AtlasLayout& layout);

/// Fills mesh.uvs / mesh.uv_triangles: each triangle takes one part (its corners' majority)
/// and its corners' coordinates in that part's chart; a triangle across the chart's angular
/// seam gets corners past u = 1 (the tile repeats a quarter period to hold them).
void assign_uvs(const RawMesh& raw, const std::vector<Primitive>& prims, const AtlasLayout& layout,
                Mesh& mesh);

}  // namespace t3dv::synth
