// Little-endian field access and overflow-checked arithmetic for the container code. Every
// size, offset and count read from a file goes through these before it is used.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <vector>

#include "../core/portability.h"

namespace t3dv::container_detail {

inline std::uint16_t load_u16(const std::uint8_t* p) {
  return std::uint16_t(p[0] | (std::uint16_t(p[1]) << 8));
}
inline std::uint32_t load_u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
inline std::uint64_t load_u64(const std::uint8_t* p) {
  return std::uint64_t(load_u32(p)) | std::uint64_t(load_u32(p + 4)) << 32;
}
inline float load_f32(const std::uint8_t* p) {
  const std::uint32_t u = load_u32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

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

/// Sequential little-endian reader over a span whose length the caller has already checked;
/// reads past the end return zeros and set `overrun` (a bug guard, never relied on).
class FieldReader {
 public:
  explicit FieldReader(std::span<const std::uint8_t> b) : b_(b) {}
  std::uint32_t u32() { return take(4) ? load_u32(b_.data() + pos_ - 4) : 0; }
  std::uint64_t u64() { return take(8) ? load_u64(b_.data() + pos_ - 8) : 0; }
  std::uint16_t u16() { return take(2) ? load_u16(b_.data() + pos_ - 2) : 0; }
  float f32() { return take(4) ? load_f32(b_.data() + pos_ - 4) : 0.0f; }
  std::size_t pos() const { return pos_; }
  bool overrun() const { return overrun_; }

 private:
  bool take(std::size_t n) {
    if (n > b_.size() - pos_) {
      overrun_ = true;
      return false;
    }
    pos_ += n;
    return true;
  }
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
  bool overrun_ = false;
};

/// Appends little-endian fields to a byte vector.
class FieldWriter {
 public:
  explicit FieldWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) out_.push_back(std::uint8_t(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(std::uint8_t(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(std::uint8_t(v >> (8 * i)));
  }
  void f32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    u32(u);
  }
  void bytes(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }

 private:
  std::vector<std::uint8_t>& out_;
};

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
