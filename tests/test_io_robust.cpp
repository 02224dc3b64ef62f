// Every reader fed damaged input: each prefix of small valid files, random bytes, random bytes
// behind a valid-looking header. Nothing may crash (this binary also runs under ASan/UBSan),
// failures must name the file, and garbage must never read as a (possibly empty) mesh.
#include <gtest/gtest.h>

#include <random>

#include "test_io_util.h"

// OpenImageIO 2.4 loses the copy of an ImageInput's error message made inside
// ImageInput::geterror() on some failed PNG decodes (one small string per failure; seen only
// here, where hundreds of truncated PNGs are decoded). It is a library-internal leak, not ours:
// suppress exactly that frame for LeakSanitizer in this binary.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::ImageInput::geterror\n";
}

namespace t3dv::test {
namespace {

std::string small_textured_mesh(const TempDir& dir, const std::string& name,
                                std::optional<PlyEncoding> ply) {
  Mesh m = make_box(Vec3f(-0.5f, 0, 0.25f), Vec3f(0.5f, 1.75f, 1.0f / 3));
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    Triangle uvt;
    for (int k = 0; k < 3; ++k) {
      uvt[k] = std::uint32_t(m.uvs.size());
      m.uvs.emplace_back(float(t) / 12.0f, float(k) / 3.0f);
    }
    m.uv_triangles.push_back(uvt);
  }
  for (const Vec3f& p : m.positions) m.normals.push_back(p.normalized());
  m.normal_triangles = m.triangles;
  write_tiny_png(dir.file("tex.png"));
  m.materials = {Material{"m", "tex.png", Vec3f(1, 1, 1)}};
  m.submeshes = {Submesh{0, std::uint32_t(m.triangles.size()), MaterialIndex(0)}};
  const std::string path = dir.file(name);
  const Status st = ply ? write_ply(m, path, *ply) : write_obj(m, path);
  EXPECT_TRUE(st.ok()) << st.to_string();
  return read_text(path);
}

/// Reads every prefix of `full` written as `name`; returns how many prefixes read successfully.
/// Prefixes shorter than `must_fail_below` must fail.
void check_prefixes(const TempDir& dir, const std::string& name, const std::string& full,
                    std::size_t must_fail_below) {
  const std::string path = dir.file(name);
  std::size_t ok = 0;
  for (std::size_t n = 0; n < full.size(); ++n) {
    write_text(path, full.substr(0, n));
    auto r = read_mesh(path);
    if (r.ok()) {
      ++ok;
      EXPECT_GE(n, must_fail_below) << name << ": prefix of " << n << " bytes read as a mesh";
      EXPECT_GT(r->triangle_count(), 0u);
    } else {
      EXPECT_NE(r.status().message().find(name), std::string::npos) << r.status().message();
    }
  }
  write_text(path, full);
  EXPECT_TRUE(read_mesh(path).ok());
}

TEST(IoRobustness, EveryObjPrefix) {
  TempDir dir;
  const std::string full = small_textured_mesh(dir, "m.obj", std::nullopt);
  check_prefixes(dir, "m.obj", full, full.find("\nf ") + 1);
}

TEST(IoRobustness, EveryAsciiPlyPrefix) {
  TempDir dir;
  const std::string full = small_textured_mesh(dir, "m.ply", PlyEncoding::kAscii);
  // Only a cut inside the last number of the last face can still be a valid file.
  check_prefixes(dir, "m.ply", full, full.rfind('\n', full.size() - 2) + 1);
}

TEST(IoRobustness, EveryBinaryPlyPrefix) {
  TempDir dir;
  for (PlyEncoding e : {PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian}) {
    const std::string full = small_textured_mesh(dir, "m.ply", e);
    check_prefixes(dir, "m.ply", full, full.size());
  }
}

std::string random_bytes(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = char(rng() & 0xff);
  return s;
}

/// Random printable text made of OBJ-ish tokens: the hard case (no NUL bytes to give it away).
std::string random_objish_text(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  static const char* const tokens[] = {"v",      "vt",  "vn",    "f",    "1",   "-1",
                                       "0",      "2/3", "1//2",  "0.5",  "nan", "#",
                                       "usemtl", "g",   "3/3/3", "1e40", "\n"};
  std::string s;
  while (s.size() < n) {
    s += tokens[rng() % std::size(tokens)];
    s += ' ';
  }
  return s;
}

TEST(IoRobustness, RandomBytesNeverParse) {
  TempDir dir;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const std::string junk = random_bytes(seed, 4096);
    for (const char* name : {"r.obj", "r.ply"}) {
      write_text(dir.file(name), junk);
      auto r = read_mesh(dir.file(name));
      ASSERT_FALSE(r.ok()) << name << " seed " << seed;
      EXPECT_NE(r.status().message().find(name), std::string::npos) << r.status().message();
    }
    // Behind valid PLY headers the data must fail too (count / index / trailing checks).
    for (const char* fmt : {"ascii", "binary_little_endian", "binary_big_endian"}) {
      write_text(dir.file("h.ply"), std::string("ply\nformat ") + fmt +
                                        " 1.0\nelement vertex 100\nproperty float x\n"
                                        "property float y\nproperty float z\nelement face 200\n"
                                        "property list uchar int vertex_indices\nend_header\n" +
                                        junk);
      auto r = read_mesh(dir.file("h.ply"));
      ASSERT_FALSE(r.ok()) << fmt << " seed " << seed;
      EXPECT_NE(r.status().message().find("h.ply"), std::string::npos);
    }
    write_text(dir.file("t.obj"), random_objish_text(seed, 4096));
    auto t = read_mesh(dir.file("t.obj"));
    EXPECT_FALSE(t.ok()) << "seed " << seed;
    // Captures: a random list file.
    write_text(dir.file("list.txt"), junk);
    EXPECT_FALSE(open_capture(dir.file("list.txt")).ok());
  }
}

/// Whether `s` is well-formed UTF-8 (checked by decoding each code point; an independent
/// oracle for the readers' message quoting).
bool is_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + std::size_t(n) > s.size()) return false;
    std::uint32_t cp = n == 1 ? c : c & (0x7Fu >> n);
    for (int k = 1; k < n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + std::size_t(k)]);
      if ((d >> 6) != 2) return false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    const std::uint32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += std::size_t(n);
  }
  return true;
}

TEST(IoRobustness, MessagesAboutBinaryFilesAreText) {
  // A first line of bytes >= 0x80 is no "binary data" (they may be UTF-8), so the reader
  // quotes it as an unknown statement: the quote must not copy invalid UTF-8 into the message.
  TempDir dir;
  write_text(dir.file("hi.obj"), "\xcf\xf5\xf9\xcb\xc2\x42\x2d\xb2\n");
  auto hi = read_mesh(dir.file("hi.obj"));
  ASSERT_FALSE(hi.ok());
  EXPECT_TRUE(is_utf8(hi.status().message())) << hi.status().message();
  EXPECT_NE(hi.status().message().find("'?????B-?'"), std::string::npos) << hi.status().message();
  // Valid UTF-8 is shown as it is.
  write_text(dir.file("u.obj"),
             "g\xc3\xa9"
             "ant 1\n");
  auto u = read_mesh(dir.file("u.obj"));
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.status().message().find("'g\xc3\xa9"
                                      "ant'"),
            std::string::npos)
      << u.status().message();
  for (std::uint32_t seed = 1; seed <= 300; ++seed) {
    const std::string junk = random_bytes(seed, 512);
    for (const char* name : {"r.obj", "r.ply"}) {
      write_text(dir.file(name), junk);
      auto r = read_mesh(dir.file(name));
      ASSERT_FALSE(r.ok());
      ASSERT_TRUE(is_utf8(r.status().message())) << name << " seed " << seed;
    }
  }
}

TEST(IoRobustness, RandomAndTruncatedImages) {
  TempDir dir;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    std::string junk = random_bytes(seed, 4096);
    auto d = decode_image(std::vector<std::uint8_t>(junk.begin(), junk.end()));
    EXPECT_FALSE(d.ok());
    // A PNG signature followed by garbage.
    junk.replace(0, 8, "\x89PNG\r\n\x1a\n");
    d = decode_image(std::vector<std::uint8_t>(junk.begin(), junk.end()));
    EXPECT_FALSE(d.ok());
    write_text(dir.file("junk.png"), junk);
    auto r = read_image(dir.file("junk.png"));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("junk.png"), std::string::npos) << r.status().message();
  }
  Image img;
  img.width = 37;
  img.height = 21;
  img.channels = 3;
  std::mt19937 rng(5);
  for (int i = 0; i < img.width * img.height * 3; ++i) img.pixels.push_back(std::uint8_t(rng()));
  auto png = encode_image(img, "png");
  ASSERT_TRUE(png.ok());
  // libpng does not insist on the final 12-byte IEND chunk once all pixel data is in.
  // (A stride, not every prefix: each failed decode costs ~0.2 s of OIIO set-up under ASan.)
  for (std::size_t n = 0; n + 12 < png->size(); n += 97) {
    auto d = decode_image(std::vector<std::uint8_t>(png->begin(), png->begin() + long(n)));
    EXPECT_FALSE(d.ok()) << "PNG prefix of " << n << " of " << png->size() << " bytes decoded";
  }
  auto jpg = encode_image(img, "jpg");
  ASSERT_TRUE(jpg.ok());
  for (std::size_t n = 0; n < jpg->size(); n += 97) {
    // Must not crash; libjpeg may pad a truncated scan, so success is allowed past the header.
    auto d = decode_image(std::vector<std::uint8_t>(jpg->begin(), jpg->begin() + long(n)));
    if (n < 100) {
      EXPECT_FALSE(d.ok()) << n;
    }
  }
}

}  // namespace
}  // namespace t3dv::test
