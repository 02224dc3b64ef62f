// The committed conformance vectors (conformance/vectors/), for the tests that run a decoder
// over all of them (test_capi, test_stream).
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace t3dv::test {

inline const std::filesystem::path kVectors =
    std::filesystem::path(T3DV_SOURCE_DIR) / "conformance" / "vectors";

/// Every valid vector's path (the must-reject ones are under reject/, format 2.0's under v2/),
/// sorted.
inline std::vector<std::string> valid_vectors() {
  std::vector<std::string> v;
  for (const auto& dir : {kVectors, kVectors / "v2"})  // format 1.0's, then 2.0's (suite 4)
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".t3dv") v.push_back(e.path().string());
  std::sort(v.begin(), v.end());
  return v;
}

inline std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace t3dv::test
