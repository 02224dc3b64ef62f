#include "graph.h"

#include <algorithm>
#include <cstring>

namespace t3dv::topology_detail {

CsrGraph make_csr(std::uint32_t n, std::vector<std::pair<std::uint64_t, float>>& edges) {
  std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first < y.first : x.second < y.second;
  });
  // Keep the first (smallest weight) of each duplicate key.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (kept == 0 || edges[kept - 1].first != edges[i].first) edges[kept++] = edges[i];
  }
  edges.resize(kept);
  CsrGraph g;
  g.offset.assign(std::size_t(n) + 1, 0);
  for (const auto& e : edges) {
    ++g.offset[(e.first >> 32) + 1];
    ++g.offset[(e.first & 0xffffffffu) + 1];
  }
  for (std::uint32_t i = 0; i < n; ++i) g.offset[i + 1] += g.offset[i];
  g.target.resize(g.offset[n]);
  g.weight.resize(g.offset[n]);
  std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  for (const auto& e : edges) {
    const auto u = std::uint32_t(e.first >> 32), v = std::uint32_t(e.first & 0xffffffffu);
    g.target[fill[u]] = v;
    g.weight[fill[u]++] = e.second;
    g.target[fill[v]] = u;
    g.weight[fill[v]++] = e.second;
  }
  return g;
}

// Keys order as (distance, vertex): the pop order is that of a min-heap on (d, v) with ties
// broken by vertex index, so results never depend on heap history.
namespace {
inline std::uint64_t dist_key(float d, std::uint32_t v) {
  std::uint32_t bits;
  std::memcpy(&bits, &d, 4);
  return (std::uint64_t(bits) << 32) | v;
}
}  // namespace

Dijkstra::Item Dijkstra::item_of(std::uint64_t k) {
  const std::uint32_t bits = std::uint32_t(k >> 32);
  Item it;
  std::memcpy(&it.d, &bits, 4);
  it.v = std::uint32_t(k);
  return it;
}

void Dijkstra::key_push(std::uint64_t k) {
  std::size_t i = keys_.size();
  keys_.push_back(k);
  while (i > 0) {
    const std::size_t parent = (i - 1) / 4;
    if (keys_[parent] <= k) break;
    keys_[i] = keys_[parent];
    i = parent;
  }
  keys_[i] = k;
}

std::uint64_t Dijkstra::key_pop() {
  const std::uint64_t top = keys_[0];
  const std::uint64_t last = keys_.back();
  keys_.pop_back();
  const std::size_t n = keys_.size();
  if (n == 0) return top;
  std::size_t i = 0;
  for (;;) {
    const std::size_t first = 4 * i + 1;
    if (first >= n) break;
    std::size_t best = first;
    const std::size_t end = std::min(first + 4, n);
    for (std::size_t c = first + 1; c < end; ++c) {
      if (keys_[c] < keys_[best]) best = c;
    }
    if (keys_[best] >= last) break;
    keys_[i] = keys_[best];
    i = best;
  }
  keys_[i] = last;
  return top;
}

void Dijkstra::run(const CsrGraph& g, std::uint32_t source, std::vector<float>& dist) {
  // Distances do not depend on the queue discipline; an indexed heap with decrease-key keeps
  // one entry per vertex instead of one per relaxation. It holds (distance, vertex) keys, so
  // that sifting compares integers in the heap instead of loading two distances per compare.
  const std::uint32_t n = g.vertex_count();
  dist.assign(n, kInfinity);
  where_.assign(n, kNotQueued);
  iheap_.clear();
  auto place = [&](std::size_t i, std::uint64_t k) {
    iheap_[i] = k;
    where_[std::uint32_t(k)] = std::uint32_t(i);
  };
  auto sift_up = [&](std::size_t i, std::uint64_t k) {
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      const std::uint64_t p = iheap_[parent];
      if (!(k < p)) break;
      place(i, p);
      i = parent;
    }
    place(i, k);
  };
  dist[source] = 0;
  iheap_.push_back(dist_key(0, source));
  where_[source] = 0;
  while (!iheap_.empty()) {
    const std::uint32_t v = std::uint32_t(iheap_[0]);
    where_[v] = kNotQueued;
    const std::uint64_t last = iheap_.back();
    iheap_.pop_back();
    if (!iheap_.empty()) {  // sift `last` down from the root
      const std::size_t size = iheap_.size();
      std::size_t i = 0;
      for (;;) {
        const std::size_t first = 4 * i + 1;
        if (first >= size) break;
        std::size_t best = first;
        const std::size_t end = std::min(first + 4, size);
        for (std::size_t c = first + 1; c < end; ++c) {
          if (iheap_[c] < iheap_[best]) best = c;
        }
        if (!(iheap_[best] < last)) break;
        place(i, iheap_[best]);
        i = best;
      }
      place(i, last);
    }
    const float dv = dist[v];
    for (std::uint32_t e = g.offset[v]; e < g.offset[v + 1]; ++e) {
      const float nd = dv + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd < dist[t]) {
        dist[t] = nd;
        if (where_[t] != kNotQueued) {
          sift_up(where_[t], dist_key(nd, t));
        } else {
          iheap_.push_back(0);
          sift_up(iheap_.size() - 1, dist_key(nd, t));
        }
      }
    }
  }
}

void Dijkstra::run_bounded(const CsrGraph& g, std::uint32_t source, float radius,
                           std::vector<float>& dist, std::vector<std::uint32_t>& touched) {
  keys_.clear();
  touched.clear();
  dist[source] = 0;
  touched.push_back(source);
  key_push(dist_key(0, source));
  while (!keys_.empty()) {
    const Item it = item_of(key_pop());
    if (it.d > dist[it.v]) continue;
    for (std::uint32_t e = g.offset[it.v]; e < g.offset[it.v + 1]; ++e) {
      const float nd = it.d + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd <= radius && nd < dist[t]) {
        if (dist[t] == kInfinity) touched.push_back(t);
        dist[t] = nd;
        key_push(dist_key(nd, t));
      }
    }
  }
}

void Dijkstra::run_multi(const CsrGraph& g, const std::vector<std::uint32_t>& sources,
                         std::vector<float>& dist, std::vector<std::uint32_t>& label) {
  dist.assign(g.vertex_count(), kInfinity);
  label.assign(g.vertex_count(), 0xffffffffu);
  keys_.clear();
  for (std::uint32_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t s = sources[i];
    if (dist[s] == 0) continue;
    dist[s] = 0;
    label[s] = i;
    key_push(dist_key(0, s));
  }
  while (!keys_.empty()) {
    const Item it = item_of(key_pop());
    if (it.d > dist[it.v]) continue;
    for (std::uint32_t e = g.offset[it.v]; e < g.offset[it.v + 1]; ++e) {
      const float nd = it.d + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd < dist[t] || (nd == dist[t] && label[it.v] < label[t])) {
        const bool improved = nd < dist[t];
        dist[t] = nd;
        label[t] = label[it.v];
        if (improved) key_push(dist_key(nd, t));
      }
    }
  }
}

}  // namespace t3dv::topology_detail
