// Fuzzes the TEXR payload parser; a parsed texture must lie inside its payload and within limits.
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  const DecoderLimits limits = fuzz::fuzz_limits();
  fuzz::for_each_payload(
      {data, size}, format::kChunkTexture,
      [&](std::span<const std::uint8_t> p, const ContainerReader*) {
        auto t = parse_texture_chunk(p, limits);
        if (!t.ok()) return;
        if (t->image.data() < p.data() || t->image.data() + t->image.size() > p.data() + p.size() ||
            t->width > limits.max_texture_width || t->width == 0) {
          __builtin_trap();
        }
        // Round trip: re-encoding gives the same payload.
        if (encode_texture_chunk(*t) != std::vector<std::uint8_t>(p.begin(), p.end())) {
          __builtin_trap();
        }
      });
  return 0;
}
