// The default codec hooks: the Draco and zstd libraries (t3dv/codec_hooks.h). A build without
// those libraries (the WebAssembly decoder, web/src/t3dv_web.cpp) compiles its own
// default_codec_hooks() instead of this file; the registry is codec_hooks.cpp.
#include "t3dv/codec_hooks.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#include <zstd.h>

#include <memory>
#include <string>

namespace t3dv {
namespace {

Status draco_decode_library(std::span<const std::uint8_t> bytes, DracoMeshData& out) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return corrupt(std::string("keyframe bitstream: Draco decode failed: ") +
                   decoded.status().error_msg());
  }
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  const draco::PointAttribute* pos = nullptr;
  const draco::PointAttribute* uv = nullptr;
  const draco::PointAttribute* mat = nullptr;
  for (int i = 0; i < dm->num_attributes(); ++i) {
    const draco::PointAttribute* a = dm->attribute(i);
    const auto type = a->attribute_type();
    if (type == draco::GeometryAttribute::POSITION && !pos && a->num_components() == 3) {
      pos = a;
    } else if (type == draco::GeometryAttribute::TEX_COORD && !uv && a->num_components() == 2) {
      uv = a;
    } else if (type == draco::GeometryAttribute::GENERIC && !mat && a->num_components() == 1 &&
               a->data_type() == draco::DT_UINT16) {
      mat = a;
    } else {
      return corrupt("keyframe bitstream: unexpected Draco attribute " + std::to_string(i));
    }
  }
  if (!pos || !mat) return corrupt("keyframe bitstream: position or material attribute missing");
  const std::uint32_t np = dm->num_points();
  const std::uint32_t nf = dm->num_faces();
  out.point_count = np;
  out.positions.resize(std::size_t(np) * 3);
  out.uvs.resize(uv ? std::size_t(np) * 2 : 0);
  out.materials.resize(np);
  for (std::uint32_t p = 0; p < np; ++p) {
    const draco::PointIndex pi(p);
    if (!pos->ConvertValue<float, 3>(pos->mapped_index(pi), &out.positions[3 * std::size_t(p)]))
      return corrupt("keyframe bitstream: unreadable position of point " + std::to_string(p));
    if (uv && !uv->ConvertValue<float, 2>(uv->mapped_index(pi), &out.uvs[2 * std::size_t(p)]))
      return corrupt("keyframe bitstream: unreadable uv of point " + std::to_string(p));
    std::uint16_t m = 0;
    mat->GetMappedValue(pi, &m);
    out.materials[p] = m;
  }
  out.faces.resize(std::size_t(nf) * 3);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const auto& face = dm->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) out.faces[3 * std::size_t(f) + k] = face[k].value();
  }
  return {};
}

ZstdFrameInfo zstd_frame_info_library(std::span<const std::uint8_t> frame) {
  ZstdFrameInfo info;
  const unsigned long long declared = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) return info;
  info.valid = true;
  info.size_declared = declared != ZSTD_CONTENTSIZE_UNKNOWN;
  info.content_bytes = info.size_declared ? std::uint64_t(declared) : 0;
  const std::size_t n = ZSTD_findFrameCompressedSize(frame.data(), frame.size());
  info.frame_bytes = ZSTD_isError(n) ? 0 : std::uint64_t(n);
  return info;
}

Status zstd_decompress_library(std::span<const std::uint8_t> frame, std::span<std::uint8_t> out,
                               std::size_t& written) {
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), frame.data(), frame.size());
  if (ZSTD_isError(n)) {
    written = 0;
    return parse_error(ZSTD_getErrorName(n));
  }
  written = n;
  return {};
}

}  // namespace

CodecHooks default_codec_hooks() {
  CodecHooks h;
  h.draco_decode = draco_decode_library;
  h.zstd_frame_info = zstd_frame_info_library;
  h.zstd_decompress = zstd_decompress_library;
  return h;
}

}  // namespace t3dv
