// Helpers shared by the I/O tests: a self-deleting temporary directory, file writing, bitwise
// mesh comparison and a textured two-material test mesh.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "shapes.h"
#include "t3dv/io.h"

namespace t3dv::test {

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("t3dv_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

template <typename V>
bool bitwise_equal(const std::vector<V>& a, const std::vector<V>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].data(), b[i].data(), sizeof(typename V::Scalar) * V::SizeAtCompileTime))
      return false;
  }
  return true;
}

/// Exact equality of everything an OBJ round trip preserves.
inline void expect_same_mesh(const Mesh& a, const Mesh& b) {
  EXPECT_TRUE(bitwise_equal(a.positions, b.positions));
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_TRUE(bitwise_equal(a.uvs, b.uvs));
  EXPECT_EQ(a.uv_triangles, b.uv_triangles);
  EXPECT_TRUE(bitwise_equal(a.normals, b.normals));
  EXPECT_EQ(a.normal_triangles, b.normal_triangles);
  ASSERT_EQ(a.submeshes.size(), b.submeshes.size());
  for (std::size_t i = 0; i < a.submeshes.size(); ++i) {
    EXPECT_EQ(a.submeshes[i].first_triangle, b.submeshes[i].first_triangle);
    EXPECT_EQ(a.submeshes[i].triangle_count, b.submeshes[i].triangle_count);
    EXPECT_EQ(a.submeshes[i].material, b.submeshes[i].material);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
    EXPECT_EQ(a.materials[i].texture, b.materials[i].texture);
    EXPECT_EQ(a.materials[i].diffuse, b.materials[i].diffuse);
  }
}

/// A tiny valid PNG at `path` (so texture references resolve).
inline void write_tiny_png(const std::string& path, int w = 4, int h = 3) {
  Image img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.pixels.resize(std::size_t(w * h * 3));
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 37);
  ASSERT_TRUE(write_image(img, path).ok());
}

/// Sphere (UVs with a seam, per-vertex normals, awkward float values) plus a torus, as two
/// submeshes with two textured materials. Textures `a.png` / `b.png` are written into `dir`.
inline Mesh make_textured_pair(const TempDir& dir) {
  Mesh m = make_sphere(8, 12, 0.7f, Vec3f(0.1f, 1.0f / 3.0f, -2e-7f));
  const auto sphere_tris = std::uint32_t(m.triangles.size());
  Mesh torus = make_torus(10, 6, 1.0f, 0.25f, Vec3f(3.0f, 0.0f, 0.0f));
  // Give the torus per-corner UVs too so that append_mesh keeps the sphere's.
  for (const Triangle& t : torus.triangles) {
    Triangle uvt;
    for (int k = 0; k < 3; ++k) {
      uvt[k] = std::uint32_t(torus.uvs.size());
      const Vec3f& p = torus.positions[t[k]];
      torus.uvs.emplace_back(p.x() * 0.1f + 0.5f, p.z() * 0.1f + 0.5f);
    }
    torus.uv_triangles.push_back(uvt);
  }
  append_mesh(m, torus);
  for (const Vec3f& p : m.positions) m.normals.push_back(p.normalized());
  m.normal_triangles = m.triangles;
  m.materials = {Material{"skin", "a.png", Vec3f(0.8f, 0.6f, 0.5f)},
                 Material{"cloth", "b.png", Vec3f(0.1f, 0.2f, 0.3f)}};
  m.submeshes = {
      Submesh{0, sphere_tris, MaterialIndex(0)},
      Submesh{sphere_tris, std::uint32_t(m.triangles.size()) - sphere_tris, MaterialIndex(1)}};
  write_tiny_png(dir.file("a.png"));
  write_tiny_png(dir.file("b.png"));
  return m;
}

}  // namespace t3dv::test
