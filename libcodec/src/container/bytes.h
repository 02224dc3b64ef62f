// Overflow-checked arithmetic and range checks for the container code: every size, offset and
// count read from a file goes through these before it is used. The fields themselves are read
// and written with the library's byte codec (t3dv/internal/byte_codec.h).
#pragma once

#include <cstdint>
#include <optional>

#include "t3dv/internal/portability.h"

namespace t3dv::container_detail {

/// a + b, or nullopt on overflow.
inline std::optional<std::uint64_t> add(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (T3DV_ADD_OVERFLOW(a, b, &r)) return std::nullopt;
  return r;
}
/// a * b, or nullopt on overflow.
inline std::optional<std::uint64_t> mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (T3DV_MUL_OVERFLOW(a, b, &r)) return std::nullopt;
  return r;
}
/// Bytes of zero padding after a payload of n bytes (to the next multiple of 8).
inline std::uint64_t padding_after(std::uint64_t n) {
  return (8 - (n & 7)) & 7;
}

/// True when [offset, offset + bytes) lies inside [0, size).
inline bool range_inside(std::uint64_t offset, std::uint64_t bytes, std::uint64_t size) {
  return offset <= size && bytes <= size - offset;
}

/// Compares a stored checksum with the computed one. Fuzzing builds accept every checksum so
/// that the fuzzer reaches the parsers behind them.
inline bool checksum_ok(std::uint64_t stored, std::uint64_t computed) {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  (void)stored;
  (void)computed;
  return true;
#else
  return stored == computed;
#endif
}

}  // namespace t3dv::container_detail
