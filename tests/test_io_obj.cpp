// OBJ + MTL reader/writer: exact round trips, the OBJ index forms, polygons, usemtl runs, and
// strict errors naming file and line.
#include <gtest/gtest.h>

#include "test_io_util.h"

namespace t3dv::test {
namespace {

Result<Mesh> read_text_obj(const TempDir& dir, const std::string& text,
                           const std::string& name = "m.obj") {
  write_text(dir.file(name), text);
  return read_obj(dir.file(name));
}

TEST(ObjIo, RoundTripIsBitExact) {
  TempDir dir;
  const Mesh m = make_textured_pair(dir);
  ASSERT_TRUE(write_obj(m, dir.file("pair.obj")).ok());
  EXPECT_NE(read_text(dir.file("pair.obj")).find("mtllib pair.mtl\n"), std::string::npos);
  auto r = read_obj(dir.file("pair.obj"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  expect_same_mesh(m, *r);
  // And through the extension dispatch.
  auto r2 = read_mesh(dir.file("pair.obj"));
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->triangles, m.triangles);
}

TEST(ObjIo, RoundTripWithoutAttributes) {
  TempDir dir;
  const Mesh box = make_box(Vec3f(-1, -2, -3), Vec3f(0.1f, 0.2f, 0.3f));
  ASSERT_TRUE(write_mesh(box, dir.file("box.obj")).ok());
  auto r = read_obj(dir.file("box.obj"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  expect_same_mesh(box, *r);
  EXPECT_FALSE(std::filesystem::exists(dir.file("box.mtl")));
}

TEST(ObjIo, MtlInAnotherDirectory) {
  TempDir dir;
  Mesh m = make_textured_pair(dir);
  std::filesystem::create_directories(dir.path() / "mat");
  ASSERT_TRUE(write_obj(m, dir.file("m.obj"), dir.file("mat/lib.mtl")).ok());
  EXPECT_NE(read_text(dir.file("m.obj")).find("mtllib mat/lib.mtl"), std::string::npos);
  // The MTL's texture paths are relative to the MTL: "a.png" would be mat/a.png, which does
  // not exist, so the reader must refuse it.
  auto r = read_obj(dir.file("m.obj"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("lib.mtl:"), std::string::npos) << r.status().message();
  // With the textures beside the MTL it reads, and the paths come back relative to the OBJ.
  write_tiny_png(dir.file("mat/a.png"));
  write_tiny_png(dir.file("mat/b.png"));
  auto r2 = read_obj(dir.file("m.obj"));
  ASSERT_TRUE(r2.ok()) << r2.status().to_string();
  EXPECT_EQ(r2->materials[0].texture, "mat/a.png");
}

TEST(ObjIo, IndexFormsPolygonsAndRelativeIndices) {
  TempDir dir;
  auto r = read_text_obj(dir,
                         "# quad and pentagon\n"
                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\n"
                         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 1\n"
                         "f 1/1 2/2 3/3 4/4\n"
                         "f -5/-5 -4/-4 -3/-3 -1/-1 -2/-2\n");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->triangles.size(), 2u + 3u);
  EXPECT_EQ(r->triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(r->triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(r->triangles[2], (Triangle{0, 1, 2}));
  EXPECT_EQ(r->triangles[3], (Triangle{0, 2, 4}));
  EXPECT_EQ(r->triangles[4], (Triangle{0, 4, 3}));
  EXPECT_EQ(r->uv_triangles, r->triangles);
  EXPECT_TRUE(r->submeshes.empty());

  auto n = read_text_obj(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  ASSERT_TRUE(n.ok()) << n.status().to_string();
  EXPECT_FALSE(n->has_uvs());
  EXPECT_EQ(n->normal_triangles[0], (Triangle{0, 0, 0}));

  auto full = read_text_obj(
      dir, "v 0 0 0 1\nv 1 0 0\nv 0 1 0 0.5 0.5 0.5\nvt 0.25\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\r\n");
  ASSERT_TRUE(full.ok()) << full.status().to_string();
  EXPECT_EQ(full->uvs[0], Vec2f(0.25f, 0.0f));
}

TEST(ObjIo, UsemtlRunsBecomeSubmeshes) {
  TempDir dir;
  write_tiny_png(dir.file("t.png"));
  write_text(dir.file("lib.mtl"),
             "newmtl red\nKd 1 0 0\nmap_Kd -s 1 1 1 -clamp on t.png\n\nnewmtl blue\nKd 0 0 1\n");
  auto r = read_text_obj(dir,
                         "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                         "f 1 2 3\n"  // before any usemtl
                         "usemtl blue\nf 1 2 3\nf 1 2 3\n"
                         "usemtl red\nf 1 2 3\nusemtl red\nf 3 2 1\n"
                         "usemtl blue\nf 1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->materials.size(), 2u);
  EXPECT_EQ(r->materials[0].name, "red");
  // A repeated mtllib is read once (else its materials would be defined twice).
  auto again = read_text_obj(dir,
                             "mtllib lib.mtl\nmtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                             "usemtl red\nf 1 2 3\n");
  ASSERT_TRUE(again.ok()) << again.status().to_string();
  EXPECT_EQ(again->materials.size(), 2u);
  EXPECT_EQ(r->materials[0].texture, "t.png");
  EXPECT_EQ(r->materials[0].diffuse, Vec3f(1, 0, 0));
  EXPECT_EQ(r->materials[1].texture, "");
  ASSERT_EQ(r->submeshes.size(), 4u);
  EXPECT_FALSE(r->submeshes[0].material.valid());
  EXPECT_EQ(r->submeshes[1].material, MaterialIndex(1));
  EXPECT_EQ(r->submeshes[1].triangle_count, 2u);
  EXPECT_EQ(r->submeshes[2].material, MaterialIndex(0));
  EXPECT_EQ(r->submeshes[2].first_triangle, 3u);
  EXPECT_EQ(r->submeshes[2].triangle_count, 2u);  // repeated usemtl red continues the run
  EXPECT_EQ(r->submeshes[3].first_triangle, 5u);
}

struct BadObj {
  const char* name;
  const char* text;
  StatusCode code;
  int line;
};

class ObjErrors : public ::testing::TestWithParam<BadObj> {};

TEST_P(ObjErrors, NamesFileAndLine) {
  TempDir dir;
  const BadObj& c = GetParam();
  auto r = read_text_obj(dir, c.text, "bad.obj");
  ASSERT_FALSE(r.ok()) << c.name;
  EXPECT_EQ(r.status().code(), c.code) << r.status().to_string();
  const std::string where = "bad.obj:" + std::to_string(c.line) + ":";
  EXPECT_NE(r.status().message().find(where), std::string::npos)
      << c.name << ": " << r.status().message();
}

const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

INSTANTIATE_TEST_SUITE_P(
    Strict, ObjErrors,
    ::testing::Values(
        BadObj{"empty", "", StatusCode::kParseError, 1},
        BadObj{"no faces", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", StatusCode::kParseError, 3},
        BadObj{"zero index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", StatusCode::kParseError, 4},
        BadObj{"out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", StatusCode::kCorrupt, 4},
        BadObj{"relative out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
               StatusCode::kCorrupt, 4},
        BadObj{"vt out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
               StatusCode::kCorrupt, 5},
        BadObj{"malformed number", "v 0 0 0\nv 1 0x 0\nv 0 1 0\nf 1 2 3\n", StatusCode::kParseError,
               2},
        BadObj{"malformed index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3a\n", StatusCode::kParseError,
               4},
        BadObj{"nan", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", StatusCode::kCorrupt, 2},
        BadObj{"inf", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", StatusCode::kCorrupt, 3},
        BadObj{"huge", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", StatusCode::kParseError, 2},
        BadObj{"two corners", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", StatusCode::kParseError, 4},
        BadObj{"mixed forms", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3\n",
               StatusCode::kParseError, 5},
        BadObj{"mixed faces", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n",
               StatusCode::kParseError, 6},
        BadObj{"forward reference", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", StatusCode::kCorrupt,
               3},
        BadObj{"too few coordinates", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", StatusCode::kParseError,
               1},
        BadObj{"unknown statement", "v 0 0 0\nv 1 0 0\nv 0 1 0\nfoo 1 2 3\nf 1 2 3\n",
               StatusCode::kParseError, 4},
        BadObj{"undefined material", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n",
               StatusCode::kParseError, 4},
        BadObj{"missing mtl", "mtllib nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
               StatusCode::kNotFound, 1},
        BadObj{"free form", "v 0 0 0\nv 1 0 0\nv 0 1 0\ncstype bspline\nf 1 2 3\n",
               StatusCode::kUnsupported, 4}),
    [](const auto& test_param) {
      std::string n = test_param.param.name;
      for (char& c : n) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return n;
    });

TEST(ObjIo, NulByteInMiddleIsReported) {
  // The string literal above stops at \0 for c_str users; check the real byte path too.
  TempDir dir;
  std::string text = std::string(kTri) + "f 1 2 3\n";
  text[10] = '\0';
  auto r = read_text_obj(dir, text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("m.obj:2:"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("binary"), std::string::npos);
}

TEST(ObjIo, MissingTextureNamesMtlAndLine) {
  TempDir dir;
  write_text(dir.file("lib.mtl"), "# materials\nnewmtl a\nKd 1 1 1\nmap_Kd gone.png\n");
  auto r = read_text_obj(dir, std::string("mtllib lib.mtl\n") + kTri + "usemtl a\nf 1 2 3\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("lib.mtl:4:"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("gone.png"), std::string::npos);
}

TEST(ObjIo, BadMtlLinesAreErrors) {
  TempDir dir;
  write_text(dir.file("lib.mtl"), "newmtl a\nKd 1 zz 1\n");
  auto r = read_text_obj(dir, std::string("mtllib lib.mtl\n") + kTri + "f 1 2 3\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("lib.mtl:2:"), std::string::npos) << r.status().message();
  write_text(dir.file("lib.mtl"), "Kd 1 1 1\n");
  r = read_text_obj(dir, std::string("mtllib lib.mtl\n") + kTri + "f 1 2 3\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("lib.mtl:1:"), std::string::npos) << r.status().message();
}

TEST(ObjIo, LimitsAreEnforced) {
  TempDir dir;
  write_text(dir.file("m.obj"), std::string(kTri) + "f 1 2 3\nf 1 2 3\n");
  MeshReadLimits lim;
  lim.max_vertices = 2;
  auto r = read_obj(dir.file("m.obj"), lim);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  lim = {};
  lim.max_triangles = 1;
  r = read_obj(dir.file("m.obj"), lim);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
}

TEST(ObjIo, MissingFileIsNotFound) {
  auto r = read_mesh("/nonexistent/dir/x.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  auto u = read_mesh("/tmp/x.stl");
  ASSERT_FALSE(u.ok());
  EXPECT_EQ(u.status().code(), StatusCode::kUnsupported);
}

TEST(ObjIo, WriterRejectsBadMaterialNames) {
  TempDir dir;
  Mesh m = make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  m.materials = {Material{"a", "", Vec3f(1, 1, 1)}, Material{"a", "", Vec3f(1, 1, 1)}};
  EXPECT_EQ(write_obj(m, dir.file("x.obj")).code(), StatusCode::kInvalidArgument);
  m.materials = {Material{"", "", Vec3f(1, 1, 1)}};
  EXPECT_EQ(write_obj(m, dir.file("x.obj")).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.obj")));
  Mesh broken = make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  broken.triangles[0][0] = 99;
  EXPECT_EQ(write_obj(broken, dir.file("y.obj")).code(), StatusCode::kCorrupt);
}

}  // namespace
}  // namespace t3dv::test
