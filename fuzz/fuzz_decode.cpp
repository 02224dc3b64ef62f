// Fuzzes what a player does with an untrusted file: Decoder::open, then decoding every frame
// (keyframe Draco pre-parse and decode, SKIN, XFRM stored/interpolated, RESD chains) and every
// texture. Every decoded frame must be internally consistent.
#include "fuzz_common.h"
#include "t3dv/decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  DecoderOptions options;
  options.limits = fuzz::fuzz_limits();
  options.limits.max_vertices_per_keyframe = 1u << 16;
  options.cache_bytes = 8u << 20;
  auto dec = Decoder::open(std::span<const std::uint8_t>(data, size), options);
  if (!dec.ok()) return 0;
  DecodedFrame frame;
  const std::uint32_t n = std::min<std::uint32_t>(dec->frame_count(), 64);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!dec->decode(FrameIndex(i), frame).ok()) continue;
    for (const Triangle& t : frame.triangles)
      for (std::uint32_t v : t)
        if (v >= frame.positions.size()) __builtin_trap();
    if (!frame.uvs.empty() && frame.uvs.size() != frame.positions.size()) __builtin_trap();
    if (frame.normals.size() != frame.positions.size()) __builtin_trap();
  }
  for (std::uint32_t t = 0; t < dec->texture_count(); ++t) (void)dec->texture(t);
  return 0;
}
