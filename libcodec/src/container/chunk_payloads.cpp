// Parsers of the payloads this layer defines: TEXR (normative), the KFRM submesh table and the
// dict prefix. Each parser checks every field before use. The encoders are in
// chunk_payloads_write.cpp.
#include <algorithm>

#include "bytes.h"
#include "t3dv/container.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {

using namespace byte_codec;
using namespace container_detail;
namespace f = format;

namespace {

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::uint8_t kJpegSignature[3] = {0xFF, 0xD8, 0xFF};

std::string at(std::uint64_t offset, const std::string& what) {
  return "payload byte " + std::to_string(offset) + ": " + what;
}

}  // namespace

Result<TextureChunk> parse_texture_chunk(std::span<const std::uint8_t> payload,
                                         const DecoderLimits& limits, f::Reserved rule) {
  if (payload.size() < f::kTexturePrefixBytes) {
    return parse_error(at(0, "texture payload of " + std::to_string(payload.size()) +
                                 " bytes, shorter than its " +
                                 std::to_string(f::kTexturePrefixBytes) + "-byte prefix"));
  }
  ByteReader r(payload);
  TextureChunk t;
  t.format = r.u32();
  t.width = r.u32();
  t.height = r.u32();
  const std::uint32_t reserved = r.u32();
  if (reserved != 0 && rule == f::Reserved::kReject)
    return parse_error(at(12, "reserved field not zero"));
  t.image = payload.subspan(f::kTexturePrefixBytes);
  if (t.format == f::kTextureFormatPng) {
    if (t.image.size() < sizeof kPngSignature ||
        !std::equal(std::begin(kPngSignature), std::end(kPngSignature), t.image.begin())) {
      return parse_error(at(16, "texture tagged PNG does not start with the PNG signature"));
    }
  } else if (t.format == f::kTextureFormatJpeg) {
    if (t.image.size() < sizeof kJpegSignature ||
        !std::equal(std::begin(kJpegSignature), std::end(kJpegSignature), t.image.begin())) {
      return parse_error(at(16, "texture tagged JPEG does not start with a JPEG SOI marker"));
    }
  } else {
    return unsupported(at(0, "unknown texture format " + std::to_string(t.format)));
  }
  if (t.width == 0 || t.height == 0) {
    return parse_error(at(
        4, "texture of " + std::to_string(t.width) + "x" + std::to_string(t.height) + " pixels"));
  }
  if (t.width > limits.max_texture_width || t.height > limits.max_texture_height) {
    return limit_exceeded(at(4, "texture of " + std::to_string(t.width) + "x" +
                                    std::to_string(t.height) + " pixels, more than the limit of " +
                                    std::to_string(limits.max_texture_width) + "x" +
                                    std::to_string(limits.max_texture_height)));
  }
  return t;
}

Result<KeyframeChunk> parse_keyframe_chunk(std::span<const std::uint8_t> payload,
                                           std::uint32_t texture_count, const DecoderLimits& limits,
                                           f::Reserved rule) {
  if (payload.size() < f::kKeyframePrefixBytes) {
    return parse_error(at(0, "keyframe payload of " + std::to_string(payload.size()) +
                                 " bytes, shorter than its prefix"));
  }
  ByteReader r(payload);
  const std::uint32_t submesh_count = r.u32();
  KeyframeChunk k;
  k.vertex_count = r.u32();
  k.triangle_count = r.u32();
  const bool reject = rule == f::Reserved::kReject;
  if (r.u32() != 0 && reject) return parse_error(at(12, "reserved field not zero"));
  if (submesh_count == 0) return parse_error(at(0, "a keyframe without submeshes"));
  if (submesh_count > limits.max_submeshes) {
    return limit_exceeded(at(0, std::to_string(submesh_count) +
                                    " submeshes, more than the limit of " +
                                    std::to_string(limits.max_submeshes)));
  }
  if (k.vertex_count > limits.max_vertices_per_keyframe) {
    return limit_exceeded(at(4, std::to_string(k.vertex_count) +
                                    " vertices, more than the limit of " +
                                    std::to_string(limits.max_vertices_per_keyframe)));
  }
  // The table must fit before anything is allocated for it.
  const std::uint64_t table_end =
      f::kKeyframePrefixBytes + std::uint64_t(submesh_count) * f::kSubmeshEntryBytes;
  if (table_end > payload.size()) {
    return parse_error(at(0, std::to_string(submesh_count) + " submesh entries need " +
                                 std::to_string(table_end) + " bytes, the payload has " +
                                 std::to_string(payload.size())));
  }
  k.submeshes.resize(submesh_count);
  std::uint64_t vertex_sum = 0, triangle_sum = 0;
  std::uint64_t next_free = table_end;  // bitstreams follow the table, in order, contiguous
  for (std::uint32_t i = 0; i < submesh_count; ++i) {
    const std::uint64_t e = f::kKeyframePrefixBytes + std::uint64_t(i) * f::kSubmeshEntryBytes;
    const std::string sub = "submesh " + std::to_string(i);
    SubmeshEntry& s = k.submeshes[i];
    s.texture = r.u32();
    s.vertex_count = r.u32();
    s.triangle_count = r.u32();
    if (r.u32() != 0 && reject) return parse_error(at(e + 12, sub + ": reserved field not zero"));
    for (float& c : s.diffuse) c = r.f32();
    if (r.u32() != 0 && reject) return parse_error(at(e + 28, sub + ": reserved field not zero"));
    const std::uint64_t off = r.u64();
    const std::uint64_t bytes = r.u64();
    if (s.texture != f::kNone && s.texture >= texture_count) {
      return corrupt(at(e, sub + ": texture reference " + std::to_string(s.texture) +
                               " out of range (the file has " + std::to_string(texture_count) +
                               " textures)"));
    }
    for (float c : s.diffuse) {
      if (!(c >= 0.0f && c <= 1.0f)) {
        return parse_error(at(e + 16, sub + ": diffuse colour outside [0, 1]"));
      }
    }
    if (s.triangle_count == 0 || s.vertex_count < 3) {
      return parse_error(at(e + 4, sub + ": " + std::to_string(s.vertex_count) + " vertices and " +
                                       std::to_string(s.triangle_count) + " triangles"));
    }
    if (off != next_free || bytes == 0 || !range_inside(off, bytes, payload.size())) {
      return parse_error(at(e + 32, sub + ": Draco bitstream of " + std::to_string(bytes) +
                                        " bytes at " + std::to_string(off) +
                                        " is empty, lies outside the payload, or does not start "
                                        "where the table or the previous bitstream ends (" +
                                        std::to_string(next_free) +
                                        "): it overlaps or leaves a gap"));
    }
    next_free = off + bytes;
    s.draco = payload.subspan(std::size_t(off), std::size_t(bytes));
    vertex_sum += s.vertex_count;
    triangle_sum += s.triangle_count;
  }
  if (vertex_sum != k.vertex_count || triangle_sum != k.triangle_count) {
    return parse_error(
        at(4, "submesh counts sum to " + std::to_string(vertex_sum) + " vertices and " +
                  std::to_string(triangle_sum) + " triangles, the keyframe declares " +
                  std::to_string(k.vertex_count) + " and " + std::to_string(k.triangle_count)));
  }
  if (next_free != payload.size()) {
    return parse_error(at(next_free, "trailing bytes after the last Draco bitstream"));
  }
  return k;
}

Result<DictionarySummary> parse_dictionary_summary(std::span<const std::uint8_t> payload) {
  if (payload.size() < f::kDictionaryPrefixBytes) {
    return parse_error(at(0, "dictionary payload of " + std::to_string(payload.size()) +
                                 " bytes, shorter than its prefix"));
  }
  ByteReader r(payload);
  DictionarySummary d;
  d.class_count = r.u32();
  if (r.u32() != 0) return parse_error(at(4, "reserved field not zero"));
  return d;
}

}  // namespace t3dv
