// Fuzzes the codec's payload parsers on raw bytes: the first byte picks SKIN, XFRM or RESD and
// the next two a count (vertices or bones; RESD: also the midpoint bound); accepted results must
// re-encode to a valid payload that parses to the same values.
#include "fuzz_common.h"
#include "t3dv/internal/codec_payloads.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  if (size < 3) return 0;
  const std::uint32_t count = std::uint32_t(data[1]) | std::uint32_t(data[2]) << 8;
  const std::span<const std::uint8_t> p(data + 3, size - 3);
  switch (data[0] % 3) {
    case 0: {
      auto s = parse_skin_chunk(p, count, fuzz::fuzz_limits());
      if (s.ok() && !validate_skin_binding(*s, count).ok()) __builtin_trap();
      break;
    }
    case 1: {
      auto r = parse_transform_record(p, count);
      if (r.ok() && r->kind == format::kTransformStored) {
        auto again = encode_transform_record(*r);
        if (!again.ok()) __builtin_trap();
        auto back = parse_transform_record(*again, count);
        if (!back.ok() || back->rotations != r->rotations || back->translations != r->translations)
          __builtin_trap();
      }
      break;
    }
    default: {
      // Odd selectors allow subdivided records (as the decoder does) with up to 3·count
      // midpoints, as for a keyframe of `count` triangles.
      const std::uint64_t max_midpoints = (data[0] / 3) % 2 ? 3ull * count : 0;
      auto r = parse_residual_record(p, count, max_midpoints);
      if (r.ok()) {
        auto again = encode_residual_record(*r);
        if (!again.ok()) __builtin_trap();
        auto back = parse_residual_record(*again, count, max_midpoints);
        if (!back.ok() || back->values != r->values || back->subdivision != r->subdivision ||
            back->midpoints != r->midpoints)
          __builtin_trap();
      }
      break;
    }
  }
  return 0;
}
