#include "t3dv/internal/residual.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "t3dv/internal/portability.h"

#if T3DV_SSE2
#include <emmintrin.h>
#endif

namespace t3dv {

std::vector<std::uint32_t> weld_classes(std::span<const Vec3f> rest) {
  // Open addressing on the three bit patterns, vertices visited in increasing order, so the
  // first vertex seen with a key is its smallest index (linear, where a sort is n log n: this
  // runs on every keyframe load).
  const std::size_t n = rest.size();
  std::vector<std::uint32_t> weld(n);
  if (n == 0) return weld;
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  std::vector<std::uint32_t> table(capacity, kEmpty);
  auto bits = [&](std::uint32_t v, std::uint32_t out[3]) { std::memcpy(out, rest[v].data(), 12); };
  for (std::uint32_t v = 0; v < n; ++v) {
    std::uint32_t k[3];
    bits(v, k);
    std::uint64_t h = (std::uint64_t(k[0]) * 0x9E3779B97F4A7C15ull) ^
                      (std::uint64_t(k[1]) * 0xC2B2AE3D27D4EB4Full) ^
                      (std::uint64_t(k[2]) * 0x165667B19E3779F9ull);
    h ^= h >> 29;
    std::size_t slot = std::size_t(h) & (capacity - 1);
    while (true) {
      const std::uint32_t u = table[slot];
      if (u == kEmpty) {
        table[slot] = v;
        weld[v] = v;
        break;
      }
      std::uint32_t ku[3];
      bits(u, ku);
      if (ku[0] == k[0] && ku[1] == k[1] && ku[2] == k[2]) {
        weld[v] = u;
        break;
      }
      slot = (slot + 1) & (capacity - 1);
    }
  }
  return weld;
}

WeldTopology weld_topology(std::span<const Triangle> triangles,
                           std::span<const std::uint32_t> weld) {
  WeldTopology t;
  t.targets.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) t.targets[i][k] = weld[triangles[i][k]];
  for (std::uint32_t v = 0; v < weld.size(); ++v) {
    if (weld[v] == v)
      t.roots.push_back(v);
    else
      t.copies.push_back({v, weld[v]});
  }
  return t;
}

namespace {
// cross(p_b − p_a, p_c − p_a), per component in the spec's order (§4).
inline void face_normal(std::span<const Vec3f> p, const Triangle& t, float* n) {
  const float* a = p[t[0]].data();
  const float* b = p[t[1]].data();
  const float* c = p[t[2]].data();
  const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
  const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
  n[0] = e1y * e2z - e1z * e2y;
  n[1] = e1z * e2x - e1x * e2z;
  n[2] = e1x * e2y - e1y * e2x;
}

void normalise(float* q) {
  const float l = (q[0] * q[0] + q[1] * q[1]) + q[2] * q[2];
  if (l > 0.0f && std::isfinite(l)) {
    const float s = std::sqrt(l);
    q[0] = q[0] / s;
    q[1] = q[1] / s;
    q[2] = q[2] / s;
  } else {
    q[0] = q[1] = q[2] = 0.0f;
  }
}
}  // namespace

void weld_normals(std::span<const Vec3f> p, std::span<const Triangle> triangles,
                  const WeldTopology& topology, std::span<Vec3f> out) {
  // The reference's additions in the reference's order, with the weld lookups done once per
  // keyframe instead of once per corner and frame.
  for (std::uint32_t v : topology.roots) out[v] = Vec3f::Zero();
  const std::size_t nt = triangles.size();
  for (std::size_t i = 0; i < nt; ++i) {
    const Triangle& t = triangles[i];
    float n[3];
    face_normal(p, t, n);
    const Triangle& w = topology.targets[i];
    for (int k = 0; k < 3; ++k) {
      float* acc = out[w[k]].data();
      acc[0] = acc[0] + n[0];
      acc[1] = acc[1] + n[1];
      acc[2] = acc[2] + n[2];
    }
  }
  for (std::uint32_t v : topology.roots) normalise(out[v].data());
  for (const auto& [copy, root] : topology.copies) out[copy] = out[root];
}

void weld_normals(std::span<const Vec3f> p, std::span<const Triangle> triangles,
                  std::span<const std::uint32_t> weld, std::span<Vec3f> out) {
  const std::size_t count = p.size();
  for (std::size_t v = 0; v < count; ++v) out[v] = Vec3f::Zero();
  for (const Triangle& t : triangles) {
    float n[3];
    face_normal(p, t, n);
    for (int k = 0; k < 3; ++k) {
      float* acc = out[weld[t[k]]].data();
      acc[0] = acc[0] + n[0];
      acc[1] = acc[1] + n[1];
      acc[2] = acc[2] + n[2];
    }
  }
  for (std::size_t v = 0; v < count; ++v) {
    if (weld[v] != v) continue;
    normalise(out[v].data());
  }
  for (std::size_t v = 0; v < count; ++v)
    if (weld[v] != v) out[v] = out[weld[v]];
}

void apply_residual(std::span<Vec3f> positions, std::span<const Vec3f> normals,
                    std::span<const std::int32_t> values, float step) {
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const float d = float(values[v]) * step;
    float* q = positions[v].data();
    const float* nn = normals[v].data();
    q[0] = q[0] + d * nn[0];
    q[1] = q[1] + d * nn[1];
    q[2] = q[2] + d * nn[2];
  }
}

std::size_t NormalPlan::bytes() const {
  return sizeof(NormalPlan) + 8 * groups.size() + 4 * (incidence.size() + root_rank.size());
}

NormalPlan make_normal_plan(std::span<const Triangle> triangles,
                            std::span<const std::uint32_t> weld) {
  NormalPlan plan;
  const std::size_t n = weld.size();
  // Roots numbered in vertex order first (weld[v] <= v), with their corner counts.
  std::vector<std::uint32_t>& rank = plan.root_rank;
  rank.resize(n);
  std::uint32_t roots = 0;
  for (std::size_t v = 0; v < n; ++v) rank[v] = weld[v] == v ? roots++ : rank[weld[v]];
  plan.root_count = roots;
  std::vector<std::uint32_t> count(roots, 0);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) ++count[rank[t[k]]];
  // Then ordered by corner count (stable): each group's inner loop has one trip count, which
  // the branch predictor learns (a variable count mispredicts about once per root).
  std::uint32_t max_count = 0;
  for (std::uint32_t c : count) max_count = std::max(max_count, c);
  std::vector<std::uint32_t> first(std::size_t(max_count) + 2, 0);  // first rank of count c
  for (std::uint32_t c : count) ++first[c + 1];
  for (std::size_t c = 0; c <= max_count; ++c) first[c + 1] += first[c];
  std::vector<std::uint64_t> base(std::size_t(max_count) + 1, 0);  // first corner of count c
  for (std::uint32_t c = 0; c <= max_count; ++c) {
    const std::uint32_t size = first[c + 1] - first[c];
    if (size > 0) plan.groups.push_back({c, size});
    if (c < max_count) base[c + 1] = base[c] + std::uint64_t(c) * size;
  }
  // position[r] = the rank of root r; cursor[rank] = where its next corner goes.
  std::vector<std::uint32_t> position(roots), cursor(roots);
  {
    std::vector<std::uint32_t> next(first.begin(), first.end() - 1);
    for (std::uint32_t r = 0; r < roots; ++r) {
      const std::uint32_t c = count[r], q = next[c]++;
      position[r] = q;
      cursor[q] = std::uint32_t(base[c] + std::uint64_t(q - first[c]) * c);
    }
  }
  for (std::size_t v = 0; v < n; ++v) rank[v] = position[rank[v]];
  // Each root's corners in (triangle, corner) order: the order of the reference's additions.
  plan.incidence.resize(3 * triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) plan.incidence[cursor[rank[triangles[i][k]]]++] = std::uint32_t(i);
  return plan;
}

#if T3DV_SSE2
namespace {
// `size` roots of C corners each: root q's sum is +0 + faces[inc[C q]] + ... in list order.
template <std::uint32_t C>
void sum_roots(const Vec3fPadded* faces, const std::uint32_t* inc, Vec3fPadded* out,
               std::uint32_t size) {
  for (std::uint32_t q = 0; q < size; ++q, inc += C) {
    __m128 acc = _mm_setzero_ps();
    for (std::uint32_t j = 0; j < C; ++j) acc = _mm_add_ps(acc, _mm_load_ps(faces[inc[j]].v));
    _mm_store_ps(out[q].v, acc);
  }
}
}  // namespace
#endif

void weld_normals(std::span<const Vec3fPadded> p, std::span<const Triangle> triangles,
                  const NormalPlan& plan, NormalScratch& scratch) {
  const std::size_t nt = triangles.size();
  scratch.faces.resize(nt);
  const std::size_t padded_roots = (std::size_t(plan.root_count) + 3) / 4 * 4;
  scratch.roots.resize(padded_roots);
  Vec3fPadded* faces = scratch.faces.data();
  Vec3fPadded* roots = scratch.roots.data();
  const std::uint32_t* inc = plan.incidence.data();
#if T3DV_SSE2
  // 1. Face normals. With e1 = b − a and e2 = c − a (lanes x, y, z), e1·e2.yzx − e1.yzx·e2 is
  // (n.z, n.x, n.y) with each lane's two products and difference exactly face_normal's.
  for (std::size_t i = 0; i < nt; ++i) {
    const Triangle& t = triangles[i];
    const __m128 a = _mm_load_ps(p[t[0]].v);
    const __m128 e1 = _mm_sub_ps(_mm_load_ps(p[t[1]].v), a);
    const __m128 e2 = _mm_sub_ps(_mm_load_ps(p[t[2]].v), a);
    const __m128 e1_yzx = _mm_shuffle_ps(e1, e1, _MM_SHUFFLE(3, 0, 2, 1));
    const __m128 e2_yzx = _mm_shuffle_ps(e2, e2, _MM_SHUFFLE(3, 0, 2, 1));
    const __m128 zxy = _mm_sub_ps(_mm_mul_ps(e1, e2_yzx), _mm_mul_ps(e1_yzx, e2));
    _mm_store_ps(faces[i].v, _mm_shuffle_ps(zxy, zxy, _MM_SHUFFLE(3, 0, 2, 1)));
  }
  // 2. Each root's sum, from +0 in the reference's order of additions.
  std::uint32_t r = 0;
  for (const auto& [count, size] : plan.groups) {
    // The usual corner counts with the count a constant (the loop unrolled).
    switch (count) {
      case 4:
        sum_roots<4>(faces, inc, roots + r, size);
        break;
      case 5:
        sum_roots<5>(faces, inc, roots + r, size);
        break;
      case 6:
        sum_roots<6>(faces, inc, roots + r, size);
        break;
      case 7:
        sum_roots<7>(faces, inc, roots + r, size);
        break;
      case 8:
        sum_roots<8>(faces, inc, roots + r, size);
        break;
      default:
        for (std::uint32_t q = 0; q < size; ++q, inc += count) {
          __m128 acc = _mm_setzero_ps();
          for (std::uint32_t j = 0; j < count; ++j)
            acc = _mm_add_ps(acc, _mm_load_ps(faces[inc[j]].v));
          _mm_store_ps(roots[r + q].v, acc);
        }
        inc -= std::size_t(count) * size;
        break;
    }
    r += size;
    inc += std::size_t(count) * size;
  }
  for (std::size_t k = plan.root_count; k < padded_roots; ++k)
    _mm_store_ps(roots[k].v, _mm_setzero_ps());
  // 3. normalise() four roots at a time: l = (x·x + y·y) + z·z; x / sqrt(l) etc. where
  // 0 < l <= float max, else 0 (NaN fails both comparisons).
  const __m128 zero = _mm_setzero_ps();
  const __m128 max = _mm_set1_ps(std::numeric_limits<float>::max());
  for (std::size_t k = 0; k < padded_roots; k += 4) {
    __m128 x = _mm_load_ps(roots[k].v), y = _mm_load_ps(roots[k + 1].v);
    __m128 z = _mm_load_ps(roots[k + 2].v), w = _mm_load_ps(roots[k + 3].v);
    _MM_TRANSPOSE4_PS(x, y, z, w);
    const __m128 l = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
    const __m128 ok = _mm_and_ps(_mm_cmpgt_ps(l, zero), _mm_cmple_ps(l, max));
    const __m128 s = _mm_sqrt_ps(l);
    x = _mm_and_ps(ok, _mm_div_ps(x, s));
    y = _mm_and_ps(ok, _mm_div_ps(y, s));
    z = _mm_and_ps(ok, _mm_div_ps(z, s));
    w = zero;
    _MM_TRANSPOSE4_PS(x, y, z, w);
    _mm_store_ps(roots[k].v, x);
    _mm_store_ps(roots[k + 1].v, y);
    _mm_store_ps(roots[k + 2].v, z);
    _mm_store_ps(roots[k + 3].v, w);
  }
#else
  for (std::size_t i = 0; i < nt; ++i) {
    const float* a = p[triangles[i][0]].v;
    const float* b = p[triangles[i][1]].v;
    const float* c = p[triangles[i][2]].v;
    const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
    const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
    faces[i] = {{e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x, 0.0f}};
  }
  std::uint32_t r = 0;
  for (const auto& [count, size] : plan.groups) {
    for (const std::uint32_t end = r + size; r < end; ++r, inc += count) {
      float acc[3] = {0.0f, 0.0f, 0.0f};
      for (std::uint32_t j = 0; j < count; ++j)
        for (int c = 0; c < 3; ++c) acc[c] = acc[c] + faces[inc[j]].v[c];
      roots[r] = {{acc[0], acc[1], acc[2], 0.0f}};
      normalise(roots[r].v);
    }
  }
  for (std::size_t pad = plan.root_count; pad < padded_roots; ++pad) roots[pad] = {};
#endif
}

void apply_residual(std::span<Vec3fPadded> positions, const NormalPlan& plan,
                    const NormalScratch& normals, std::span<const std::int32_t> values, float step,
                    std::span<Vec3f> out) {
  const std::size_t n = positions.size();
  const std::uint32_t* rank = plan.root_rank.data();
  const Vec3fPadded* nn = normals.roots.data();
  for (std::size_t v = 0; v < n; ++v) {
    const float d = float(values[v]) * step;
#if T3DV_SSE2
    // q + d·n per lane (w: don't care); the displaced position stays in a register for `out`
    // (reloading the scalar stores as wider loads would stall store forwarding).
    const __m128 q = _mm_add_ps(_mm_load_ps(positions[v].v),
                                _mm_mul_ps(_mm_set1_ps(d), _mm_load_ps(nn[rank[v]].v)));
    _mm_store_ps(positions[v].v, q);
    float* o = out[v].data();
    _mm_storel_pi(reinterpret_cast<__m64*>(o), q);
    _mm_store_ss(o + 2, _mm_movehl_ps(q, q));
#else
    float* q = positions[v].v;
    const float* m = nn[rank[v]].v;
    q[0] = q[0] + d * m[0];
    q[1] = q[1] + d * m[1];
    q[2] = q[2] + d * m[2];
    std::memcpy(out[v].data(), q, 12);
#endif
  }
}

void gather_normals(const NormalPlan& plan, const NormalScratch& normals, std::span<Vec3f> out) {
  const std::size_t n = out.size();
  const std::uint32_t* rank = plan.root_rank.data();
  const Vec3fPadded* nn = normals.roots.data();
  for (std::size_t v = 0; v < n; ++v) std::memcpy(out[v].data(), nn[rank[v]].v, 12);
}

}  // namespace t3dv
