// XXH3-64 from libxxhash: the only checksum of the format (never a hand-written one).
#include <xxhash.h>

#include <cstdio>

#include "t3dv/container.h"

namespace t3dv {

std::uint64_t xxh3_64(std::span<const std::uint8_t> bytes) {
  return XXH3_64bits(bytes.data(), bytes.size());
}

namespace format {

std::string type_name(std::uint32_t type) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char((type >> (8 * i)) & 0xFF);
    if (c < 0x21 || c > 0x7E) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "0x%08X", unsigned(type));
      return buf;
    }
    s.push_back(c);
  }
  return s;
}

}  // namespace format
}  // namespace t3dv
