// OBJ + MTL writer. Numbers are written with std::to_chars' shortest round-trip form, so
// read_obj(write_obj(m)) reproduces positions, UVs and normals bit for bit, the corner tables
// index for index, and the materials and submeshes (see write_obj in io.h for the limits).
#include <filesystem>
#include <string>
#include <unordered_set>

#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace io_detail;

/// Material names must survive `newmtl NAME` / `usemtl NAME` (trimmed rest of the line).
Status check_material_names(const std::vector<Material>& materials, const std::string& path) {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const std::string& n = materials[i].name;
    if (n.empty() || trim(n) != n || n.find_first_of("\n\r") != std::string::npos ||
        find_binary_byte(n.data(), n.data() + n.size()) >= 0) {
      return invalid_argument(path + ": material " + std::to_string(i) + " name " + quote(n) +
                              " cannot be written (empty, surrounding blanks or control bytes)");
    }
    if (!seen.insert(n).second) {
      return invalid_argument(path + ": material name " + quote(n) + " used twice");
    }
    const std::string& t = materials[i].texture;
    if (t.find_first_of("\n\r") != std::string::npos || trim(t) != t) {
      return invalid_argument(path + ": texture path of material " + quote(n) +
                              " cannot be written");
    }
  }
  return {};
}

void append_corner(std::string& s, std::uint32_t v, const std::uint32_t* vt,
                   const std::uint32_t* vn) {
  append_uint(s, std::uint64_t(v) + 1);
  if (vt || vn) {
    s += '/';
    if (vt) append_uint(s, std::uint64_t(*vt) + 1);
    if (vn) {
      s += '/';
      append_uint(s, std::uint64_t(*vn) + 1);
    }
  }
}

}  // namespace

Status write_mtl(const std::vector<Material>& materials, const std::string& path) {
  T3DV_RETURN_IF_ERROR(check_material_names(materials, path));
  std::string s = "# written by t3dv\n";
  for (const Material& m : materials) {
    s += "newmtl " + m.name + "\nKd ";
    append_float(s, m.diffuse.x());
    s += ' ';
    append_float(s, m.diffuse.y());
    s += ' ';
    append_float(s, m.diffuse.z());
    s += '\n';
    if (!m.texture.empty()) s += "map_Kd " + m.texture + "\n";
    s += '\n';
  }
  return write_file_atomic(path, s.data(), s.size());
}

Status write_obj(const Mesh& mesh, const std::string& path, const std::string& mtl_path_in) {
  T3DV_RETURN_IF_ERROR(validate_mesh(mesh, path).status());
  std::string s;
  s.reserve(mesh.positions.size() * 36 + mesh.uvs.size() * 24 + mesh.normals.size() * 36 +
            mesh.triangles.size() * 40 + 256);
  s += "# written by t3dv\n";
  if (!mesh.materials.empty()) {
    T3DV_RETURN_IF_ERROR(check_material_names(mesh.materials, path));
    const std::string mtl_path =
        mtl_path_in.empty() ? fs::path(path).replace_extension(".mtl").string() : mtl_path_in;
    // Reference the MTL by name when it lies beside the OBJ, else relative to the OBJ's
    // directory (absolute when no relative path exists).
    std::error_code ec;
    const fs::path obj_dir = fs::absolute(parent_dir(path), ec).lexically_normal();
    const fs::path mtl_abs = fs::absolute(mtl_path, ec).lexically_normal();
    std::string ref = mtl_abs.lexically_relative(obj_dir).string();
    if (ref.empty()) ref = mtl_abs.string();
    T3DV_RETURN_IF_ERROR(write_mtl(mesh.materials, mtl_path));
    s += "mtllib " + ref + "\n";
  }
  for (const Vec3f& p : mesh.positions) {
    s += "v ";
    append_float(s, p.x());
    s += ' ';
    append_float(s, p.y());
    s += ' ';
    append_float(s, p.z());
    s += '\n';
  }
  for (const Vec2f& t : mesh.uvs) {
    s += "vt ";
    append_float(s, t.x());
    s += ' ';
    append_float(s, t.y());
    s += '\n';
  }
  for (const Vec3f& n : mesh.normals) {
    s += "vn ";
    append_float(s, n.x());
    s += ' ';
    append_float(s, n.y());
    s += ' ';
    append_float(s, n.z());
    s += '\n';
  }
  auto write_faces = [&](std::size_t first, std::size_t count) {
    for (std::size_t t = first; t < first + count; ++t) {
      s += 'f';
      for (int k = 0; k < 3; ++k) {
        s += ' ';
        append_corner(s, mesh.triangles[t][k], mesh.has_uvs() ? &mesh.uv_triangles[t][k] : nullptr,
                      mesh.has_normals() ? &mesh.normal_triangles[t][k] : nullptr);
      }
      s += '\n';
    }
  };
  if (mesh.submeshes.empty()) {
    write_faces(0, mesh.triangles.size());
  } else {
    // OBJ cannot switch back to "no material": a material-less submesh after a material one
    // continues the previous material when read back.
    for (const Submesh& sm : mesh.submeshes) {
      if (sm.material.valid()) s += "usemtl " + mesh.materials[sm.material.value()].name + "\n";
      write_faces(sm.first_triangle, sm.triangle_count);
    }
  }
  return write_file_atomic(path, s.data(), s.size());
}

}  // namespace t3dv
