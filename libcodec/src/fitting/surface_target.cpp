// SurfaceTarget: closest points and line crossings on a frame's surface through an Embree BVH
// over its triangles (point queries with a closest-point-on-triangle callback, and rays).
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {

using fitting_detail::closest_on_triangle;
using fitting_detail::finite;
using fitting_detail::line_triangle;

namespace {

/// The process's Embree device, made on first use and kept to exit (a device is costly to make
/// and every scene may share it; Embree's calls on one device are thread-safe).
class EmbreeDevice {
 public:
  static Result<RTCDevice> get() {
    static EmbreeDevice instance;
    if (!instance.device_) {
      return internal_error("SurfaceTarget: Embree device unavailable (" + instance.error_ + ")");
    }
    return instance.device_;
  }
  ~EmbreeDevice() {
    if (device_) rtcReleaseDevice(device_);
  }

 private:
  EmbreeDevice() {
    device_ = rtcNewDevice("verbose=0");
    if (!device_) error_ = "rtcNewDevice error " + std::to_string(int(rtcGetDeviceError(nullptr)));
  }
  RTCDevice device_ = nullptr;
  std::string error_;
};

struct SceneDeleter {
  void operator()(RTCScene s) const {
    if (s) rtcReleaseScene(s);
  }
};

/// What SurfaceTarget::Impl holds, at namespace scope so that the Embree callbacks below can
/// read it (Impl itself is private to SurfaceTarget).
struct SurfaceData {
  /// Per triangle what a closest-point query reads, in one cache line: the three corners, the
  /// unit normal (zero for a degenerate triangle: no plane to reject by) and the normal a hit
  /// reports (the unit normal, or the first corner's vertex normal for a degenerate triangle).
  struct alignas(64) Facet {
    Vec3f a, b, c, normal, hit_normal;
  };
  std::vector<Facet> facets;
  std::size_t vertex_count = 0;
  std::vector<Vec3f> vertex_normals;
  std::unique_ptr<RTCSceneTy, SceneDeleter> scene;
  std::size_t bvh_bytes = 0;
};

}  // namespace

struct SurfaceTarget::Impl : SurfaceData {};

namespace {

/// A point query's running best: squared distance, then the lower triangle index on a tie, so
/// that the answer does not depend on the order Embree visits the triangles in.
struct ClosestSearch {
  const SurfaceData* target;
  Vec3f p;
  float best_d2 = std::numeric_limits<float>::infinity();
  std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
  Vec3f point = Vec3f::Zero();
  /// A triangle whose plane lies farther than this cannot tie or beat the best.
  float reject_beyond = std::numeric_limits<float>::infinity();

  void take(std::uint32_t t, const Vec3f& q, float d2);
};

/// Beyond the rounding of a float distance to a triangle at capture scale (metres): 10 µm.
constexpr float kDistanceMargin = 1e-5f;

/// The search radius once a triangle at squared distance d2 is known: every triangle whose
/// computed distance could tie or beat it stays within.
float search_radius(float d2) {
  return std::sqrt(d2) * (1 + 1e-6f) + kDistanceMargin;
}

void ClosestSearch::take(std::uint32_t t, const Vec3f& q, float d2) {
  best_d2 = d2;
  best = t;
  point = q;
  reject_beyond = std::sqrt(d2) + kDistanceMargin;
}

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto& s = *static_cast<ClosestSearch*>(args->userPtr);
  const std::uint32_t t = args->primID;
  const SurfaceData::Facet& f = s.target->facets[t];
  // The triangle's plane is no nearer than the triangle: a cheap rejection of most candidates.
  // The margin exceeds the rounding of both distances, so that a triangle is rejected only
  // when it is truly farther: the answer must not depend on the order triangles come in.
  const float h = std::fabs(f.normal.dot(s.p - f.a));
  if (h > s.reject_beyond) return false;
  const Vec3f q = closest_on_triangle(s.p, f.a, f.b, f.c);
  const float d2 = (q - s.p).squaredNorm();
  if (d2 < s.best_d2 || (d2 == s.best_d2 && t < s.best)) {
    s.take(t, q, d2);
    // Shrink the search to the best distance, with a margin that keeps ties in reach.
    const float r = search_radius(d2);
    if (r < args->query->radius) {
      args->query->radius = r;
      return true;
    }
  }
  return false;
}

}  // namespace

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

Result<SurfaceTarget> SurfaceTarget::build(const Mesh& mesh) {
  if (mesh.positions.empty() || mesh.triangles.empty()) {
    return invalid_argument("SurfaceTarget: the target mesh has no vertex or no triangle");
  }
  if (mesh.positions.size() > std::size_t(UINT32_MAX) - 1 ||
      mesh.triangles.size() > std::size_t(UINT32_MAX) - 1) {
    return invalid_argument("SurfaceTarget: too many vertices or triangles");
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
  T3DV_ASSIGN_OR_RETURN(RTCDevice device, EmbreeDevice::get());
  auto impl = std::make_shared<Impl>();
  impl->vertex_count = mesh.positions.size();
  impl->vertex_normals = t3dv::vertex_normals(mesh);
  const std::size_t nt = mesh.triangles.size();
  impl->facets.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    const Triangle& t = mesh.triangles[i];
    const Vec3f& a = mesh.positions[t[0]];
    const Vec3f c = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    const float len = c.norm();
    const Vec3f n = len > 0 ? Vec3f(c / len) : Vec3f::Zero();
    impl->facets[i] = {a, mesh.positions[t[1]], mesh.positions[t[2]], n,
                       len > 0 ? n : impl->vertex_normals[t[0]]};
  }

  impl->scene.reset(rtcNewScene(device));
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!impl->scene || !geom) {
    if (geom) rtcReleaseGeometry(geom);
    return internal_error("SurfaceTarget: Embree could not make a scene (error " +
                          std::to_string(int(rtcGetDeviceError(device))) + ")");
  }
  // Robust: no arithmetic shortcuts, so that a line through a shared edge meets a triangle.
  rtcSetSceneFlags(impl->scene.get(), RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->scene.get(), RTC_BUILD_QUALITY_MEDIUM);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, sizeof(Vec3f), nv));
  auto* ib = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), nt));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    return internal_error("SurfaceTarget: Embree could not allocate the mesh buffers");
  }
  for (std::uint32_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) vb[3 * v + std::uint32_t(k)] = mesh.positions[v][k];
  }
  for (std::size_t i = 0; i < nt; ++i) {
    for (int k = 0; k < 3; ++k) ib[3 * i + std::size_t(k)] = mesh.triangles[i][std::size_t(k)];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl->scene.get(), geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl->scene.get());
  if (const RTCError e = rtcGetDeviceError(device); e != RTC_ERROR_NONE) {
    return internal_error("SurfaceTarget: Embree could not build the scene (error " +
                          std::to_string(int(e)) + ")");
  }
  // Embree does not report its BVH size; about 64 bytes per triangle for its BVH4 of
  // triangle quadruples, plus the copied buffers.
  impl->bvh_bytes = nt * 64 + std::size_t(nv) * sizeof(Vec3f) + nt * 3 * sizeof(std::uint32_t);
  SurfaceTarget s;
  s.impl_ = std::move(impl);
  return s;
}

SurfaceHit SurfaceTarget::closest(const Vec3f& p, TriangleIndex hint) const {
  const Impl& m = *impl_;
  ClosestSearch s{&m, p};
  RTCPointQuery q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  q.time = 0;
  q.radius = std::numeric_limits<float>::infinity();
  if (hint.valid() && hint.value() < m.facets.size()) {
    // The hint's distance bounds the answer: the search starts from a small sphere. The answer
    // is the same as without it (the minimum over every triangle within the final radius).
    const Impl::Facet& f = m.facets[hint.value()];
    const Vec3f point = closest_on_triangle(p, f.a, f.b, f.c);
    s.take(hint.value(), point, (point - p).squaredNorm());
    q.radius = search_radius(s.best_d2);
  }
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(m.scene.get(), &q, &ctx, closest_callback, &s);
  if (s.best == std::numeric_limits<std::uint32_t>::max()) {
    // Embree keeps every triangle with finite corners (all of them here); a guard all the same.
    const Impl::Facet& f = m.facets[0];
    const Vec3f point = closest_on_triangle(p, f.a, f.b, f.c);
    s.take(0, point, (point - p).squaredNorm());
  }
  SurfaceHit best;
  best.point = s.point;
  best.triangle = TriangleIndex(s.best);
  best.distance = std::sqrt(s.best_d2);
  best.normal = m.facets[s.best].hit_normal;
  return best;
}

std::optional<float> SurfaceTarget::along(const Vec3f& p, const Vec3f& dir, float max_s) const {
  const Impl& m = *impl_;
  std::optional<float> best;
  for (const float sign : {1.0f, -1.0f}) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = p.x();
    rh.ray.org_y = p.y();
    rh.ray.org_z = p.z();
    rh.ray.dir_x = sign * dir.x();
    rh.ray.dir_y = sign * dir.y();
    rh.ray.dir_z = sign * dir.z();
    rh.ray.tnear = 0;
    // The backward ray only needs to beat the forward hit.
    rh.ray.tfar = best ? std::fabs(*best) : max_s;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m.scene.get(), &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    // Embree's ray kernels differ by instruction set; the offset is recomputed here from the
    // triangle it found, so that the encoder's output does not depend on the CPU.
    float s = sign * rh.ray.tfar;
    const Impl::Facet& f = m.facets[rh.hit.primID];
    if (float own = 0; line_triangle(p, dir, f.a, f.b, f.c, 1e-4f, own) && std::fabs(own) <= max_s)
      s = own;
    if (!best || std::fabs(s) < std::fabs(*best)) best = s;
  }
  return best;
}

std::size_t SurfaceTarget::vertex_count() const {
  return impl_->vertex_count;
}

std::size_t SurfaceTarget::memory_bytes() const {
  const Impl& m = *impl_;
  return m.facets.capacity() * sizeof(Impl::Facet) + m.vertex_normals.capacity() * sizeof(Vec3f) +
         m.bvh_bytes;
}

std::span<const Vec3f> SurfaceTarget::vertex_normals() const {
  return impl_->vertex_normals;
}

}  // namespace t3dv
