// Every constant of the .t3dv container format: signature, versions, chunk types, flags, field
// sizes and the baseline profile. spec/t3dv-format.md is the normative description; the values
// here are the ones it names, and nothing else in the SDK spells a magic number of the format.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Header-only constants and constexpr helpers:
// usable from any thread.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace t3dv::format {

// --- versions ------------------------------------------------------------------------------
/// Format 1.0 (spec/t3dv-format.md). A reader rejects a file whose major version differs from
/// this one, the 0.x drafts included (same layout, but their files must be re-encoded).
inline constexpr std::uint16_t kVersionMajor = 1;
/// The newest minor version this SDK writes and fully understands. A file with a newer minor
/// version is accepted: fields and chunks it does not know are skipped by the rules of the spec.
inline constexpr std::uint16_t kVersionMinor = 0;
/// Format 2.0 (spec/t3dv-format-2.md): 1.0 plus derived keyframes (KDRV). This SDK reads
/// major 1 and major 2 files; it writes 2.0 only for a file that holds a KDRV chunk, so that 1.0
/// players keep reading everything else.
inline constexpr std::uint16_t kVersionMajorDerived = 2;

/// What a payload parser does with a non-zero reserved field: reject it in a file whose minor
/// version the reader implements, ignore it in a newer-minor file (which may define it).
enum class Reserved { kReject, kIgnore };
inline constexpr Reserved reserved_rule(std::uint16_t version_minor) {
  return version_minor > kVersionMinor ? Reserved::kIgnore : Reserved::kReject;
}

// --- preamble (bytes 0..15) ------------------------------------------------------------------
/// The 8 signature bytes: 0x89 (non-ASCII, catches 7-bit transfers), "T3DV", CR LF (catch
/// line-ending conversion), 0x1A (stops `type` on DOS).
inline constexpr std::array<std::uint8_t, 8> kSignature = {0x89, 'T',  '3',  'D',
                                                           'V',  0x0D, 0x0A, 0x1A};
/// Preamble: signature[8], version_major u16, version_minor u16, preamble_check u32 (the low
/// 32 bits of XXH3-64 over bytes 0..11).
inline constexpr std::uint64_t kPreambleBytes = 16;

// --- chunk framing ----------------------------------------------------------------------------
/// Chunk header: type u32 (FourCC), flags u32, payload_bytes u64, payload_xxh3 u64,
/// header_xxh3 u64 (XXH3-64 of the header's first 24 bytes).
inline constexpr std::uint64_t kChunkHeaderBytes = 32;
/// Every chunk header starts at a multiple of this; payloads are followed by zero bytes up to it.
inline constexpr std::uint64_t kAlignment = 8;

/// A chunk type: four ASCII bytes in file order, read as a little-endian u32.
constexpr std::uint32_t fourcc(const char (&s)[5]) {
  return std::uint32_t(std::uint8_t(s[0])) | std::uint32_t(std::uint8_t(s[1])) << 8 |
         std::uint32_t(std::uint8_t(s[2])) << 16 | std::uint32_t(std::uint8_t(s[3])) << 24;
}

/// Critical vs ancillary (as in PNG): a chunk whose first type byte is an uppercase ASCII letter
/// is critical (a reader that does not know it MUST reject the file); a lowercase first letter
/// marks an ancillary chunk (a reader that does not know it MUST skip it).
constexpr bool is_critical(std::uint32_t type) {
  const std::uint8_t c = std::uint8_t(type & 0xFF);
  return c >= 'A' && c <= 'Z';
}

/// A well-formed type: first byte an ASCII letter, the other three ASCII letters or digits.
constexpr bool is_valid_type(std::uint32_t type) {
  auto letter = [](std::uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  auto digit = [](std::uint8_t c) { return c >= '0' && c <= '9'; };
  for (int i = 0; i < 4; ++i) {
    const std::uint8_t c = std::uint8_t((type >> (8 * i)) & 0xFF);
    if (!(letter(c) || (i > 0 && digit(c)))) return false;
  }
  return true;
}

/// "HEAD", or "0x12345678" when the bytes are not printable.
std::string type_name(std::uint32_t type);

// Chunk types defined by version 1.0 (spec/t3dv-format.md §3.3).
inline constexpr std::uint32_t kChunkHeader = fourcc("HEAD");      ///< file header, first chunk
inline constexpr std::uint32_t kChunkKeyframe = fourcc("KFRM");    ///< keyframe mesh
inline constexpr std::uint32_t kChunkTexture = fourcc("TEXR");     ///< embedded texture image
inline constexpr std::uint32_t kChunkSkin = fourcc("SKIN");        ///< skin binding
inline constexpr std::uint32_t kChunkTransforms = fourcc("XFRM");  ///< node-transform stream
inline constexpr std::uint32_t kChunkResiduals = fourcc("RESD");   ///< residual stream
inline constexpr std::uint32_t kChunkDictionary =
    fourcc("dict");                                             ///< topology dictionary (ancillary)
inline constexpr std::uint32_t kChunkSkim = fourcc("skim");     ///< skim tables (ancillary)
inline constexpr std::uint32_t kChunkIndex = fourcc("INDX");    ///< chunk table + frame index
inline constexpr std::uint32_t kChunkTrailer = fourcc("TRLR");  ///< trailer, last chunk
/// Derived keyframe (format 2.0 files only; spec/t3dv-format-2.md).
inline constexpr std::uint32_t kChunkDerivedKeyframe = fourcc("KDRV");

/// Chunk flags: 1.0 defines none. A chunk with a flag bit this reader does not know is treated
/// as a chunk of unknown type (critical: error; ancillary: skipped).
inline constexpr std::uint32_t kKnownChunkFlags = 0;

// --- HEAD ---------------------------------------------------------------------------------------
/// HEAD payload of version 1.0: flags u32, profile u32, fps_num u32, fps_den u32,
/// frame_count u32, reserved[28] (zero). Newer minors may append fields.
inline constexpr std::uint64_t kHeadPayloadBytes = 48;
/// Upper bound of a HEAD payload a reader accepts (newer minors may grow it up to this).
inline constexpr std::uint64_t kHeadPayloadMaxBytes = 4096;
/// File flag: the INDX chunk immediately follows HEAD (the --faststart layout).
inline constexpr std::uint32_t kFileFlagFaststart = 1u << 0;
inline constexpr std::uint32_t kKnownFileFlags = kFileFlagFaststart;

// --- profiles ---------------------------------------------------------------------------------
inline constexpr std::uint32_t kProfileBaseline = 1;

/// The baseline profile: the limits every conforming decoder supports (spec "Profiles").
struct BaselineProfile {
  static constexpr std::uint32_t max_frames = 1u << 20;                 // 11.6 h at 25 fps
  static constexpr std::uint32_t max_vertices_per_keyframe = 1u << 20;  // after Draco's seam splits
  static constexpr std::uint32_t max_bones = 256;  // Reeb nodes bound per keyframe
  static constexpr std::uint64_t max_keyframe_cache_bytes = 256ull << 20;
  static constexpr std::uint32_t max_texture_width = 8192;
  static constexpr std::uint32_t max_texture_height = 8192;
  static constexpr std::uint64_t max_chunk_bytes = 256ull << 20;  // one payload
  static constexpr std::uint32_t max_chunk_count = 1u << 16;
  static constexpr std::uint32_t max_record_slots = 8;
  static constexpr std::uint32_t max_submeshes = 256;  // per keyframe
  /// Format 2.0: KDRV links from a derived keyframe back to its coded root.
  static constexpr std::uint32_t max_derivation_depth = 64;
};

// --- INDX ---------------------------------------------------------------------------------------
/// INDX payload: chunk_count u32, frame_count u32, record_slots u32, reserved u32, then
/// chunk_count chunk entries and frame_count frame entries.
inline constexpr std::uint64_t kIndexPrefixBytes = 16;
/// Chunk entry: type u32, flags u32, offset u64 (of the chunk header), payload_bytes u64.
inline constexpr std::uint64_t kChunkEntryBytes = 24;
/// Frame entry: keyframe u32, residual_intra u32, flags u32, reserved u32, then record_slots
/// record references.
inline constexpr std::uint64_t kFrameEntryPrefixBytes = 16;
/// Record reference: chunk u32 (index into the chunk table), bytes u32, offset u64 (within the
/// chunk's payload), xxh3 u64 (XXH3-64 of the record's bytes).
inline constexpr std::uint64_t kRecordRefBytes = 24;
/// "No value" for a u32 reference (keyframe, residual intra frame, record chunk).
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;
/// Record slots of 1.0; a newer minor may add slots after these (readers ignore them).
inline constexpr std::uint32_t kSlotTransforms = 0;  ///< the frame's record in an XFRM chunk
inline constexpr std::uint32_t kSlotResiduals = 1;   ///< the frame's record in a RESD chunk
inline constexpr std::uint32_t kRecordSlots = 2;
/// Frame flags (defined by the codec): 1.0 defines none.
inline constexpr std::uint32_t kKnownFrameFlags = 0;

// --- TRLR ---------------------------------------------------------------------------------------
/// TRLR payload: index_offset u64, chunk_count u64, file_bytes u64, file_xxh3 u64 (of every byte
/// before the trailer chunk header), end_marker[8]. The trailer chunk is always the last
/// kTrailerChunkBytes of the file.
inline constexpr std::uint64_t kTrailerPayloadBytes = 40;
inline constexpr std::uint64_t kTrailerChunkBytes = kChunkHeaderBytes + kTrailerPayloadBytes;
inline constexpr std::array<std::uint8_t, 8> kEndMarker = {'T', '3', 'D', 'V', 'E', 'N', 'D', 0x00};

// --- TEXR ---------------------------------------------------------------------------------------
/// TEXR payload: format u32, width u32, height u32, reserved u32, then the image file bytes.
inline constexpr std::uint64_t kTexturePrefixBytes = 16;
inline constexpr std::uint32_t kTextureFormatPng = 1;
inline constexpr std::uint32_t kTextureFormatJpeg = 2;

// --- KFRM ---------------------------------------------------------------------------------------
/// KFRM payload: submesh_count u32, vertex_count u32, triangle_count u32, reserved u32, then
/// submesh_count submesh entries, then the Draco bitstreams they reference.
inline constexpr std::uint64_t kKeyframePrefixBytes = 16;
/// Submesh entry: texture u32 (TEXR ordinal or kNone), vertex_count u32, triangle_count u32,
/// reserved u32, diffuse rgb 3 x f32, reserved u32, draco_offset u64, draco_bytes u64.
inline constexpr std::uint64_t kSubmeshEntryBytes = 48;

// --- SKIN -----------------------------------------------------------------------------------
/// SKIN payload: bone_count u32, vertex_count u32, weight_bits u32 (= 15), packed_bytes u32,
/// bone_count pivots (3 x f32), then a zstd frame of packed_bytes bytes that decompresses to
/// exactly 10 * vertex_count bytes: four planes of bone ids (u8, slot 0..3), then three planes
/// of the low bytes and three of the high bytes of slots 1..3's weights; slot 0's weight is
/// 2^15 minus their sum (which must not exceed 2^15).
inline constexpr std::uint64_t kSkinPrefixBytes = 16;
inline constexpr std::uint32_t kSkinPlanes = 10;  ///< 4 bone-id planes, slots 1-3 weight lo/hi
inline constexpr std::uint32_t kSkinWeightBits = 15;

// --- XFRM records -----------------------------------------------------------------------------
/// Transform record kinds (first byte of a record).
inline constexpr std::uint8_t kTransformStored = 0;        ///< the frame's own quantised transforms
inline constexpr std::uint8_t kTransformInterpolated = 1;  ///< slerp/lerp between two stored frames
/// Stored record: kind u8, reserved u8[3], bone_count u32, translation_step f32, packed_bytes
/// u32, then a zstd frame decompressing to exactly 18 * bone_count bytes (per bone: rotation as
/// a 48-bit LE field holding the 47-bit smallest-three code, then 3 x i32 translation units).
inline constexpr std::uint64_t kTransformStoredPrefixBytes = 16;
inline constexpr std::uint64_t kTransformBoneBytes = 18;
/// Interpolated record: kind u8, reserved u8[3], from_frame u32, to_frame u32, reserved u32.
inline constexpr std::uint64_t kTransformInterpolatedBytes = 16;

// --- RESD records -----------------------------------------------------------------------------
inline constexpr std::uint8_t kResidualIntra = 0;      ///< self-contained
inline constexpr std::uint8_t kResidualPredicted = 1;  ///< added to base_frame's decoded residual
/// Residual record: kind u8, reserved u8[3], vertex_count u32, step f32, base_frame u32
/// (kNone for intra), packed_bytes u32, reserved u32, then a zstd frame decompressing to exactly
/// 2 * vertex_count bytes: the low then the high bytes of each vertex's zigzag-coded i16 value.
inline constexpr std::uint64_t kResidualPrefixBytes = 24;
/// Byte 1 of a residual record: the subdivision level (0 or 1). A level-1
/// record is followed by the midpoint block: midpoint_count u32, midpoint_step f32,
/// midpoint_packed_bytes u32, reserved u32, then a zstd frame of exactly 2 * midpoint_count
/// bytes (planes as for the vertex values; never predicted from the base frame).
inline constexpr std::uint8_t kMaxSubdivisionLevel = 1;
inline constexpr std::uint64_t kResidualMidpointPrefixBytes = 16;
/// Largest |residual| in quantisation units after prediction (an i16).
inline constexpr std::int32_t kResidualMaxUnits = 32767;

// --- dict -------------------------------------------------------------------------------------
/// dict payload begins with: class_count u32, reserved u32; the rest is defined by the
/// dictionary specification.
inline constexpr std::uint64_t kDictionaryPrefixBytes = 8;

}  // namespace t3dv::format
