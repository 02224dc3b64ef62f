// The web build's codec hooks and the flat helpers web/t3dv.js calls.
//
// Compiled by emscripten in place of libcodec/src/codec/codec_hooks_library.cpp (which links the
// Draco and zstd libraries, absent from Debian's emscripten): this file defines the build's
// default_codec_hooks() (the registry, codec_hooks.cpp, is shared), with hooks that call
// JavaScript:
// - Draco: the draco3d npm package's WASM decoder (Module.t3dvDraco, set by web/t3dv.js);
// - zstd: the frame header and block walk are parsed here, in C++, exactly as libzstd's
//   ZSTD_getFrameContentSize and ZSTD_findFrameCompressedSize do (RFC 8878; libzstd 1.5's
//   rules, 64-bit window limit), the frame is decompressed by zstddec (Module.t3dvZstd: the zstd
//   library's decoder compiled to WebAssembly) into at most the caller's capacity, and the
//   frame's content checksum, when present, is verified here with XXH64 as libzstd does.
// Everything the spec says about the results stays in the library code that calls the hooks.
#include <emscripten/emscripten.h>
#include <xxhash.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "t3dv/codec_hooks.h"
#include "t3dv/t3dv.h"

// --- JavaScript side (web/src/t3dv_hooks.lib.js, linked with --js-library) ---------------------
extern "C" {
// Each returns a negative number on failure and leaves a message in Module.t3dvLastError.

// Decodes `size` bytes at `ptr` with draco3d; keeps the result in Module.t3dvDracoOut and
// returns its point count. Counts are written to out[0..4): points, faces, has_uvs, status
// (0 ok, 1 decode failed, 2 unexpected attribute, 3 position or material missing).
int t3dvw_js_draco_decode(const std::uint8_t* ptr, int size, std::uint32_t* out);

// Copies the arrays of the last t3dvw_js_draco_decode into the C++ buffers and drops them.
void t3dvw_js_draco_take(float* positions, float* uvs, std::uint16_t* materials,
                         std::uint32_t* faces);

// Decompresses the zstd frame at `src` into `dst` (capacity `cap`) with zstddec; returns the
// bytes produced, or -1 (Module.t3dvLastError says why), -2 when the output exceeds `cap`.
double t3dvw_js_zstd_decompress(const std::uint8_t* src, int size, std::uint8_t* dst, int cap);

int t3dvw_js_last_error_length();

void t3dvw_js_last_error_copy(char* dst, int cap);

}  // extern "C"

namespace t3dv {
namespace {

std::string js_last_error() {
  const int n = t3dvw_js_last_error_length();
  std::string s(std::size_t(n) + 1, '\0');
  t3dvw_js_last_error_copy(s.data(), n + 1);
  s.resize(std::size_t(n));
  return s;
}

Status draco_decode_js(std::span<const std::uint8_t> bytes, DracoMeshData& out) {
  std::uint32_t counts[4] = {0, 0, 0, 0};
  const int r = t3dvw_js_draco_decode(bytes.data(), int(bytes.size()), counts);
  if (r < 0) {
    switch (counts[3]) {
      case 2:
        return corrupt("keyframe bitstream: " + js_last_error());
      case 3:
        return corrupt("keyframe bitstream: position or material attribute missing");
      default:
        return corrupt("keyframe bitstream: " + js_last_error());
    }
  }
  const std::uint32_t np = counts[0];
  const std::uint32_t nf = counts[1];
  out.point_count = np;
  out.positions.resize(std::size_t(np) * 3);
  out.uvs.resize(counts[2] ? std::size_t(np) * 2 : 0);
  out.materials.resize(np);
  out.faces.resize(std::size_t(nf) * 3);
  t3dvw_js_draco_take(out.positions.data(), out.uvs.data(), out.materials.data(), out.faces.data());
  return {};
}

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

constexpr std::uint32_t kZstdMagic = 0xFD2FB528u;
constexpr std::uint32_t kSkippableMask = 0xFFFFFFF0u;
constexpr std::uint32_t kSkippableStart = 0x184D2A50u;
// ZSTD_WINDOWLOG_MAX of a 64-bit libzstd (the native decoder's).
constexpr unsigned kWindowLogMax = 31;

struct FrameHeader {
  bool ok = false;  // false: ZSTD_getFrameHeader failed or wanted more input
  bool skippable = false;
  bool size_declared = false;
  std::uint64_t content = 0;
  std::size_t header_bytes = 0;
  bool checksum = false;
};

// ZSTD_getFrameHeader (zstd1 format): 0 = parsed, anything else is not a usable header.
FrameHeader frame_header(std::span<const std::uint8_t> s) {
  FrameHeader h;
  const std::uint8_t* p = s.data();
  const std::size_t n = s.size();
  if (n < 5) return h;  // an error or "need more": either way no content size
  if (le32(p) != kZstdMagic) {
    if ((le32(p) & kSkippableMask) == kSkippableStart) {
      if (n < 8) return h;
      h.ok = true;
      h.skippable = true;
      h.size_declared = true;
      h.content = 0;  // ZSTD_getFrameContentSize gives 0 for a skippable frame
      h.header_bytes = 8;
      return h;
    }
    return h;
  }
  const std::uint8_t fhd = p[4];
  const unsigned dict_id = fhd & 3;
  const bool single_segment = (fhd >> 5) & 1;
  const unsigned fcs_id = fhd >> 6;
  static constexpr std::size_t kDidBytes[4] = {0, 1, 2, 4};
  static constexpr std::size_t kFcsBytes[4] = {0, 2, 4, 8};
  const std::size_t header = 5 + (single_segment ? 0 : 1) + kDidBytes[dict_id] + kFcsBytes[fcs_id] +
                             (single_segment && fcs_id == 0 ? 1 : 0);
  if (n < header) return h;
  if (fhd & 0x08) return h;  // reserved bit: frameParameter_unsupported
  std::size_t pos = 5;
  if (!single_segment) {
    const unsigned window_log = (p[pos++] >> 3) + 10;
    if (window_log > kWindowLogMax) return h;  // frameParameter_windowTooLarge
  }
  pos += kDidBytes[dict_id];
  switch (fcs_id) {
    case 0:
      if (single_segment) {
        h.size_declared = true;
        h.content = p[pos];
      }
      break;
    case 1:
      h.size_declared = true;
      h.content = (std::uint64_t(p[pos]) | std::uint64_t(p[pos + 1]) << 8) + 256;
      break;
    case 2:
      h.size_declared = true;
      h.content = le32(p + pos);
      break;
    case 3:
      h.size_declared = true;
      h.content = std::uint64_t(le32(p + pos)) | std::uint64_t(le32(p + pos + 4)) << 32;
      break;
  }
  h.ok = true;
  h.header_bytes = header;
  h.checksum = (fhd >> 2) & 1;
  return h;
}

// ZSTD_findFrameCompressedSize: 0 when it is an error.
std::uint64_t frame_compressed_bytes(std::span<const std::uint8_t> s) {
  const std::uint8_t* p = s.data();
  const std::size_t n = s.size();
  if (n >= 8 && (le32(p) & kSkippableMask) == kSkippableStart) {
    const std::uint32_t size = le32(p + 4);
    if (std::uint32_t(size + 8) < size) return 0;
    const std::uint64_t total = std::uint64_t(size) + 8;
    return total > n ? 0 : total;
  }
  const FrameHeader h = frame_header(s);
  if (!h.ok || h.skippable) return 0;
  std::size_t pos = h.header_bytes;
  for (;;) {
    if (n - pos < 3) return 0;
    const std::uint32_t bh =
        std::uint32_t(p[pos]) | std::uint32_t(p[pos + 1]) << 8 | std::uint32_t(p[pos + 2]) << 16;
    const bool last = bh & 1;
    const unsigned type = (bh >> 1) & 3;
    std::size_t size = bh >> 3;
    if (type == 1) size = 1;  // RLE: one byte
    if (type == 3) return 0;  // reserved: corruption_detected
    if (3 + size > n - pos) return 0;
    pos += 3 + size;
    if (last) break;
  }
  if (h.checksum) {
    if (n - pos < 4) return 0;
    pos += 4;
  }
  return pos;
}

ZstdFrameInfo zstd_frame_info_web(std::span<const std::uint8_t> frame) {
  ZstdFrameInfo info;
  const FrameHeader h = frame_header(frame);
  if (!h.ok) return info;
  info.valid = true;
  info.size_declared = h.size_declared;
  info.content_bytes = h.size_declared ? h.content : 0;
  info.frame_bytes = frame_compressed_bytes(frame);
  return info;
}

Status zstd_decompress_web(std::span<const std::uint8_t> frame, std::span<std::uint8_t> out,
                           std::size_t& written) {
  written = 0;
  const FrameHeader h = frame_header(frame);
  if (!h.ok) return parse_error("Unknown frame descriptor");
  if (h.skippable) return {};
  const std::uint64_t total = frame_compressed_bytes(frame);
  if (total == 0) return parse_error("Src size is incorrect");
  const double n = t3dvw_js_zstd_decompress(frame.data(), int(total), out.data(), int(out.size()));
  if (n == -2) return parse_error("Destination buffer is too small");
  if (n < 0) return parse_error("Data corruption detected (zstddec: " + js_last_error() + ")");
  const std::size_t produced = std::size_t(n);
  if (h.size_declared && produced != h.content) return parse_error("Data corruption detected");
  if (h.checksum) {
    const std::uint32_t stored = le32(frame.data() + total - 4);
    const std::uint32_t computed = std::uint32_t(XXH64(out.data(), produced, 0));
    if (stored != computed) return parse_error("Restored data doesn't match checksum");
  }
  written = produced;
  return {};
}

}  // namespace

CodecHooks default_codec_hooks() {
  CodecHooks h;
  h.draco_decode = draco_decode_js;
  h.zstd_frame_info = zstd_frame_info_web;
  h.zstd_decompress = zstd_decompress_web;
  return h;
}

}  // namespace t3dv

// --- flat helpers for web/t3dv.js (numbers and pointers only, no struct layouts in JS) -------
extern "C" {

// A handle with the default settings and `cache_mib` MiB of keyframe cache (0: the default).
EMSCRIPTEN_KEEPALIVE t3dv_decoder* t3dvw_create(std::uint32_t cache_mib) {
  t3dv_settings s;
  t3dv_default_settings(&s);
  if (cache_mib) s.keyframe_cache_bytes = std::uint64_t(cache_mib) << 20;
  t3dv_decoder* d = nullptr;
  return t3dv_decoder_create(&s, &d) == T3DV_OK ? d : nullptr;
}

// out (doubles): version major, minor, profile, frames, fps_num, fps_den, fps, keyframes,
// textures, has_dictionary, has_skims, file bytes.
EMSCRIPTEN_KEEPALIVE int t3dvw_file_info(t3dv_decoder* d, double* out) {
  t3dv_file_info fi;
  std::memset(&fi, 0, sizeof fi);
  fi.struct_size = sizeof fi;
  const t3dv_status s = t3dv_get_file_info(d, &fi);
  if (s != T3DV_OK) return s;
  const double v[] = {double(fi.version_major),
                      double(fi.version_minor),
                      double(fi.profile),
                      double(fi.frame_count),
                      double(fi.fps_num),
                      double(fi.fps_den),
                      fi.fps,
                      double(fi.keyframe_count),
                      double(fi.texture_count),
                      double(fi.has_dictionary),
                      double(fi.has_skims),
                      double(fi.file_bytes)};
  std::memcpy(out, v, sizeof v);
  return T3DV_OK;
}

// Decodes `frame`; out (uint32): frame, keyframe, vertices, triangles, submeshes, has_uvs,
// has_normals, interpolated, residual, subdivided, then the view's pointers: positions,
// normals, uvs, indices, submeshes (t3dv_submesh: 3 uint32 + 3 float each).
EMSCRIPTEN_KEEPALIVE int t3dvw_decode(t3dv_decoder* d, std::uint32_t frame, std::uint32_t flags,
                                      std::uint32_t* out) {
  t3dv_frame_info fi;
  std::memset(&fi, 0, sizeof fi);
  fi.struct_size = sizeof fi;
  t3dv_status s = t3dv_decode_frame(d, frame, flags, &fi);
  if (s != T3DV_OK) return s;
  t3dv_frame_view v;
  std::memset(&v, 0, sizeof v);
  v.struct_size = sizeof v;
  s = t3dv_get_frame_view(d, &v);
  if (s != T3DV_OK) return s;
  const std::uint32_t o[] = {fi.frame,
                             fi.keyframe,
                             fi.vertex_count,
                             fi.triangle_count,
                             fi.submesh_count,
                             fi.has_uvs,
                             fi.has_normals,
                             fi.interpolated,
                             fi.residual,
                             fi.subdivided,
                             std::uint32_t(reinterpret_cast<std::uintptr_t>(v.positions)),
                             std::uint32_t(reinterpret_cast<std::uintptr_t>(v.normals)),
                             std::uint32_t(reinterpret_cast<std::uintptr_t>(v.uvs)),
                             std::uint32_t(reinterpret_cast<std::uintptr_t>(v.indices)),
                             std::uint32_t(reinterpret_cast<std::uintptr_t>(v.submeshes))};
  std::memcpy(out, o, sizeof o);
  return T3DV_OK;
}

// Texture `t`; out (uint32): format, width, height, data pointer, size.
EMSCRIPTEN_KEEPALIVE int t3dvw_texture(t3dv_decoder* d, std::uint32_t t, std::uint32_t* out) {
  t3dv_texture tex;
  std::memset(&tex, 0, sizeof tex);
  tex.struct_size = sizeof tex;
  const t3dv_status s = t3dv_get_texture(d, t, &tex);
  if (s != T3DV_OK) return s;
  out[0] = tex.format;
  out[1] = tex.width;
  out[2] = tex.height;
  out[3] = std::uint32_t(reinterpret_cast<std::uintptr_t>(tex.data));
  out[4] = std::uint32_t(tex.size);
  return T3DV_OK;
}

// out (uint32): frames, classes, labels.
EMSCRIPTEN_KEEPALIVE int t3dvw_dictionary_info(t3dv_decoder* d, std::uint32_t* out) {
  t3dv_dictionary_info di;
  std::memset(&di, 0, sizeof di);
  di.struct_size = sizeof di;
  const t3dv_status s = t3dv_get_dictionary_info(d, &di);
  if (s != T3DV_OK) return s;
  out[0] = di.frame_count;
  out[1] = di.class_count;
  out[2] = di.label_count;
  return T3DV_OK;
}

// out (uint32): pointer, count.
EMSCRIPTEN_KEEPALIVE int t3dvw_skim_levels(t3dv_decoder* d, std::uint32_t* out) {
  const std::uint32_t* levels = nullptr;
  std::size_t n = 0;
  const t3dv_status s = t3dv_get_skim_levels(d, &levels, &n);
  if (s != T3DV_OK) return s;
  out[0] = std::uint32_t(reinterpret_cast<std::uintptr_t>(levels));
  out[1] = std::uint32_t(n);
  return T3DV_OK;
}

// out (uint32): timeline pointer, count, stored pointer, count.
EMSCRIPTEN_KEEPALIVE int t3dvw_skim_timeline(t3dv_decoder* d, std::uint32_t level,
                                             std::uint32_t* out) {
  const std::uint32_t *timeline = nullptr, *stored = nullptr;
  std::size_t nt = 0, ns = 0;
  const t3dv_status s = t3dv_get_skim_timeline(d, level, &timeline, &nt, &stored, &ns);
  if (s != T3DV_OK) return s;
  out[0] = std::uint32_t(reinterpret_cast<std::uintptr_t>(timeline));
  out[1] = std::uint32_t(nt);
  out[2] = std::uint32_t(reinterpret_cast<std::uintptr_t>(stored));
  out[3] = std::uint32_t(ns);
  return T3DV_OK;
}

// The bytes a push stream has received (a double: JavaScript has no 64-bit return here).
EMSCRIPTEN_KEEPALIVE double t3dvw_stream_bytes(const t3dv_decoder* d) {
  return double(t3dv_stream_bytes(d));
}

}  // extern "C"
