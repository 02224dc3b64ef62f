#include "t3dv/internal/keyframe_codec.h"

#include <algorithm>
#include <numeric>

#include "t3dv/codec_hooks.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {
namespace {

// Draco bitstream constants (draco/compression/config/compression_shared.h, version 2.2).
constexpr std::uint8_t kDracoMajor = 2, kDracoMinor = 2;
constexpr std::uint8_t kDracoTriangularMesh = 1;
constexpr std::uint8_t kDracoEdgebreaker = 1;
constexpr std::uint8_t kTraversalStandard = 0, kTraversalValence = 2;
constexpr std::size_t kDracoHeaderBytes = 11;  // "DRACO", major, minor, type, method, flags u16

/// Draco's varints: unsigned LEB128 of at most 5 bytes holding a 32-bit value.
bool read_varint_u32(std::span<const std::uint8_t> bytes, std::size_t& pos, std::uint32_t& out) {
  std::uint64_t value = 0;
  if (byte_codec::read_varint(bytes, pos, 5, value) != byte_codec::VarintRead::kOk ||
      value > 0xffffffffu)
    return false;
  out = std::uint32_t(value);
  return true;
}

std::string at(std::size_t offset, const std::string& what) {
  return "keyframe bitstream: byte " + std::to_string(offset) + ": " + what;
}

}  // namespace

Result<DracoPrefix> parse_draco_prefix(std::span<const std::uint8_t> bytes,
                                       const KeyframeLimits& limits) {
  if (bytes.size() < kDracoHeaderBytes + 3) {
    return corrupt(at(0, "truncated Draco header (" + std::to_string(bytes.size()) + " bytes)"));
  }
  if (!std::equal(bytes.begin(), bytes.begin() + 5, "DRACO")) {
    return corrupt(at(0, "missing DRACO magic"));
  }
  DracoPrefix p;
  p.version_major = bytes[5];
  p.version_minor = bytes[6];
  if (p.version_major != kDracoMajor || p.version_minor != kDracoMinor) {
    return unsupported(at(5, "Draco bitstream version " + std::to_string(p.version_major) + "." +
                                 std::to_string(p.version_minor) + " (2.2 required)"));
  }
  if (bytes[7] != kDracoTriangularMesh) return unsupported(at(7, "not a Draco triangle mesh"));
  if (bytes[8] != kDracoEdgebreaker) return unsupported(at(8, "not Edgebreaker-coded"));
  const std::uint16_t flags = byte_codec::load_u16(bytes.data() + 9);
  if (flags != 0) return unsupported(at(9, "Draco header flags (metadata) not allowed"));
  const std::uint8_t traversal = bytes[11];
  if (traversal != kTraversalStandard && traversal != kTraversalValence) {
    return unsupported(at(11, "Edgebreaker traversal " + std::to_string(traversal)));
  }
  std::size_t pos = 12;
  if (!read_varint_u32(bytes, pos, p.encoded_vertices)) return corrupt(at(pos, "bad vertex count"));
  if (!read_varint_u32(bytes, pos, p.faces)) return corrupt(at(pos, "bad face count"));
  if (p.faces == 0) return corrupt(at(pos, "keyframe has no faces"));
  if (p.faces > limits.max_triangles) {
    return limit_exceeded(
        at(pos, std::to_string(p.faces) + " faces, limit " + std::to_string(limits.max_triangles)));
  }
  if (p.encoded_vertices > limits.max_vertices || p.encoded_vertices > 3ull * p.faces) {
    return limit_exceeded(at(pos, std::to_string(p.encoded_vertices) + " vertices, limit " +
                                      std::to_string(limits.max_vertices)));
  }
  return p;
}

Result<Mesh> decode_keyframe_mesh(std::span<const std::uint8_t> bytes,
                                  const KeyframeLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(const DracoPrefix prefix, parse_draco_prefix(bytes, limits));
  DracoMeshData dm;
  T3DV_RETURN_IF_ERROR(codec_hooks().draco_decode(bytes, dm));
  const std::uint32_t np = dm.point_count;
  const std::uint64_t nf = dm.faces.size() / 3;
  if (np == 0 || np > limits.max_vertices || nf != prefix.faces || dm.faces.size() % 3 != 0 ||
      dm.positions.size() != std::size_t(np) * 3 || dm.materials.size() != np ||
      (!dm.uvs.empty() && dm.uvs.size() != std::size_t(np) * 2)) {
    return corrupt("keyframe bitstream: decoded " + std::to_string(np) + " points and " +
                   std::to_string(nf) + " faces (header: " + std::to_string(prefix.faces) +
                   " faces)");
  }
  const bool uv = !dm.uvs.empty();
  Mesh mesh;
  mesh.positions.resize(np);
  if (uv) mesh.uvs.resize(np);
  for (std::uint32_t p = 0; p < np; ++p) {
    const float* xyz = &dm.positions[3 * std::size_t(p)];
    mesh.positions[p] = Vec3f(xyz[0], xyz[1], xyz[2]);
    if (uv) mesh.uvs[p] = Vec2f(dm.uvs[2 * std::size_t(p)], dm.uvs[2 * std::size_t(p) + 1]);
    const std::uint16_t m = dm.materials[p];
    if (m >= limits.material_count) {
      return corrupt("keyframe bitstream: point " + std::to_string(p) + " has material " +
                     std::to_string(m) + " of " + std::to_string(limits.material_count));
    }
  }
  const std::vector<std::uint16_t>& point_material = dm.materials;
  std::vector<Triangle> faces(nf);
  std::vector<std::uint16_t> face_material(nf);
  for (std::uint32_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t p = dm.faces[3 * std::size_t(f) + k];
      if (p >= np)
        return corrupt("keyframe bitstream: face " + std::to_string(f) + " out of range");
      faces[f][k] = p;
    }
    face_material[f] = point_material[faces[f][0]];
  }
  std::vector<std::uint32_t> order(nf);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return face_material[a] < face_material[b];
  });
  mesh.triangles.reserve(nf);
  for (std::uint32_t i = 0; i < nf; ++i) {
    const std::uint32_t f = order[i];
    mesh.triangles.push_back(faces[f]);
    if (mesh.submeshes.empty() || mesh.submeshes.back().material.value() != face_material[f]) {
      mesh.submeshes.push_back({i, 0, MaterialIndex(face_material[f])});
    }
    ++mesh.submeshes.back().triangle_count;
  }
  if (uv) mesh.uv_triangles = mesh.triangles;
  // Material slots up to the highest id used; names and textures come from the container.
  mesh.materials.resize(std::size_t(mesh.submeshes.back().material.value()) + 1);
  auto valid = validate_mesh(mesh, "keyframe bitstream");
  if (!valid.ok()) return valid.status();
  return mesh;
}

}  // namespace t3dv
