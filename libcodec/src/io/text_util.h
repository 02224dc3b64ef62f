// Internal helpers of the text readers and writers (OBJ, MTL, ascii PLY, capture lists):
// exact number parsing and shortest round-trip formatting with <charconv>, line scanning that
// rejects binary data, and path helpers. Not part of the public API.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace t3dv::io_detail {

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// True for bytes that never occur in a text file: NUL and C0 controls other than whitespace,
/// and DEL. (UTF-8 bytes >= 0x80 are allowed: names and comments may use them.)
inline bool is_binary_byte(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f') || c == 0x7f;
}

/// True when [p, end) has a binary byte. Branch-free so that the compiler can vectorise it:
/// the readers run it once over the whole file and look for the offending line only when it
/// fails.
inline bool has_binary_byte(const char* p, const char* end) {
  // Bit c set for the control bytes that text files may contain: \t \n \v \f \r.
  constexpr std::uint32_t kAllowed = (1u << 9) | (1u << 10) | (1u << 11) | (1u << 12) | (1u << 13);
  unsigned bad = 0;
  for (; p < end; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    bad |= unsigned(c < 0x20) & ~(kAllowed >> (c & 31u)) & 1u;
    bad |= unsigned(c == 0x7f);
  }
  return bad != 0;
}

/// Index of the first binary byte in [p, end), or -1.
inline std::ptrdiff_t find_binary_byte(const char* p, const char* end) {
  for (const char* q = p; q < end; ++q) {
    if (is_binary_byte(static_cast<unsigned char>(*q))) return q - p;
  }
  return -1;
}

inline const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  return p;
}
inline const char* token_end(const char* p, const char* end) {
  while (p < end && !is_blank(*p)) ++p;
  return p;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Parses one whole token [p, end) as a number of type T ('+' prefix allowed). std::from_chars
/// is exact (correctly rounded) and locale-free, so shortest-formatted values round-trip.
template <typename T>
inline bool parse_number(const char* p, const char* end, T& out) {
  if (p < end && *p == '+') {
    ++p;
    if (p < end && *p == '-') return false;
  }
  if (p == end) return false;
  const auto r = std::from_chars(p, end, out);
  return r.ec == std::errc() && r.ptr == end;
}

/// Appends the shortest decimal that reads back as exactly `v` (std::to_chars).
inline void append_float(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, std::size_t(r.ptr - buf));
}
inline void append_uint(std::string& s, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, std::size_t(r.ptr - buf));
}

/// The length of the well-formed UTF-8 sequence at the start of `s` (RFC 3629: no overlong
/// forms, no surrogates, at most U+10FFFF), 0 when it is not one.
inline std::size_t utf8_sequence_length(std::string_view s) {
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  if (s.empty()) return 0;
  const unsigned char c = b(0);
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF)
    n = 3, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
  else if (c >= 0xF0 && c <= 0xF4)
    n = 4, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
  else
    return 0;
  if (s.size() < n || b(1) < lo || b(1) > hi) return 0;
  for (std::size_t i = 2; i < n; ++i)
    if (b(i) < 0x80 || b(i) > 0xBF) return 0;
  return n;
}

/// A short printable rendering of a token for error messages: control bytes and bytes that
/// are not well-formed UTF-8 become '?', so that a message about a binary file is still text.
inline std::string quote(std::string_view token) {
  std::string out = "'";
  const std::string_view shown = token.substr(0, 40);
  for (std::size_t i = 0; i < shown.size();) {
    const std::size_t n = utf8_sequence_length(shown.substr(i));
    const unsigned char c = static_cast<unsigned char>(shown[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7f))) {
      out += '?';
      ++i;
    } else {
      out.append(shown.substr(i, n));
      i += n;
    }
  }
  if (token.size() > 40) out += "...";
  return out + "'";
}

/// Directory of a file path ("." when it has none).
inline std::filesystem::path parent_dir(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
}

/// `rel` resolved against `dir` unless it is absolute.
inline std::filesystem::path resolve(const std::filesystem::path& dir, const std::string& rel) {
  const std::filesystem::path r(rel);
  return r.is_absolute() ? r : dir / r;
}

inline bool regular_file_exists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

/// Lower-case extension including the dot (".obj").
inline std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace t3dv::io_detail
