#include <gtest/gtest.h>

#include <limits>

#include "shapes.h"
#include "t3dv/mesh.h"

namespace t3dv {
namespace {

TEST(MeshTopology, BoxIsClosedGenusZero) {
  const Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 2, 3));
  ASSERT_TRUE(validate_mesh(m, "box").ok());
  const MeshTopology t = analyse_topology(m);
  ASSERT_EQ(t.components.size(), 1u);
  EXPECT_TRUE(t.closed_manifold());
  EXPECT_EQ(t.components[0].euler(), 2);
  EXPECT_EQ(t.total_genus(), 0);
}

TEST(MeshTopology, TorusHasGenusOne) {
  const Mesh m = test::make_torus(24, 12, 1.0f, 0.3f);
  const MeshTopology t = analyse_topology(m);
  ASSERT_EQ(t.components.size(), 1u);
  EXPECT_TRUE(t.closed_manifold());
  EXPECT_EQ(t.components[0].genus(), 1);
}

TEST(MeshTopology, SphereAndTorusAreTwoComponentsLargestFirst) {
  Mesh m = test::make_sphere(8, 12, 1.0f);
  test::append_mesh(m, test::make_torus(30, 16, 1.0f, 0.2f, Vec3f(5, 0, 0)));
  const MeshTopology t = analyse_topology(m);
  ASSERT_EQ(t.components.size(), 2u);
  EXPECT_EQ(t.components[0].genus(), 1);  // the torus has more triangles
  EXPECT_EQ(t.components[1].genus(), 0);
  EXPECT_EQ(t.total_genus(), 1);
  EXPECT_EQ(t.triangle_component.front(), 1u);
  EXPECT_EQ(t.triangle_component.back(), 0u);
}

TEST(MeshTopology, AFlippedTriangleIsMisoriented) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  EXPECT_EQ(analyse_topology(m).components[0].misoriented_edges, 0u);
  std::swap(m.triangles[4][1], m.triangles[4][2]);
  const MeshTopology t = analyse_topology(m);
  EXPECT_TRUE(t.components[0].closed());
  EXPECT_EQ(t.components[0].misoriented_edges, 3u);
  EXPECT_FALSE(t.closed_manifold());
}

TEST(MeshTopology, OpenSurfaceHasBoundaryAndNoGenus) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.triangles.pop_back();
  const MeshTopology t = analyse_topology(m);
  EXPECT_FALSE(t.closed_manifold());
  EXPECT_EQ(t.components[0].boundary_edges, 3u);
  EXPECT_EQ(t.components[0].genus(), -1);
}

TEST(MeshTopology, TwoBoxesSharingOneVertexAreNonManifold) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  Mesh b = test::make_box(Vec3f(1, 1, 1), Vec3f(2, 2, 2));
  test::append_mesh(m, b);
  // Weld vertex 7 of the first box (1,1,1) with vertex 0 of the second (also (1,1,1)).
  for (Triangle& t : m.triangles) {
    for (auto& i : t) {
      if (i == 8) i = 7;
    }
  }
  const MeshTopology t = analyse_topology(m);
  EXPECT_EQ(t.components.size(), 1u);
  EXPECT_EQ(t.non_manifold_vertices, 1u);
  EXPECT_EQ(t.unreferenced_vertices, 1u);
  EXPECT_FALSE(t.closed_manifold());
}

TEST(MeshValidation, RejectsOutOfRangeAndNonFinite) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.triangles[3][1] = 99;
  Result<MeshValidation> r = validate_mesh(m, "x.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("triangle 3"), std::string::npos);
  EXPECT_NE(r.status().message().find("99"), std::string::npos);

  m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.positions[5].y() = std::numeric_limits<float>::quiet_NaN();
  r = validate_mesh(m, "x.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("vertex 5"), std::string::npos);
}

TEST(MeshValidation, CountsDegenerateTrianglesWithoutFailing) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.triangles.push_back({0, 0, 1});
  m.positions.push_back(Vec3f(0.5f, 0, 0));
  m.triangles.push_back({0, 1, 8});  // collinear: zero area
  const Result<MeshValidation> r = validate_mesh(m, "x");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->degenerate_triangles, 2u);
}

TEST(MeshValidation, SubmeshesMustTileTheTriangles) {
  Mesh m = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.materials.push_back({"skin", "skin.png", Vec3f(1, 1, 1)});
  m.submeshes = {{0, 6, MaterialIndex(0)}, {6, 6, MaterialIndex::invalid()}};
  EXPECT_TRUE(validate_mesh(m, "x").ok());
  m.submeshes[1].first_triangle = 7;
  EXPECT_FALSE(validate_mesh(m, "x").ok());
  m.submeshes = {{0, 12, MaterialIndex(3)}};
  EXPECT_FALSE(validate_mesh(m, "x").ok());
  m.submeshes = {{0, 11, MaterialIndex(0)}};
  EXPECT_FALSE(validate_mesh(m, "x").ok());
}

TEST(MeshValidation, UvTableMustMatchTriangles) {
  Mesh m = test::make_sphere(6, 8, 1.0f);
  EXPECT_TRUE(validate_mesh(m, "s").ok());
  m.uv_triangles.pop_back();
  EXPECT_FALSE(validate_mesh(m, "s").ok());
}

TEST(Bounds, BoxBounds) {
  const Bounds b = bounding_box(test::make_box(Vec3f(-1, 0, 2), Vec3f(1, 3, 4)));
  EXPECT_EQ(b.min, Vec3f(-1, 0, 2));
  EXPECT_EQ(b.max, Vec3f(1, 3, 4));
  EXPECT_TRUE(bounding_box(Mesh{}).empty());
}

}  // namespace
}  // namespace t3dv
