// Union-find over dense 32-bit ids, shared by the modules (internal; not installed).
// The smaller id always becomes the root, so roots do not depend on the order of unions —
// results built from them are deterministic.
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

namespace t3dv::detail {

struct DisjointSets {
  std::vector<std::uint32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a < b) {
      parent[b] = a;
    } else if (b < a) {
      parent[a] = b;
    }
  }
};

}  // namespace t3dv::detail
