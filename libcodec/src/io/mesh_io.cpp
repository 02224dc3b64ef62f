// Format dispatch by file extension.
#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {

Result<Mesh> read_mesh(const std::string& path, const MeshReadLimits& limits) {
  const std::string ext = io_detail::lower_extension(path);
  if (ext == ".obj") return read_obj(path, limits);
  if (ext == ".ply") return read_ply(path, limits);
  return unsupported(path + ": unknown mesh format (expected .obj or .ply)");
}

Status write_mesh(const Mesh& mesh, const std::string& path) {
  const std::string ext = io_detail::lower_extension(path);
  if (ext == ".obj") return write_obj(mesh, path);
  if (ext == ".ply") return write_ply(mesh, path, PlyEncoding::kBinaryLittleEndian);
  return unsupported(path + ": unknown mesh format (expected .obj or .ply)");
}

}  // namespace t3dv

namespace t3dv {

std::string resolve_texture_path(const std::string& mesh_path, const std::string& texture) {
  if (texture.empty()) return texture;
  return io_detail::resolve(io_detail::parent_dir(mesh_path), texture).string();
}

}  // namespace t3dv
