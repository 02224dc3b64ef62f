// Internal: compact weighted graphs (CSR) and Dijkstra for the geodesic computations.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace t3dv::topology_detail {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

/// An undirected weighted graph in compressed-sparse-row form.
struct CsrGraph {
  std::vector<std::uint32_t> offset;  ///< vertex_count + 1 entries
  std::vector<std::uint32_t> target;
  std::vector<float> weight;
  std::uint32_t vertex_count() const { return std::uint32_t(offset.size() - 1); }
};

/// Builds a CSR graph from undirected edges (u, v, w); duplicate edges keep the smallest weight.
CsrGraph make_csr(std::uint32_t vertex_count,
                  std::vector<std::pair<std::uint64_t, float>>& edges /* key u<<32|v, u<v */);

/// Reusable Dijkstra state (a binary heap with lazy deletion; no allocation after warm-up).
class Dijkstra {
 public:
  /// Single source: fills dist (resized to the vertex count).
  void run(const CsrGraph& g, std::uint32_t source, std::vector<float>& dist);
  /// Many sources at distance 0: fills dist and, per vertex, the index (into `sources`) of its
  /// nearest source (ties: the earlier source wins, deterministically by heap order).
  /// Single source, stopping at distance `radius`: `dist` must be all-infinite on entry (it is
  /// left holding the reached distances); `touched` lists the vertices reached (dist ≤ radius).
  void run_bounded(const CsrGraph& g, std::uint32_t source, float radius, std::vector<float>& dist,
                   std::vector<std::uint32_t>& touched);
  void run_multi(const CsrGraph& g, const std::vector<std::uint32_t>& sources,
                 std::vector<float>& dist, std::vector<std::uint32_t>& label);

 private:
  struct Item {
    float d;
    std::uint32_t v;
  };
  // The queue: a 4-ary min-heap of (distance bits << 32 | vertex) keys. Distances are
  // non-negative, so their float bits order as the values; one integer compare per step. The
  // distances Dijkstra finds do not depend on the order of equal keys.
  std::vector<std::uint64_t> keys_;
  void key_push(std::uint64_t k);
  std::uint64_t key_pop();
  static Item item_of(std::uint64_t k);
  // run()'s indexed 4-ary heap (decrease-key: one entry per vertex, so it stays small).
  std::vector<std::uint64_t> iheap_;  // (dist, vertex) keys as in keys_, heap-ordered
  std::vector<std::uint32_t> where_;  // position of a vertex in iheap_, or kNotQueued
  static constexpr std::uint32_t kNotQueued = 0xffffffffu;
};

}  // namespace t3dv::topology_detail
