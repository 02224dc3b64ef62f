// Internal: PLY scalar types shared by the PLY reader and writer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace t3dv::io_detail {

enum class PlyType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

inline std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

inline bool ply_type_is_integer(PlyType t) {
  return t != PlyType::kFloat32 && t != PlyType::kFloat64;
}

/// Parses a PLY type name, the classic (char, uchar, ...) or sized (int8, uint8, ...) spelling.
inline bool parse_ply_type(std::string_view s, PlyType& t) {
  struct Name {
    std::string_view a, b;
    PlyType t;
  };
  static constexpr Name names[] = {
      {"char", "int8", PlyType::kInt8},        {"uchar", "uint8", PlyType::kUint8},
      {"short", "int16", PlyType::kInt16},     {"ushort", "uint16", PlyType::kUint16},
      {"int", "int32", PlyType::kInt32},       {"uint", "uint32", PlyType::kUint32},
      {"float", "float32", PlyType::kFloat32}, {"double", "float64", PlyType::kFloat64}};
  for (const Name& n : names) {
    if (s == n.a || s == n.b) {
      t = n.t;
      return true;
    }
  }
  return false;
}

}  // namespace t3dv::io_detail
