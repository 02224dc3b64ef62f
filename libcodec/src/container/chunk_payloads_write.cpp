// Encoders of the payloads the container layer defines: TEXR and the KFRM submesh table (the
// parsers are in chunk_payloads.cpp). Writer side: part of t3dv::codec only.
#include "bytes.h"
#include "t3dv/container.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {

using namespace byte_codec;
using namespace container_detail;
namespace f = format;

std::vector<std::uint8_t> encode_texture_chunk(const TextureChunk& texture) {
  std::vector<std::uint8_t> out;
  out.reserve(f::kTexturePrefixBytes + texture.image.size());
  ByteWriter w(out);
  w.u32(texture.format);
  w.u32(texture.width);
  w.u32(texture.height);
  w.u32(0);
  w.bytes(texture.image);
  return out;
}

std::vector<std::uint8_t> encode_keyframe_chunk(const KeyframeChunk& keyframe) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  const auto n = std::uint32_t(keyframe.submeshes.size());
  w.u32(n);
  w.u32(keyframe.vertex_count);
  w.u32(keyframe.triangle_count);
  w.u32(0);
  std::uint64_t off = f::kKeyframePrefixBytes + std::uint64_t(n) * f::kSubmeshEntryBytes;
  for (const SubmeshEntry& s : keyframe.submeshes) {
    w.u32(s.texture);
    w.u32(s.vertex_count);
    w.u32(s.triangle_count);
    w.u32(0);
    for (float c : s.diffuse) w.f32(c);
    w.u32(0);
    w.u64(off);
    w.u64(s.draco.size());
    off += s.draco.size();
  }
  for (const SubmeshEntry& s : keyframe.submeshes) w.bytes(s.draco);
  return out;
}

}  // namespace t3dv
