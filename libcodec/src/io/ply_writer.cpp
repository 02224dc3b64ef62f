// PLY writer (ascii, binary little/big endian). Floats are written as float32 (binary) or with
// std::to_chars' shortest round-trip form (ascii), so both read back bit-exactly.
#include <bit>
#include <cstring>
#include <string>

#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

using namespace io_detail;

class Out {
 public:
  Out(PlyEncoding enc, std::string& s) : enc_(enc), s_(s) {}
  void f32(float v) {
    if (enc_ == PlyEncoding::kAscii) {
      sep();
      append_float(s_, v);
      return;
    }
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void u32(std::uint32_t v) {
    if (enc_ == PlyEncoding::kAscii) {
      sep();
      append_uint(s_, v);
      return;
    }
    const bool big = enc_ == PlyEncoding::kBinaryBigEndian;
    for (int i = 0; i < 4; ++i) {
      const int shift = big ? 24 - 8 * i : 8 * i;
      s_ += char((v >> shift) & 0xff);
    }
  }
  void u8(std::uint8_t v) {
    if (enc_ == PlyEncoding::kAscii) {
      sep();
      append_uint(s_, v);
      return;
    }
    s_ += char(v);
  }
  void end_record() {
    if (enc_ == PlyEncoding::kAscii) s_ += '\n';
    first_ = true;
  }

 private:
  void sep() {
    if (!first_) s_ += ' ';
    first_ = false;
  }
  PlyEncoding enc_;
  std::string& s_;
  bool first_ = true;
};

}  // namespace

Status write_ply(const Mesh& mesh, const std::string& path, PlyEncoding encoding) {
  T3DV_RETURN_IF_ERROR(validate_mesh(mesh, path).status());
  // Per-vertex attributes are written as vertex properties only when they are indexed like the
  // positions; otherwise UVs go to a per-face texcoord list and normals are not written.
  const bool vertex_normals = mesh.has_normals() && mesh.normals.size() == mesh.positions.size() &&
                              mesh.normal_triangles == mesh.triangles;
  const bool vertex_uvs = mesh.has_uvs() && mesh.uvs.size() == mesh.positions.size() &&
                          mesh.uv_triangles == mesh.triangles;
  const bool face_uvs = mesh.has_uvs() && !vertex_uvs;
  std::string texture;
  for (const Material& m : mesh.materials) {
    if (!m.texture.empty()) {
      texture = m.texture;
      break;
    }
  }
  if (texture.find_first_of("\r\n") != std::string::npos) {
    return invalid_argument(path + ": texture path cannot be written in a PLY comment");
  }
  std::string s = "ply\nformat ";
  s += encoding == PlyEncoding::kAscii                ? "ascii"
       : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                      : "binary_big_endian";
  s += " 1.0\ncomment written by t3dv\n";
  if (!texture.empty()) s += "comment TextureFile " + texture + "\n";
  s += "element vertex " + std::to_string(mesh.positions.size()) +
       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (vertex_normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (vertex_uvs) s += "property float s\nproperty float t\n";
  s += "element face " + std::to_string(mesh.triangles.size()) +
       "\nproperty list uchar uint vertex_indices\n";
  if (face_uvs) s += "property list uchar float texcoord\n";
  s += "end_header\n";
  s.reserve(s.size() + mesh.positions.size() * (encoding == PlyEncoding::kAscii ? 80 : 32) +
            mesh.triangles.size() * (encoding == PlyEncoding::kAscii ? 100 : 40));
  Out out(encoding, s);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3f& p = mesh.positions[i];
    out.f32(p.x());
    out.f32(p.y());
    out.f32(p.z());
    if (vertex_normals) {
      out.f32(mesh.normals[i].x());
      out.f32(mesh.normals[i].y());
      out.f32(mesh.normals[i].z());
    }
    if (vertex_uvs) {
      out.f32(mesh.uvs[i].x());
      out.f32(mesh.uvs[i].y());
    }
    out.end_record();
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    out.u8(3);
    for (int k = 0; k < 3; ++k) out.u32(mesh.triangles[t][k]);
    if (face_uvs) {
      out.u8(6);
      for (int k = 0; k < 3; ++k) {
        const Vec2f& uv = mesh.uvs[mesh.uv_triangles[t][k]];
        out.f32(uv.x());
        out.f32(uv.y());
      }
    }
    out.end_record();
  }
  return write_file_atomic(path, s.data(), s.size());
}

}  // namespace t3dv
