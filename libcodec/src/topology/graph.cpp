#include "graph.h"

#include <algorithm>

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

// A min-heap on (d, v): ties broken by vertex index so results never depend on heap history.
namespace {
inline bool heap_less(float da, std::uint32_t va, float db, std::uint32_t vb) {
  return da > db || (da == db && va > vb);
}
}  // namespace

void Dijkstra::push(float d, std::uint32_t v) {
  heap_.push_back({d, v});
  std::push_heap(heap_.begin(), heap_.end(),
                 [](const Item& a, const Item& b) { return heap_less(a.d, a.v, b.d, b.v); });
}

Dijkstra::Item Dijkstra::pop() {
  std::pop_heap(heap_.begin(), heap_.end(),
                [](const Item& a, const Item& b) { return heap_less(a.d, a.v, b.d, b.v); });
  const Item it = heap_.back();
  heap_.pop_back();
  return it;
}

void Dijkstra::run(const CsrGraph& g, std::uint32_t source, std::vector<float>& dist) {
  dist.assign(g.vertex_count(), kInfinity);
  heap_.clear();
  dist[source] = 0;
  push(0, source);
  while (!heap_.empty()) {
    const Item it = pop();
    if (it.d > dist[it.v]) continue;
    for (std::uint32_t e = g.offset[it.v]; e < g.offset[it.v + 1]; ++e) {
      const float nd = it.d + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd < dist[t]) {
        dist[t] = nd;
        push(nd, t);
      }
    }
  }
}

void Dijkstra::run_bounded(const CsrGraph& g, std::uint32_t source, float radius,
                           std::vector<float>& dist, std::vector<std::uint32_t>& touched) {
  heap_.clear();
  touched.clear();
  dist[source] = 0;
  touched.push_back(source);
  push(0, source);
  while (!heap_.empty()) {
    const Item it = pop();
    if (it.d > dist[it.v]) continue;
    for (std::uint32_t e = g.offset[it.v]; e < g.offset[it.v + 1]; ++e) {
      const float nd = it.d + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd <= radius && nd < dist[t]) {
        if (dist[t] == kInfinity) touched.push_back(t);
        dist[t] = nd;
        push(nd, t);
      }
    }
  }
}

void Dijkstra::run_multi(const CsrGraph& g, const std::vector<std::uint32_t>& sources,
                         std::vector<float>& dist, std::vector<std::uint32_t>& label) {
  dist.assign(g.vertex_count(), kInfinity);
  label.assign(g.vertex_count(), 0xffffffffu);
  heap_.clear();
  for (std::uint32_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t s = sources[i];
    if (dist[s] == 0) continue;
    dist[s] = 0;
    label[s] = i;
    push(0, s);
  }
  while (!heap_.empty()) {
    const Item it = pop();
    if (it.d > dist[it.v]) continue;
    for (std::uint32_t e = g.offset[it.v]; e < g.offset[it.v + 1]; ++e) {
      const float nd = it.d + g.weight[e];
      const std::uint32_t t = g.target[e];
      if (nd < dist[t] || (nd == dist[t] && label[it.v] < label[t])) {
        const bool improved = nd < dist[t];
        dist[t] = nd;
        label[t] = label[it.v];
        if (improved) push(nd, t);
      }
    }
  }
}

}  // namespace t3dv::topology_detail
