#include "compare_draco.h"

#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <tuple>

namespace t3dv::bench {

Result<std::vector<std::uint8_t>> draco_encode_frame(const Mesh& mesh,
                                                     const DracoFrameOptions& options) {
  if (mesh.triangles.empty()) return invalid_argument("frame has no triangles");
  const std::size_t nt = mesh.triangles.size();
  const bool uvs = mesh.has_uvs();
  // One Draco point per distinct (vertex, uv) corner, as Draco's OBJ loader makes them.
  struct Corner {
    std::uint32_t vertex, uv, corner;
  };
  std::vector<Corner> corners(nt * 3);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      corners[3 * t + k] = {mesh.triangles[t][k], uvs ? mesh.uv_triangles[t][k] : 0u,
                            std::uint32_t(3 * t + k)};
    }
  }
  std::sort(corners.begin(), corners.end(), [](const Corner& a, const Corner& b) {
    return std::tie(a.vertex, a.uv) < std::tie(b.vertex, b.uv);
  });
  std::vector<std::uint32_t> corner_point(nt * 3);
  std::vector<Corner> points;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Corner& c = corners[i];
    if (i == 0 || c.vertex != corners[i - 1].vertex || c.uv != corners[i - 1].uv) {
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
  auto add = [&](draco::GeometryAttribute::Type type, int comps, std::size_t values) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, std::int8_t(comps), draco::DT_FLOAT32, false, 4 * comps, 0);
    return dm.AddAttribute(ga, false, std::uint32_t(values));
  };
  const int pos_id = add(draco::GeometryAttribute::POSITION, 3, mesh.positions.size());
  draco::PointAttribute* pos = dm.attribute(pos_id);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    pos->SetAttributeValue(draco::AttributeValueIndex(std::uint32_t(v)), mesh.positions[v].data());
  }
  int uv_id = -1;
  draco::PointAttribute* uv = nullptr;
  if (uvs) {
    uv_id = add(draco::GeometryAttribute::TEX_COORD, 2, mesh.uvs.size());
    uv = dm.attribute(uv_id);
    for (std::size_t i = 0; i < mesh.uvs.size(); ++i) {
      uv->SetAttributeValue(draco::AttributeValueIndex(std::uint32_t(i)), mesh.uvs[i].data());
    }
  }
  for (std::size_t p = 0; p < points.size(); ++p) {
    const draco::PointIndex pi{std::uint32_t(p)};
    pos->SetPointMapEntry(pi, draco::AttributeValueIndex(points[p].vertex));
    if (uv) uv->SetPointMapEntry(pi, draco::AttributeValueIndex(points[p].uv));
  }
  draco::ExpertEncoder encoder(dm);
  encoder.SetAttributeQuantization(pos_id, options.qp);
  if (uv_id >= 0) encoder.SetAttributeQuantization(uv_id, options.qt);
  const int speed = 10 - options.cl;
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodeToBuffer(&buffer);
  if (!st.ok()) return internal_error(std::string("Draco encode failed: ") + st.error_msg());
  return std::vector<std::uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

Status draco_decode_frame(std::span<const std::uint8_t> bytes, Mesh& out) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return corrupt(std::string("Draco decode failed: ") + decoded.status().error_msg());
  }
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  const draco::PointAttribute* pos = dm->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* uv = dm->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD);
  if (!pos || pos->num_components() != 3) return corrupt("Draco stream has no positions");
  const std::uint32_t np = dm->num_points(), nf = dm->num_faces();
  out.positions.resize(np);
  out.uvs.resize(uv ? np : 0);
  for (std::uint32_t p = 0; p < np; ++p) {
    const draco::PointIndex pi(p);
    pos->ConvertValue<float, 3>(pos->mapped_index(pi), out.positions[p].data());
    if (uv) uv->ConvertValue<float, 2>(uv->mapped_index(pi), out.uvs[p].data());
  }
  out.triangles.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const auto& face = dm->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      if (face[k].value() >= np) return corrupt("Draco face index out of range");
      out.triangles[f][k] = face[k].value();
    }
  }
  if (uv) {
    out.uv_triangles = out.triangles;
  } else {
    out.uv_triangles.clear();
  }
  out.submeshes.clear();
  out.materials.clear();
  return Status();
}

}  // namespace t3dv::bench
