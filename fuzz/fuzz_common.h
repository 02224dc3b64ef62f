// Shared by the fuzz targets: the chunk-parser targets accept either a raw payload or a whole
// .t3dv file (so the test files seed them), whose chunks of the target's type are parsed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <span>

#include "t3dv/container.h"

namespace t3dv::fuzz {

/// Small limits: the fuzzer explores the checks, not the allocator.
inline DecoderLimits fuzz_limits() {
  DecoderLimits l;
  l.max_frames = 4096;
  l.max_chunk_bytes = 1u << 20;
  l.max_chunk_count = 1024;
  return l;
}

inline bool is_t3dv(std::span<const std::uint8_t> b) {
  return b.size() >= format::kSignature.size() &&
         std::equal(format::kSignature.begin(), format::kSignature.end(), b.begin());
}

/// Calls parse(payload, reader-or-null) for the raw input, or for every chunk of `type` of the
/// input when it is a .t3dv file that opens.
inline void for_each_payload(
    std::span<const std::uint8_t> input, std::uint32_t type,
    const std::function<void(std::span<const std::uint8_t>, const ContainerReader*)>& parse) {
  if (!is_t3dv(input)) {
    parse(input, nullptr);
    return;
  }
  auto r = ContainerReader::open(input, fuzz_limits());
  if (!r.ok()) return;
  for (std::uint32_t i = 0; i < r->chunks().size(); ++i) {
    if (r->chunks()[i].type != type) continue;
    auto p = r->read_chunk(i);
    if (p.ok()) parse(*p, &*r);
  }
}

}  // namespace t3dv::fuzz
