// The decoder's two third-party codecs behind replaceable hooks: the keyframe meshes' Draco
// decode and the zstd decode of SKIN, XFRM and RESD payloads (spec/t3dv-format.md §7). The
// default hooks call the Draco and zstd libraries; a build that cannot link them (the web
// player supplies both from JavaScript) installs its own with set_codec_hooks().
//
// A hook only runs the third-party decoder and reports what it produced; everything the spec
// says about the result (the Draco pre-parse, counts and limits, attribute and material checks,
// the canonical face order, the zstd frame's declared and exact sizes) stays in the one
// implementation that calls it, so a replacement cannot change those rules. A replacement must
// produce the same bytes as the libraries for decoding to stay bit-exact (the conformance
// vectors decide).
//
// Advanced interface: players use t3dv/t3dv.h (or t3dv/decoder.h) and never need this header.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). set_codec_hooks() is process-wide: call it
// before the first decoder decodes, never while another thread decodes. Hooks themselves may be
// called from several threads at once (one per decoder) and must be reentrant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/status.h"

namespace t3dv {

/// A Draco bitstream as a Draco decoder hands it back, in Draco's decoded point and face order.
struct DracoMeshData {
  std::uint32_t point_count = 0;
  std::vector<float> positions;          ///< 3 per point (the POSITION attribute as float)
  std::vector<float> uvs;                ///< 2 per point (TEX_COORD as float); empty when absent
  std::vector<std::uint16_t> materials;  ///< 1 per point (the GENERIC uint16 attribute)
  std::vector<std::uint32_t> faces;      ///< 3 point ids per face
};

/// What a zstd frame's header and block structure declare (ZSTD_getFrameContentSize and
/// ZSTD_findFrameCompressedSize).
struct ZstdFrameInfo {
  bool valid = false;          ///< false: not a zstd frame (or truncated)
  bool size_declared = false;  ///< the header declares its content size
  std::uint64_t content_bytes = 0;
  /// Bytes of the first frame (header, blocks and checksum); 0 when it cannot be determined.
  std::uint64_t frame_bytes = 0;
};

struct CodecHooks {
  /// Decodes a Draco bitstream (which has passed parse_draco_prefix). Fills `out` with the
  /// point count, the attributes above and the faces. Errors: kCorrupt when the decoder fails,
  /// an attribute other than one 3-component POSITION, at most one 2-component TEX_COORD and
  /// one 1-component uint16 GENERIC is present, or a value cannot be read as float.
  Status (*draco_decode)(std::span<const std::uint8_t> bitstream, DracoMeshData& out) = nullptr;
  /// Reads the frame header of `frame`. Never fails: an unreadable header gives valid = false.
  ZstdFrameInfo (*zstd_frame_info)(std::span<const std::uint8_t> frame) = nullptr;
  /// Decompresses the single zstd frame `frame` into `out` (sized to its content). Sets
  /// `written` to the bytes produced. Errors: kParseError whose message is the decoder's reason.
  Status (*zstd_decompress)(std::span<const std::uint8_t> frame, std::span<std::uint8_t> out,
                            std::size_t& written) = nullptr;
};

/// The hooks in use (the defaults unless replaced).
const CodecHooks& codec_hooks();
/// The library-backed defaults.
CodecHooks default_codec_hooks();
/// Replaces the hooks process-wide; a null member selects the default one. Call it before any
/// decoder decodes, never concurrently with decoding on another thread.
void set_codec_hooks(const CodecHooks& hooks);

}  // namespace t3dv
