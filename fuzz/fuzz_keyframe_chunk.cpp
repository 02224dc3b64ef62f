// Fuzzes the KFRM submesh-table parser (draft layout): every accepted table references textures
// in range and Draco ranges inside the payload, and re-encodes to the same bytes.
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  const DecoderLimits limits = fuzz::fuzz_limits();
  fuzz::for_each_payload(
      {data, size}, format::kChunkKeyframe,
      [&](std::span<const std::uint8_t> p, const ContainerReader* r) {
        // Raw inputs: the first byte chooses the texture count the references are checked against.
        const std::uint32_t textures = r ? r->texture_count() : (p.empty() ? 0u : p[0] % 4u);
        auto k = parse_keyframe_chunk(p, textures, limits);
        if (!k.ok()) return;
        std::uint64_t vertices = 0;
        for (const SubmeshEntry& s : k->submeshes) {
          if (s.texture != format::kNone && s.texture >= textures) __builtin_trap();
          if (s.draco.data() < p.data() || s.draco.data() + s.draco.size() > p.data() + p.size()) {
            __builtin_trap();
          }
          vertices += s.vertex_count;
        }
        if (vertices != k->vertex_count || vertices > limits.max_vertices_per_keyframe) {
          __builtin_trap();
        }
        if (encode_keyframe_chunk(*k) != std::vector<std::uint8_t>(p.begin(), p.end())) {
          __builtin_trap();
        }
      });
  return 0;
}
