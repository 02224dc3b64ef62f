// Fuzzes a push stream (spec/t3dv-format.md §6.4) as a player drives it: the input arrives in
// pieces of a size taken from its first byte (at least 1/256 of the input); after each piece the
// first frames are asked whether they are ready and decoded when they are. A ready frame must never
// report kNeedMoreInput when decoded (readiness is exact), and need-more-input never turns into a
// different answer for the same bytes.
#include "fuzz_common.h"
#include "t3dv/decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  if (size < 1) return 0;
  ++data;
  --size;
  // At most 256 pieces: the checks after each piece make tiny pieces of a large file slow.
  const std::size_t piece = std::max(std::size_t(data[-1]) * 64 + 1, size / 256 + 1);
  DecoderOptions options;
  options.limits = fuzz::fuzz_limits();
  options.limits.max_vertices_per_keyframe = 1u << 16;
  options.cache_bytes = 8u << 20;
  Decoder dec = Decoder::open_stream(options);
  DecodedFrame frame;
  for (std::size_t at = 0; at <= size; at += piece) {
    const std::size_t n = std::min(piece, size - std::min(at, size));
    const Status pushed = n ? dec.push({data + at, n}) : dec.end_of_input();
    if (!pushed.ok()) {
      if (pushed.code() == StatusCode::kNeedMoreInput) __builtin_trap();  // failures are errors
      return 0;
    }
    if (!dec.opened()) continue;
    const std::uint32_t frames = std::min<std::uint32_t>(dec.frame_count(), 16);
    for (std::uint32_t i = 0; i < frames; ++i) {
      if (!dec.ready(FrameIndex(i)).ok()) continue;
      const Status s = dec.decode(FrameIndex(i), frame);
      if (s.code() == StatusCode::kNeedMoreInput) __builtin_trap();
      if (!s.ok()) continue;
      for (const Triangle& t : frame.triangles)
        for (std::uint32_t v : t)
          if (v >= frame.positions.size()) __builtin_trap();
    }
    if (n == 0) break;
  }
  (void)dec.end_of_input();
  return 0;
}
