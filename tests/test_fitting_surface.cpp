// SurfaceTarget: closest points and line crossings against shapes with known distances.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shapes.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {
namespace {

TEST(SurfaceTarget, ClosestOnSphereMatchesRadialDistance) {
  const float r = 0.5f;
  const Mesh sphere = test::make_sphere(48, 96, r);
  auto target = SurfaceTarget::build(sphere);
  ASSERT_TRUE(target.ok()) << target.status().to_string();
  EXPECT_EQ(target->vertex_count(), sphere.vertex_count());
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1), off(-0.02f, 0.02f);
  // The mesh's facets sit at most r (1 − cos(π/48)) ≈ 1.1 mm inside the true sphere (the
  // stack spacing is the coarser one).
  const float sag = r * (1 - std::cos(3.14159265f / 48)) + 1e-5f;
  for (int i = 0; i < 500; ++i) {
    Vec3f d(u(rng), u(rng), u(rng));
    if (d.norm() < 0.1f) continue;
    d.normalize();
    const float o = off(rng);
    const Vec3f p = d * (r + o);
    const SurfaceHit h = target->closest(p);
    ASSERT_TRUE(h.triangle.valid());
    EXPECT_NEAR(h.distance, std::fabs(o), sag + 1e-4f) << i;
    EXPECT_NEAR((h.point - p).norm(), h.distance, 1e-6f);
    EXPECT_LE(h.point.norm(), r + 1e-5f);    // on a chordal triangle
    EXPECT_GT(h.normal.dot(d), 0.99f) << i;  // outward triangle normal
    EXPECT_NEAR(h.normal.norm(), 1.0f, 1e-5f);
  }
}

TEST(SurfaceTarget, ClosestOnBoxFaceIsExact) {
  const Mesh box = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 1));
  auto target = SurfaceTarget::build(box);
  ASSERT_TRUE(target.ok());
  const SurfaceHit h = target->closest(Vec3f(0.3f, 0.2f, 1.25f));
  EXPECT_NEAR(h.distance, 0.25f, 1e-6f);
  EXPECT_NEAR(h.point.z(), 1.0f, 1e-6f);
  EXPECT_NEAR(h.normal.z(), 1.0f, 1e-6f);
  const SurfaceHit in = target->closest(Vec3f(0.1f, 0.0f, 0.9f));  // inside, near +z
  EXPECT_NEAR(in.distance, 0.1f, 1e-6f);
}

TEST(SurfaceTarget, ClosestDoesNotDependOnTheHint) {
  // A hint only narrows the search: any hint, good, bad or invalid, gives the same answer,
  // also for points equidistant from several triangles (the box's centre planes and edges).
  const Mesh sphere = test::make_sphere(32, 64, 0.5f);
  const Mesh box = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 1));
  for (const Mesh* mesh : {&sphere, &box}) {
    auto target = SurfaceTarget::build(*mesh);
    ASSERT_TRUE(target.ok());
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.3f, 1.3f);
    std::uniform_int_distribution<std::uint32_t> tri(0, std::uint32_t(mesh->triangles.size()) - 1);
    std::vector<Vec3f> points;
    for (int i = 0; i < 400; ++i) points.push_back(Vec3f(u(rng), u(rng), u(rng)));
    for (float a : {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}) {
      points.push_back(Vec3f(a, 0, 0));
      points.push_back(Vec3f(a, a, 1.2f));
      points.push_back(Vec3f(1.1f, a, 1.1f));
    }
    for (const Vec3f& p : points) {
      const SurfaceHit plain = target->closest(p);
      for (TriangleIndex hint : {TriangleIndex(tri(rng)), plain.triangle, TriangleIndex(0),
                                 TriangleIndex(std::uint32_t(mesh->triangles.size()) + 5)}) {
        const SurfaceHit h = target->closest(p, hint);
        ASSERT_EQ(h.triangle, plain.triangle) << p.transpose();
        ASSERT_EQ(h.point, plain.point);
        ASSERT_EQ(h.distance, plain.distance);
      }
    }
  }
}

TEST(SurfaceTarget, AlongFindsTheCrossingOnBothSides) {
  const float r = 0.5f;
  const Mesh sphere = test::make_sphere(48, 96, r);
  auto target = SurfaceTarget::build(sphere);
  ASSERT_TRUE(target.ok());
  const float sag = r * (1 - std::cos(3.14159265f / 48)) + 1e-4f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1), off(-0.015f, 0.015f);
  int found = 0, tried = 0;
  for (int i = 0; i < 300; ++i) {
    Vec3f d(u(rng), u(rng), u(rng));
    if (d.norm() < 0.1f) continue;
    d.normalize();
    const float o = off(rng);
    const Vec3f p = d * (r + o);
    ++tried;
    const std::optional<float> s = target->along(p, d, 0.03f);
    if (!s) continue;
    ++found;
    // p + s·d lies on the mesh: s ≈ −o, the point within the chord sag of the sphere.
    EXPECT_NEAR(*s, -o, sag) << i;
    EXPECT_LT(target->closest(p + *s * d).distance, 1e-4f);
  }
  EXPECT_EQ(found, tried);
  // Out of reach: nothing within max_s.
  EXPECT_FALSE(target->along(Vec3f(0, 0, r + 0.02f), Vec3f::UnitZ(), 0.01f).has_value());
  // A tangent direction from a point off the surface never meets it near p.
  EXPECT_FALSE(target->along(Vec3f(0, 0, r + 0.02f), Vec3f::UnitX(), 0.01f).has_value());
}

TEST(SurfaceTarget, VertexNormalsAreRadialOnASphere) {
  const Mesh sphere = test::make_sphere(16, 32, 1.0f);
  const std::vector<Vec3f> n = vertex_normals(sphere);
  ASSERT_EQ(n.size(), sphere.vertex_count());
  for (std::size_t v = 0; v < n.size(); ++v) {
    EXPECT_GT(n[v].dot(sphere.positions[v].normalized()), 0.99f) << v;
  }
  auto target = SurfaceTarget::build(sphere);
  ASSERT_TRUE(target.ok());
  ASSERT_EQ(target->vertex_normals().size(), n.size());
  for (std::size_t v = 0; v < n.size(); ++v) EXPECT_EQ(target->vertex_normals()[v], n[v]);
}

TEST(SurfaceTarget, BadMeshesAreErrors) {
  EXPECT_EQ(SurfaceTarget::build(Mesh{}).status().code(), StatusCode::kInvalidArgument);
  Mesh points;
  points.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0)};
  EXPECT_EQ(SurfaceTarget::build(points).status().code(), StatusCode::kInvalidArgument);
  Mesh box = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  Mesh nan = box;
  nan.positions[3].y() = std::nanf("");
  EXPECT_EQ(SurfaceTarget::build(nan).status().code(), StatusCode::kInvalidArgument);
  Mesh bad = box;
  bad.triangles[2][1] = 99;
  EXPECT_EQ(SurfaceTarget::build(bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(SurfaceTarget, DegenerateTrianglesAndUnusedVerticesAreHandled) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.triangles.push_back({0, 0, 1});       // repeated vertex
  m.positions.push_back(Vec3f(5, 5, 5));  // unreferenced
  auto target = SurfaceTarget::build(m);
  ASSERT_TRUE(target.ok());
  const SurfaceHit h = target->closest(Vec3f(0.5f, 0.5f, -0.5f));
  EXPECT_NEAR(h.distance, 0.5f, 1e-6f);
  // Near the lone vertex: its nearest candidates include vertices with triangles, or it
  // falls back to the vertex itself; either way a finite answer.
  const SurfaceHit far = target->closest(Vec3f(5, 5, 5.1f));
  EXPECT_TRUE(std::isfinite(far.distance));
}

}  // namespace
}  // namespace t3dv
