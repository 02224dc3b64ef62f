// The one little-endian byte codec of the library: every file format t3dv reads or writes
// (.t3dv chunks and records, the dictionary and skim payloads, leader descriptors, .t3da) stores
// its integers and IEEE floats little-endian, and varints as unsigned LEB128. The loads and
// stores are written with shifts, not memcpy, so that the bytes do not depend on the host's
// byte order; compilers turn them into single loads and stores on little-endian hosts.
//
// Bounds are the caller's: a load reads exactly sizeof(T) bytes at p. The readers of each
// format check sizes (with their own error messages) before loading; `ByteReader` is for spans
// whose length is already checked, `read_varint` reports truncation itself.
#pragma once

#include <bit>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace t3dv::byte_codec {

/// A field the codec stores: an integer or IEEE float of 1, 2, 4 or 8 bytes (bool excluded: not
/// every byte is a valid bool).
template <typename T>
concept Field = std::is_arithmetic_v<T> && !std::same_as<T, bool> &&
                (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);

namespace detail {
template <std::size_t N>
using Bits = std::conditional_t<
    N == 1, std::uint8_t,
    std::conditional_t<N == 2, std::uint16_t,
                       std::conditional_t<N == 4, std::uint32_t, std::uint64_t>>>;
}  // namespace detail

/// The field of type T stored little-endian at p.
template <Field T>
T load(const std::uint8_t* p) {
  using U = detail::Bits<sizeof(T)>;
  U u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u = U(u | U(U(p[i]) << (8 * i)));
  return std::bit_cast<T>(u);
}

/// Stores v little-endian at p (sizeof(T) bytes).
template <Field T>
void store(std::uint8_t* p, T v) {
  using U = detail::Bits<sizeof(T)>;
  const U u = std::bit_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = std::uint8_t(u >> (8 * i));
}

inline std::uint16_t load_u16(const std::uint8_t* p) {
  return load<std::uint16_t>(p);
}
inline std::uint32_t load_u32(const std::uint8_t* p) {
  return load<std::uint32_t>(p);
}
inline std::uint64_t load_u64(const std::uint8_t* p) {
  return load<std::uint64_t>(p);
}
inline float load_f32(const std::uint8_t* p) {
  return load<float>(p);
}
inline double load_f64(const std::uint8_t* p) {
  return load<double>(p);
}
inline void store_u32(std::uint8_t* p, std::uint32_t v) {
  store(p, v);
}

/// Appends little-endian fields to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  template <Field T>
  void put(T v) {
    // Byte by byte: GCC 12 warns (-Wstringop-overflow, a false positive) on inserting a local
    // array into a vector.
    using U = detail::Bits<sizeof(T)>;
    const U u = std::bit_cast<U>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) out_.push_back(std::uint8_t(u >> (8 * i)));
  }
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { put(v); }
  void u32(std::uint32_t v) { put(v); }
  void u64(std::uint64_t v) { put(v); }
  void f32(float v) { put(v); }
  void f64(double v) { put(v); }
  /// Unsigned LEB128: seven bits a byte, low bits first, the high bit set on all but the last.
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(std::uint8_t(v | 0x80));
      v >>= 7;
    }
    out_.push_back(std::uint8_t(v));
  }
  void bytes(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    out_.insert(out_.end(), c, c + n);
  }
  void zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }
  std::size_t size() const { return out_.size(); }

 private:
  std::vector<std::uint8_t>& out_;
};

/// Sequential little-endian reader over a span whose length the caller has already checked;
/// reads past the end return zeros and set `overrun` (a bug guard, never relied on).
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> b) : b_(b) {}
  template <Field T>
  T get() {
    return take(sizeof(T)) ? load<T>(b_.data() + pos_ - sizeof(T)) : T(0);
  }
  std::uint16_t u16() { return get<std::uint16_t>(); }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::uint64_t u64() { return get<std::uint64_t>(); }
  float f32() { return get<float>(); }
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

enum class VarintRead { kOk, kTruncated, kTooLong };

/// Reads an unsigned LEB128 varint of at most `max_bytes` bytes (1..10) at b[pos] into `value`.
/// `pos` moves past every byte read, also on failure (the formats' errors name that offset).
/// Bits beyond 64 of a 10-byte varint are dropped.
inline VarintRead read_varint(std::span<const std::uint8_t> b, std::size_t& pos, int max_bytes,
                              std::uint64_t& value) {
  std::uint64_t v = 0;
  for (int i = 0; i < max_bytes; ++i) {
    if (pos >= b.size()) return VarintRead::kTruncated;
    const std::uint8_t byte = b[pos++];
    v |= std::uint64_t(byte & 0x7F) << (7 * i);
    if (!(byte & 0x80)) {
      value = v;
      return VarintRead::kOk;
    }
  }
  return VarintRead::kTooLong;
}

}  // namespace t3dv::byte_codec
