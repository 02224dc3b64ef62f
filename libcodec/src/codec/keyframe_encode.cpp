// The keyframe encoder (t3dv/internal/keyframe_codec.h): a mesh to a Draco Edgebreaker bitstream.
// Encoder side: part of t3dv::codec, not of the decoder library (keyframe_codec.cpp decodes).
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <tuple>

#include "t3dv/internal/keyframe_codec.h"

namespace t3dv {

Result<std::vector<std::uint8_t>> encode_keyframe_mesh(const Mesh& mesh,
                                                       const KeyframeEncodeOptions& options) {
  if (mesh.triangles.empty()) return invalid_argument("keyframe mesh has no triangles");
  if (options.position_bits < 1 || options.position_bits > 30 || options.uv_bits < 10 ||
      options.uv_bits > 30 || options.compression_level < 0 || options.compression_level > 10) {
    return invalid_argument("keyframe encode options out of range");
  }
  if (mesh.materials.size() > 65535) return invalid_argument("more than 65535 materials");
  const std::size_t nt = mesh.triangles.size();
  // Material id of every triangle (0 where the range has none).
  std::vector<std::uint16_t> face_material(nt, 0);
  for (const Submesh& s : mesh.submeshes) {
    const std::uint16_t m = s.material.valid() ? std::uint16_t(s.material.value()) : 0;
    std::fill(face_material.begin() + s.first_triangle,
              face_material.begin() + s.first_triangle + s.triangle_count, m);
  }
  // One Draco point per distinct (vertex, uv, material) corner.
  struct Corner {
    std::uint32_t vertex, uv, material, corner;
  };
  std::vector<Corner> corners(nt * 3);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      corners[3 * t + k] = {mesh.triangles[t][k], mesh.has_uvs() ? mesh.uv_triangles[t][k] : 0u,
                            face_material[t], std::uint32_t(3 * t + k)};
    }
  }
  std::sort(corners.begin(), corners.end(), [](const Corner& a, const Corner& b) {
    return std::tie(a.vertex, a.uv, a.material) < std::tie(b.vertex, b.uv, b.material);
  });
  std::vector<std::uint32_t> corner_point(nt * 3);
  std::vector<Corner> points;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Corner& c = corners[i];
    if (i == 0 || std::tie(c.vertex, c.uv, c.material) !=
                      std::tie(corners[i - 1].vertex, corners[i - 1].uv, corners[i - 1].material)) {
      points.push_back(c);
    }
    corner_point[c.corner] = std::uint32_t(points.size() - 1);
  }
  draco::Mesh dm;
  dm.set_num_points(std::uint32_t(points.size()));
  dm.SetNumFaces(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    draco::Mesh::Face f;
    for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(corner_point[3 * t + k]);
    dm.SetFace(draco::FaceIndex(std::uint32_t(t)), f);
  }
  auto add = [&](draco::GeometryAttribute::Type type, int comps, draco::DataType dt, int bytes,
                 std::size_t values) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, std::int8_t(comps), dt, false, std::int64_t(bytes) * comps, 0);
    const int id = dm.AddAttribute(ga, false, std::uint32_t(values));
    return id;
  };
  const int pos_id =
      add(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 4, mesh.positions.size());
  draco::PointAttribute* pos = dm.attribute(pos_id);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    pos->SetAttributeValue(draco::AttributeValueIndex(std::uint32_t(v)), mesh.positions[v].data());
  }
  int uv_id = -1;
  if (mesh.has_uvs()) {
    uv_id = add(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32, 4, mesh.uvs.size());
    draco::PointAttribute* uv = dm.attribute(uv_id);
    for (std::size_t i = 0; i < mesh.uvs.size(); ++i) {
      uv->SetAttributeValue(draco::AttributeValueIndex(std::uint32_t(i)), mesh.uvs[i].data());
    }
  }
  const std::size_t material_values = std::max<std::size_t>(1, mesh.materials.size());
  const int mat_id =
      add(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT16, 2, material_values);
  draco::PointAttribute* mat = dm.attribute(mat_id);
  for (std::size_t i = 0; i < material_values; ++i) {
    const std::uint16_t m = std::uint16_t(i);
    mat->SetAttributeValue(draco::AttributeValueIndex(std::uint32_t(i)), &m);
  }
  for (std::size_t p = 0; p < points.size(); ++p) {
    const draco::PointIndex pi{std::uint32_t(p)};
    pos->SetPointMapEntry(pi, draco::AttributeValueIndex(points[p].vertex));
    if (uv_id >= 0) {
      dm.attribute(uv_id)->SetPointMapEntry(pi, draco::AttributeValueIndex(points[p].uv));
    }
    mat->SetPointMapEntry(pi, draco::AttributeValueIndex(points[p].material));
  }
  draco::ExpertEncoder encoder(dm);
  encoder.SetAttributeQuantization(pos_id, options.position_bits);
  if (uv_id >= 0) encoder.SetAttributeQuantization(uv_id, options.uv_bits);
  const int speed = 10 - options.compression_level;
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodeToBuffer(&buffer);
  if (!st.ok()) return internal_error(std::string("Draco encode failed: ") + st.error_msg());
  return std::vector<std::uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

}  // namespace t3dv
