// Fuzzes ContainerReader::open on bytes in memory, then everything a player would touch: every
// frame's entry and records, every chunk, the keyframe and texture parsers, and verify().
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace t3dv;
  const std::span<const std::uint8_t> input(data, size);
  const DecoderLimits limits = fuzz::fuzz_limits();
  auto r = ContainerReader::open(input, limits);
  if (!r.ok()) return 0;
  for (std::uint32_t i = 0; i < r->header().frame_count; ++i) {
    const FrameEntry e = r->frame(FrameIndex(i));
    if (e.keyframe.value() >= r->keyframe_count()) __builtin_trap();  // open must have rejected it
    for (std::uint32_t s = 0; s < r->record_slots(); ++s) (void)r->read_record(FrameIndex(i), s);
  }
  for (std::uint32_t i = 0; i < r->chunks().size(); ++i) (void)r->read_chunk(i);
  for (std::uint32_t k = 0; k < r->keyframe_count(); ++k) {
    auto p = r->read_keyframe(KeyframeIndex(k));
    if (p.ok()) (void)parse_keyframe_chunk(*p, r->texture_count(), limits);
  }
  for (std::uint32_t t = 0; t < r->texture_count(); ++t) {
    auto p = r->read_texture(t);
    if (p.ok()) (void)parse_texture_chunk(*p, limits);
  }
  (void)r->verify();
  return 0;
}
