// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// Keyframe meshes as Draco bitstreams (third-party players already have Draco): positions,
// per-corner UVs and a per-face material id. The decoded layout is canonical — it is what the
// skin binding indexes and what conforming decoders output (spec/t3dv-format.md §7.1, "Decoded
// layout (canonical)").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/format.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// Draco settings of a keyframe bitstream. The defaults are the encoder's
/// (EncoderAdvancedOptions::keyframe_*; keyframes.cpp checks that they agree).
struct KeyframeEncodeOptions {
  int position_bits = 11;  ///< Draco position quantisation (1..30); 11 bits ≈ 0.9 mm over 1.8 m
  int uv_bits = 10;        ///< Draco texture-coordinate quantisation (≥ 10, Draco's default)
  int compression_level = 7;  ///< 0..10, as Draco's tools (speed = 10 − level)
};

/// Encodes positions, UVs (if any) and the submesh material of every face with Draco's
/// Edgebreaker. Errors: kInvalidArgument (bad options, empty mesh, more than 65535 materials),
/// kInternal when Draco fails. Precondition: validate_mesh(mesh) succeeded.
Result<std::vector<std::uint8_t>> encode_keyframe_mesh(const Mesh& mesh,
                                                       const KeyframeEncodeOptions& options = {});

/// Bounds applied to a keyframe bitstream before and after Draco decodes it. The defaults are
/// the baseline profile's (format.h), with as many triangles per vertex as the decoder allows.
struct KeyframeLimits {
  std::uint32_t max_vertices = format::BaselineProfile::max_vertices_per_keyframe;
  std::uint32_t max_triangles = 2 * format::BaselineProfile::max_vertices_per_keyframe;
  std::uint32_t material_count = 65535;  ///< material ids must be < this
};

/// What the Draco header and connectivity prefix declare, read without running Draco.
struct DracoPrefix {
  std::uint8_t version_major = 0, version_minor = 0;
  std::uint32_t encoded_vertices = 0;
  std::uint32_t faces = 0;
};

/// Pre-parses a Draco bitstream: magic "DRACO", version 2.2, triangle mesh, Edgebreaker with
/// the standard or valence traversal, no metadata flag, and the vertex/face counts, checked
/// against `limits`. Draco never sees input that fails this. Errors: kCorrupt / kUnsupported /
/// kLimitExceeded naming the byte offset.
Result<DracoPrefix> parse_draco_prefix(std::span<const std::uint8_t> bytes,
                                       const KeyframeLimits& limits = {});

/// Decodes a keyframe. Canonical layout: one vertex per Draco point in Draco's decoded order,
/// `uvs` parallel to the vertices (uv_triangles == triangles) when the stream has UVs;
/// triangles in Draco's decoded face order, stably grouped by ascending material id into
/// `submeshes` (one per material present). `materials` has one default entry per id up to the
/// highest used (the container supplies names and textures). The result passes validate_mesh.
/// Errors: those of parse_draco_prefix, kCorrupt when Draco fails or its output has unexpected
/// attributes, out-of-range material ids or counts above the limits.
Result<Mesh> decode_keyframe_mesh(std::span<const std::uint8_t> bytes,
                                  const KeyframeLimits& limits = {});

}  // namespace t3dv
