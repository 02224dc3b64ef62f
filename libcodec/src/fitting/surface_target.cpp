// SurfaceTarget: closest points and line crossings on a frame's surface through a nanoflann
// kd-tree over its vertices and the triangles incident to the nearest ones.
#include <algorithm>
#include <array>
#include <cmath>
#include <nanoflann.hpp>

#include "geometry.h"
#include "t3dv/fitting.h"

namespace t3dv {

using fitting_detail::closest_on_triangle;
using fitting_detail::finite;
using fitting_detail::line_triangle;

namespace {

struct PointCloud {
  const std::vector<Vec3f>* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][int(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;

constexpr int kMaxCandidates = 16;

}  // namespace

struct SurfaceTarget::Impl {
  std::vector<Vec3f> positions;
  std::vector<Triangle> triangles;
  std::vector<Vec3f> triangle_normals;  // unit, zero for degenerate triangles
  /// Per triangle: corner a and the edges b − a, c − a (contiguous: one cache line per test).
  std::vector<std::array<Vec3f, 3>> corners;
  std::vector<Vec3f> vertex_normals;
  std::vector<std::uint32_t> incident_offset;  // CSR: vertex → triangles
  std::vector<std::uint32_t> incident;
  PointCloud cloud;
  std::unique_ptr<KdTree> tree;
  int candidates = 4;

  /// The `k` nearest vertices of p (fewer when the mesh is smaller).
  int nearest(const Vec3f& p, int k, std::uint32_t* out) const {
    float d2[kMaxCandidates];
    return int(tree->knnSearch(p.data(), std::size_t(k), out, d2));
  }

  /// Appends the triangles incident to `verts` to `tris` (no duplicates). Returns the count.
  int gather(const std::uint32_t* verts, int n, std::uint32_t* tris, int count, int cap) const {
    for (int i = 0; i < n; ++i) {
      const std::uint32_t v = verts[i];
      for (std::uint32_t j = incident_offset[v]; j < incident_offset[v + 1]; ++j) {
        const std::uint32_t t = incident[j];
        if (std::find(tris, tris + count, t) != tris + count) continue;
        if (count == cap) return count;
        tris[count++] = t;
      }
    }
    return count;
  }
};

std::vector<Vec3f> vertex_normals(const Mesh& mesh) {
  std::vector<Vec3f> n(mesh.vertex_count(), Vec3f::Zero());
  for (const Triangle& t : mesh.triangles) {
    const Vec3f& a = mesh.positions[t[0]];
    // The cross product's length is twice the area: area weighting for free.
    const Vec3f c = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    for (int k = 0; k < 3; ++k) n[t[k]] += c;
  }
  for (Vec3f& v : n) {
    const float len = v.norm();
    v = len > 0 ? Vec3f(v / len) : Vec3f::Zero();
  }
  return n;
}

Result<SurfaceTarget> SurfaceTarget::build(const Mesh& mesh, const SurfaceTargetOptions& options) {
  if (options.candidates < 1 || options.candidates > kMaxCandidates) {
    return invalid_argument("SurfaceTarget: candidates must be in 1..16");
  }
  if (mesh.positions.empty() || mesh.triangles.empty()) {
    return invalid_argument("SurfaceTarget: the target mesh has no vertex or no triangle");
  }
  if (mesh.positions.size() > std::size_t(UINT32_MAX) - 1) {
    return invalid_argument("SurfaceTarget: too many vertices");
  }
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!finite(mesh.positions[i])) {
      return invalid_argument("SurfaceTarget: vertex " + std::to_string(i) + " is not finite");
    }
  }
  const auto nv = std::uint32_t(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (std::uint32_t v : mesh.triangles[i]) {
      if (v >= nv) {
        return invalid_argument("SurfaceTarget: triangle " + std::to_string(i) +
                                " indexes a missing vertex");
      }
    }
  }
  auto impl = std::make_shared<Impl>();
  impl->candidates = options.candidates;
  impl->positions = mesh.positions;
  impl->triangles = mesh.triangles;
  impl->vertex_normals = t3dv::vertex_normals(mesh);
  impl->triangle_normals.resize(mesh.triangles.size());
  impl->corners.resize(mesh.triangles.size());
  impl->incident_offset.assign(std::size_t(nv) + 1, 0);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Triangle& t = mesh.triangles[i];
    const Vec3f& a = mesh.positions[t[0]];
    const Vec3f c = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    const float len = c.norm();
    impl->triangle_normals[i] = len > 0 ? Vec3f(c / len) : Vec3f::Zero();
    impl->corners[i] = {a, mesh.positions[t[1]], mesh.positions[t[2]]};
    for (int k = 0; k < 3; ++k) ++impl->incident_offset[t[k] + 1];
  }
  for (std::uint32_t v = 0; v < nv; ++v) impl->incident_offset[v + 1] += impl->incident_offset[v];
  impl->incident.resize(impl->incident_offset[nv]);
  std::vector<std::uint32_t> fill(impl->incident_offset.begin(), impl->incident_offset.end() - 1);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Triangle& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) {
      // A triangle repeating a vertex is listed once for it.
      if (k > 0 && t[k] == t[0]) continue;
      if (k > 1 && t[k] == t[1]) continue;
      impl->incident[fill[t[k]]++] = std::uint32_t(i);
    }
  }
  // Drop the unused tail left by repeated vertices (keep offsets consistent).
  {
    std::uint32_t w = 0;
    std::vector<std::uint32_t> offs(std::size_t(nv) + 1, 0);
    for (std::uint32_t v = 0; v < nv; ++v) {
      for (std::uint32_t j = impl->incident_offset[v]; j < fill[v]; ++j) {
        impl->incident[w++] = impl->incident[j];
      }
      offs[v + 1] = w;
    }
    impl->incident.resize(w);
    impl->incident_offset = std::move(offs);
  }
  impl->cloud.pts = &impl->positions;
  impl->tree =
      std::make_unique<KdTree>(3, impl->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  impl->tree->buildIndex();
  SurfaceTarget s;
  s.impl_ = std::move(impl);
  return s;
}

SurfaceHit SurfaceTarget::closest(const Vec3f& p) const {
  const Impl& m = *impl_;
  std::uint32_t verts[kMaxCandidates];
  const int nverts = m.nearest(p, m.candidates, verts);
  constexpr int kCap = 128;
  std::uint32_t tris[kCap];
  const int ntris = m.gather(verts, nverts, tris, 0, kCap);
  SurfaceHit best;
  float best_d2 = INFINITY;
  for (int i = 0; i < ntris; ++i) {
    const auto& c = m.corners[tris[i]];
    const Vec3f q = closest_on_triangle(p, c[0], c[1], c[2]);
    const float d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.point = q;
      best.triangle = TriangleIndex(tris[i]);
    }
  }
  if (!best.triangle.valid()) {
    // The nearest vertices have no triangle: the nearest vertex itself.
    best.point = m.positions[verts[0]];
    best.normal = m.vertex_normals[verts[0]];
    best.distance = (best.point - p).norm();
    return best;
  }
  best.distance = std::sqrt(best_d2);
  best.normal = m.triangle_normals[best.triangle.value()];
  if (best.normal.squaredNorm() == 0) {
    // A degenerate triangle: the normal of its first vertex stands in.
    best.normal = m.vertex_normals[m.triangles[best.triangle.value()][0]];
  }
  return best;
}

std::optional<float> SurfaceTarget::along(const Vec3f& p, const Vec3f& dir, float max_s) const {
  const Impl& m = *impl_;
  const int k = std::min(kMaxCandidates, 2 * m.candidates);
  std::uint32_t verts[kMaxCandidates];
  constexpr int kCap = 256;
  std::uint32_t tris[kCap];
  std::optional<float> best;
  auto test = [&](int from, int to) {
    for (int i = from; i < to; ++i) {
      const auto& c = m.corners[tris[i]];
      float s = 0;
      if (!line_triangle(p, dir, c[0], c[1], c[2], 1e-4f, s)) continue;
      if (std::fabs(s) > max_s) continue;
      if (!best || std::fabs(s) < std::fabs(*best)) best = s;
    }
  };
  const int n1 = m.gather(verts, m.nearest(p, k, verts), tris, 0, kCap);
  test(0, n1);
  if (best) return best;
  // Not near p: search around where the line meets the tangent plane of the closest point (a
  // vertex centimetres off the surface may cross it away from its nearest vertices).
  const SurfaceHit hit = closest(p);
  const float nd = hit.normal.dot(dir);
  if (!(std::fabs(nd) > 0.2f)) return best;
  const float s0 = std::clamp(hit.normal.dot(hit.point - p) / nd, -max_s, max_s);
  const Vec3f p2 = p + s0 * dir;
  const int n2 = m.gather(verts, m.nearest(p2, k, verts), tris, n1, kCap);
  test(n1, n2);
  return best;
}

std::size_t SurfaceTarget::vertex_count() const {
  return impl_->positions.size();
}

std::size_t SurfaceTarget::memory_bytes() const {
  const Impl& m = *impl_;
  // The kd-tree holds a permutation of the vertices and about one node per 5 of them.
  const std::size_t tree = m.positions.size() * (sizeof(std::uint32_t) + 16);
  return m.positions.capacity() * sizeof(Vec3f) + m.triangles.capacity() * sizeof(Triangle) +
         m.triangle_normals.capacity() * sizeof(Vec3f) +
         m.corners.capacity() * sizeof(std::array<Vec3f, 3>) +
         m.vertex_normals.capacity() * sizeof(Vec3f) +
         (m.incident_offset.capacity() + m.incident.capacity()) * sizeof(std::uint32_t) + tree;
}

std::span<const Vec3f> SurfaceTarget::vertex_normals() const {
  return impl_->vertex_normals;
}

}  // namespace t3dv
