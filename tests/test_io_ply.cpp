// PLY reader/writer: bit-exact round trips in the three encodings, property aliases, skipped
// elements, polygons, and strict header/data errors with line or byte positions.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "test_io_util.h"

namespace t3dv::test {
namespace {

const PlyEncoding kEncodings[] = {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian,
                                  PlyEncoding::kBinaryBigEndian};

class PlyRoundTrip : public ::testing::TestWithParam<PlyEncoding> {};

TEST_P(PlyRoundTrip, PerCornerUvsAndVertexNormalsAreExact) {
  TempDir dir;
  const Mesh m = make_textured_pair(dir);
  ASSERT_TRUE(write_ply(m, dir.file("m.ply"), GetParam()).ok());
  auto r = read_ply(dir.file("m.ply"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(bitwise_equal(m.positions, r->positions));
  EXPECT_EQ(m.triangles, r->triangles);
  EXPECT_TRUE(bitwise_equal(m.normals, r->normals));
  EXPECT_EQ(m.normal_triangles, r->normal_triangles);
  // Per-face texcoords: one UV per corner, same values.
  ASSERT_EQ(r->uv_triangles.size(), m.uv_triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec2f a = m.uvs[m.uv_triangles[t][k]];
      const Vec2f b = r->uvs[r->uv_triangles[t][k]];
      ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof a), 0) << "triangle " << t;
    }
  }
  // The first texture becomes the single material.
  ASSERT_EQ(r->materials.size(), 1u);
  EXPECT_EQ(r->materials[0].texture, "a.png");
  ASSERT_EQ(r->submeshes.size(), 1u);
  EXPECT_EQ(r->submeshes[0].triangle_count, m.triangles.size());
}

TEST_P(PlyRoundTrip, PerVertexUvsKeepTheirIndexing) {
  TempDir dir;
  Mesh m = make_torus(12, 8, 1.0f, 0.3f);
  for (const Vec3f& p : m.positions) m.uvs.emplace_back(p.x() / 7.0f, p.y() * 3.1f);
  m.uv_triangles = m.triangles;
  ASSERT_TRUE(write_ply(m, dir.file("t.ply"), GetParam()).ok());
  auto r = read_ply(dir.file("t.ply"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  expect_same_mesh(m, *r);
}

INSTANTIATE_TEST_SUITE_P(Encodings, PlyRoundTrip, ::testing::ValuesIn(kEncodings),
                         [](const auto& test_param) {
                           return test_param.param == PlyEncoding::kAscii ? std::string("ascii")
                                  : test_param.param == PlyEncoding::kBinaryLittleEndian
                                      ? std::string("binary_le")
                                      : std::string("binary_be");
                         });

TEST(PlyIo, WriteMeshDispatchIsBinaryLittleEndian) {
  TempDir dir;
  const Mesh box = make_box(Vec3f(0, 0, 0), Vec3f(1, 2, 3));
  ASSERT_TRUE(write_mesh(box, dir.file("b.ply")).ok());
  EXPECT_NE(read_text(dir.file("b.ply")).find("format binary_little_endian 1.0"),
            std::string::npos);
  auto r = read_mesh(dir.file("b.ply"));
  ASSERT_TRUE(r.ok());
  expect_same_mesh(box, *r);
}

TEST(PlyIo, AsciiAliasesPolygonsAndSkippedElements) {
  TempDir dir;
  write_text(dir.file("q.ply"),
             "ply\r\nformat ascii 1.0\ncomment anything\nobj_info x\n"
             "element vertex 5\nproperty float64 x\nproperty double y\nproperty float32 z\n"
             "property uint8 red\nproperty list uchar int junk\nproperty float texture_u\n"
             "property float texture_v\n"
             "element material 1\nproperty list ushort short names\nproperty char flag\n"
             "element face 2\nproperty list uint8 int32 vertex_index\nproperty int16 tag\n"
             "end_header\n"
             "0 0 0 255 2 7 7 0 0\n1 0 0 1 0 1 0\n1 1 0 2 1 5 1 1\n0 1 0 3 0 0 1\n"
             "0.5 2 0 4 0 0.5 2\n"
             "3 -1 -2 -3 -4\n"
             "4 0 1 2 3 1\n5 0 1 2 4 3 -1\n");
  auto r = read_ply(dir.file("q.ply"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->positions.size(), 5u);
  ASSERT_EQ(r->triangles.size(), 2u + 3u);
  EXPECT_EQ(r->triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(r->triangles[4], (Triangle{0, 4, 3}));
  EXPECT_EQ(r->uv_triangles, r->triangles);
  EXPECT_EQ(r->uvs[4], Vec2f(0.5f, 2.0f));
}

/// Writes a binary PLY by hand: vertex (x y z float, plus a skipped double and list), a skipped
/// element between vertex and face, then faces with a texcoord list.
std::string binary_ply(bool big) {
  std::string s = std::string("ply\nformat ") +
                  (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "property double quality\nproperty list uchar ushort extra\n"
                  "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
                  "element face 1\nproperty list uchar uint vertex_indices\n"
                  "property list uchar float texcoord\nend_header\n";
  auto put = [&](const void* p, std::size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
    s += b;
  };
  const float pos[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (const auto& v : pos) {
    for (float f : v) put(&f, 4);
    const double q = 0.25;
    put(&q, 8);
    s += char(2);
    const std::uint16_t e = 7;
    put(&e, 2);
    put(&e, 2);
  }
  const std::int32_t edge[2] = {0, 1};
  put(&edge[0], 4);
  put(&edge[1], 4);
  s += char(3);
  for (std::uint32_t i = 0; i < 3; ++i) put(&i, 4);
  s += char(6);
  for (int i = 0; i < 6; ++i) {
    const float f = float(i) / 8;
    put(&f, 4);
  }
  return s;
}

TEST(PlyIo, BinarySkipsUnknownPropertiesAndElements) {
  TempDir dir;
  for (bool big : {false, true}) {
    write_text(dir.file("b.ply"), binary_ply(big));
    auto r = read_ply(dir.file("b.ply"));
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(r->positions[1], Vec3f(1, 0, 0));
    EXPECT_EQ(r->triangles[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(r->uvs[2], Vec2f(4.0f / 8, 5.0f / 8));
  }
}

struct BadPly {
  const char* name;
  std::string text;
  StatusCode code;
  const char* where;  ///< expected position fragment after the file name
};

class PlyErrors : public ::testing::TestWithParam<BadPly> {};

TEST_P(PlyErrors, AreReportedWithPosition) {
  TempDir dir;
  const BadPly& c = GetParam();
  write_text(dir.file("bad.ply"), c.text);
  auto r = read_ply(dir.file("bad.ply"));
  ASSERT_FALSE(r.ok()) << c.name;
  EXPECT_EQ(r.status().code(), c.code) << r.status().to_string();
  EXPECT_NE(r.status().message().find(std::string("bad.ply") + c.where), std::string::npos)
      << c.name << ": " << r.status().message();
}

const std::string kHead =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
const std::string kVerts = "0 0 0\n1 0 0\n0 1 0\n";

std::string binary_header(const std::string& counts_vertex, const std::string& counts_face) {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + counts_vertex +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + counts_face +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

INSTANTIATE_TEST_SUITE_P(
    Strict, PlyErrors,
    ::testing::Values(
        BadPly{"empty", "", StatusCode::kParseError, ":1:"},
        BadPly{"not ply", "plx\nformat ascii 1.0\n", StatusCode::kParseError, ":1:"},
        BadPly{"bad format", "ply\nformat ascii 2.0\nend_header\n", StatusCode::kParseError, ":2:"},
        BadPly{"bad type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\n",
               StatusCode::kParseError, ":4:"},
        BadPly{"float list count",
               "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
               StatusCode::kParseError, ":4:"},
        BadPly{"property first", "ply\nformat ascii 1.0\nproperty float x\n",
               StatusCode::kParseError, ":3:"},
        BadPly{"no end_header", "ply\nformat ascii 1.0\nelement vertex 0\n",
               StatusCode::kParseError, ": PLY header"},
        BadPly{"unknown keyword", "ply\nformat ascii 1.0\nfoo\nend_header\n",
               StatusCode::kParseError, ":3:"},
        BadPly{"huge ascii count",
               "ply\nformat ascii 1.0\nelement vertex 4000000000\n"
               "property float x\nproperty float y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n",
               StatusCode::kParseError, ":3:"},
        BadPly{"huge binary count", binary_header("18446744073709551615", "1") + "xxxx",
               StatusCode::kParseError, ":3:"},
        BadPly{"huge face count", binary_header("3", "99999999999") + std::string(36, '\0'),
               StatusCode::kParseError, ":7:"},
        BadPly{"no faces", kHead.substr(0, kHead.find("element face")) + "end_header\n" + kVerts,
               StatusCode::kParseError, ":"},
        BadPly{"out of range", kHead + kVerts + "3 0 1 3\n", StatusCode::kCorrupt, ":13:"},
        BadPly{"negative index", kHead + kVerts + "3 0 -1 2\n", StatusCode::kCorrupt, ":13:"},
        BadPly{"two corners", kHead + kVerts + "2 0 1\n", StatusCode::kParseError, ":13:"},
        BadPly{"nan", kHead + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", StatusCode::kCorrupt, ":11:"},
        BadPly{"malformed", kHead + "0 0 0\n1 0.x 0\n0 1 0\n3 0 1 2\n", StatusCode::kParseError,
               ":11:"},
        BadPly{"int as float", kHead + kVerts + "3 0 1.0 2\n", StatusCode::kParseError, ":13:"},
        BadPly{"truncated ascii", kHead + kVerts + "3 0 1", StatusCode::kParseError, ":13:"},
        BadPly{"trailing ascii", kHead + kVerts + "3 0 1 2\n7\n", StatusCode::kParseError, ":14:"},
        BadPly{"truncated binary", binary_header("1", "1") + std::string(13, '\0'),
               StatusCode::kParseError, ": byte"},
        BadPly{"missing texture",
               "ply\nformat ascii 1.0\ncomment TextureFile nothere.png\n" + kHead.substr(21) +
                   kVerts + "3 0 1 2\n",
               StatusCode::kNotFound, ":3:"}),
    [](const auto& test_param) {
      std::string n = test_param.param.name;
      for (char& c : n) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return n;
    });

TEST(PlyIo, BinaryIndexErrorNamesByteOffset) {
  TempDir dir;
  std::string s = binary_header("3", "1");
  const std::size_t data = s.size();
  s += std::string(36, '\0');  // three vertices at the origin
  s += char(3);
  for (std::int32_t i : {0, 1, 5}) s.append(reinterpret_cast<const char*>(&i), 4);
  write_text(dir.file("b.ply"), s);
  auto r = read_ply(dir.file("b.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
  EXPECT_NE(r.status().message().find("byte " + std::to_string(data + 36)), std::string::npos)
      << r.status().message();
}

TEST(PlyIo, BinaryNanCoordinateIsCorrupt) {
  TempDir dir;
  std::string s = binary_header("3", "1");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, nan, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  s += char(3);
  for (std::int32_t i : {0, 1, 2}) s.append(reinterpret_cast<const char*>(&i), 4);
  write_text(dir.file("n.ply"), s);
  auto r = read_ply(dir.file("n.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
  EXPECT_NE(r.status().message().find("n.ply: byte"), std::string::npos) << r.status().message();
}

TEST(PlyIo, LimitsAreCheckedBeforeReading) {
  TempDir dir;
  const Mesh box = make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  ASSERT_TRUE(write_ply(box, dir.file("b.ply")).ok());
  MeshReadLimits lim;
  lim.max_vertices = 7;
  auto r = read_ply(dir.file("b.ply"), lim);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  lim = {};
  lim.max_triangles = 11;
  r = read_ply(dir.file("b.ply"), lim);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
}

}  // namespace
}  // namespace t3dv::test
