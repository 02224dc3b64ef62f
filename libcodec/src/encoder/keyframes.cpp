#include "keyframes.h"

#include <algorithm>
#include <array>
#include <cstring>

#include "keyframe_simplify.h"
#include "t3dv/container.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/fitting.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/residual.h"
#include "t3dv/io.h"

namespace t3dv::encoder_detail {

namespace {

bool starts_with(const std::vector<std::uint8_t>& b, std::initializer_list<std::uint8_t> sig) {
  return b.size() >= sig.size() && std::equal(sig.begin(), sig.end(), b.begin());
}

/// The triangles of one submesh as a mesh of their own, vertices and UVs renumbered in order of
/// first use, one material (id 0).
Mesh extract_submesh(const Mesh& m, std::uint32_t first, std::uint32_t count) {
  Mesh s;
  std::vector<std::uint32_t> vmap(m.positions.size(), ~0u), tmap(m.uvs.size(), ~0u);
  for (std::uint32_t t = first; t < first + count; ++t) {
    Triangle tri, uvt{};
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& v = vmap[m.triangles[t][k]];
      if (v == ~0u) {
        v = std::uint32_t(s.positions.size());
        s.positions.push_back(m.positions[m.triangles[t][k]]);
      }
      tri[k] = v;
      if (m.has_uvs()) {
        std::uint32_t& u = tmap[m.uv_triangles[t][k]];
        if (u == ~0u) {
          u = std::uint32_t(s.uvs.size());
          s.uvs.push_back(m.uvs[m.uv_triangles[t][k]]);
        }
        uvt[k] = u;
      }
    }
    s.triangles.push_back(tri);
    if (m.has_uvs()) s.uv_triangles.push_back(uvt);
  }
  s.materials.resize(1);
  s.submeshes.push_back({0, std::uint32_t(s.triangles.size()), MaterialIndex(0u)});
  return s;
}

/// Slots by decreasing weight (ties: smaller bone), unused slots pointing at bone 0: the same
/// deformation, but the id and weight planes of SKIN become mostly constant, which zstd codes in
/// almost nothing.
void canonicalize_slots(SkinBinding& b) {
  for (std::size_t v = 0; v < b.vertex_count(); ++v) {
    std::array<std::pair<std::uint16_t, std::uint16_t>, kMaxBonesPerVertex> s;
    for (int k = 0; k < kMaxBonesPerVertex; ++k) s[k] = {b.weights[v][k], b.bones[v][k]};
    for (auto& x : s)
      if (x.first == 0) x.second = 0;
    std::sort(s.begin(), s.end(), [](const auto& a, const auto& c) {
      return a.first != c.first ? a.first > c.first : a.second < c.second;
    });
    for (int k = 0; k < kMaxBonesPerVertex; ++k) {
      b.weights[v][k] = s[k].first;
      b.bones[v][k] = s[k].second;
    }
  }
}

}  // namespace

/// The simplification bound of a keyframe, metres (EncoderOptions::keyframe_error_mm). Paper
/// mode takes the coarsest residual quality's bound: its frames are the skinned keyframes
/// alone, whose fit error (a millimetre or more on average) dwarfs a finer bound, and a mode
/// below q1 on the rate–distortion curve has no use for keyframes finer than q1's. (Half of
/// Draco's position step, ~0.45 mm, cost paper mode twice the bytes for 0.0–1.1 dB on five
/// captures, bench/README.md.)
double keyframe_simplify_error(const EncoderOptions& o) {
  if (o.keyframe_error_mm >= 0) return o.keyframe_error_mm / 1000.0;
  return residual_step_mm(std::max(o.quality, 1)) / 2.0 / 1000.0;
}

Result<std::uint32_t> TextureTable::add(const std::string& path) {
  for (std::size_t i = 0; i < paths_.size(); ++i)
    if (paths_[i] == path) return path_ordinal_[i];
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, read_file_bytes(path, 1ull << 30));
  TextureChunk t;
  // Every texture is decoded whole before it is stored: a truncated PNG or a file of random
  // bytes must fail the encode, not a player. PNG and JPEG are stored as read.
  Result<Image> img = decode_image(bytes);
  if (starts_with(bytes, {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A})) {
    t.format = format::kTextureFormatPng;
  } else if (starts_with(bytes, {0xFF, 0xD8, 0xFF})) {
    t.format = format::kTextureFormatJpeg;
  } else {
    // Another format OpenImageIO reads: stored as PNG (lossless).
    img = read_image(path);
    if (img.ok()) {
      T3DV_ASSIGN_OR_RETURN(bytes, encode_image(*img, "png"));
    }
    t.format = format::kTextureFormatPng;
  }
  if (!img.ok()) {
    const std::string why = img.status().message();
    const std::string prefix = "image in memory: ";
    return Status(
        img.status().code(),
        path + ": texture cannot be decoded: " +
            (why.compare(0, prefix.size(), prefix) == 0 ? why.substr(prefix.size()) : why));
  }
  t.width = std::uint32_t(img->width);
  t.height = std::uint32_t(img->height);
  if (t.width > format::BaselineProfile::max_texture_width ||
      t.height > format::BaselineProfile::max_texture_height)
    return limit_exceeded(path + ": texture of " + std::to_string(t.width) + "x" +
                          std::to_string(t.height) + " pixels, over the baseline profile's " +
                          std::to_string(format::BaselineProfile::max_texture_width) + "x" +
                          std::to_string(format::BaselineProfile::max_texture_height));
  const std::uint64_t h = xxh3_64(bytes);
  std::uint32_t ordinal = std::uint32_t(payloads_.size());
  for (std::size_t i = 0; i < payloads_.size(); ++i) {
    const auto& p = payloads_[i];
    if (hashes_[i] == h && p.size() == bytes.size() + format::kTexturePrefixBytes &&
        std::equal(bytes.begin(), bytes.end(), p.begin() + format::kTexturePrefixBytes)) {
      ordinal = std::uint32_t(i);
      break;
    }
  }
  if (ordinal == payloads_.size()) {
    t.image = bytes;
    payloads_.push_back(encode_texture_chunk(t));
    hashes_.push_back(h);
    image_bytes_ += bytes.size();
  }
  paths_.push_back(path);
  path_ordinal_.push_back(ordinal);
  return ordinal;
}

std::vector<FrameIndex> central_frames(const Dictionary& dict,
                                       const std::vector<const ReebGraph*>& graphs) {
  std::vector<std::vector<FrameIndex>> members(dict.class_count());
  for (std::uint32_t f = 0; f < dict.frame_count(); ++f)
    members[dict.frame_class[f].value()].push_back(FrameIndex(f));
  std::vector<FrameIndex> out(dict.class_count());
  constexpr std::size_t kSample = 24;
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    const auto& m = members[c];
    std::vector<FrameIndex> s;
    if (m.size() <= kSample) {
      s = m;
    } else {
      for (std::size_t i = 0; i < kSample; ++i) s.push_back(m[i * (m.size() - 1) / (kSample - 1)]);
    }
    double best = 0;
    out[c] = s[0];
    for (std::size_t i = 0; i < s.size(); ++i) {
      double sum = 0;
      for (std::size_t j = 0; j < s.size(); ++j)
        if (i != j) sum += reeb_dissimilarity(*graphs[s[i].value()], *graphs[s[j].value()]);
      if (i == 0 || sum < best) {
        best = sum;
        out[c] = s[i];
      }
    }
  }
  return out;
}

Status bind_keyframe(EncodedKeyframe& kf, const Mesh& mesh, const ReebGraph& graph) {
  auto skin = build_skin_binding(kf.rest, mesh, graph);
  if (!skin.ok()) return skin.status().with_context("skin binding");
  kf.skin = std::move(skin).value();
  canonicalize_slots(kf.skin);
  T3DV_ASSIGN_OR_RETURN(kf.skin_payload, encode_skin_chunk(kf.skin));
  kf.rest_normals.resize(kf.rest.size());
  weld_normals(kf.rest, kf.triangles, kf.weld, kf.rest_normals);
  kf.adjacency = bone_adjacency(graph);
  std::vector<std::vector<std::uint32_t>> dominated(kf.skin.bone_count());
  for (std::uint32_t v = 0; v < kf.rest.size(); ++v) {
    if (kf.weld[v] != v) continue;
    int best = 0;
    for (int k = 1; k < kMaxBonesPerVertex; ++k)
      if (kf.skin.weights[v][k] > kf.skin.weights[v][best]) best = k;
    dominated[kf.skin.bones[v][best]].push_back(v);
  }
  kf.bone_samples.assign(dominated.size(), {});
  for (std::size_t b = 0; b < dominated.size(); ++b) {
    const auto& d = dominated[b];
    const std::size_t take = std::min<std::size_t>(32, d.size());
    for (std::size_t i = 0; i < take; ++i) kf.bone_samples[b].push_back(d[i * d.size() / take]);
  }
  // Every 16th weld root: enough to bound interpolation errors, cheap to skin.
  kf.sample.clear();
  for (std::uint32_t v = 0; v < kf.rest.size(); ++v)
    if (kf.weld[v] == v && v % 16 == 0) kf.sample.push_back(v);
  return {};
}

Result<PreparedKeyframe> prepare_keyframe(const Mesh& mesh, const std::string& mesh_path,
                                          const ReebGraph& graph, const EncoderOptions& options) {
  PreparedKeyframe prepared;
  prepared.mesh_path = mesh_path;
  EncodedKeyframe& kf = prepared.keyframe;
  KeyframeChunk& chunk = prepared.chunk;
  std::vector<std::vector<std::uint8_t>>& streams = prepared.draco_streams;
  std::vector<Submesh> subs = mesh.submeshes;
  if (subs.empty()) subs.push_back({0, std::uint32_t(mesh.triangle_count()), MaterialIndex()});
  KeyframeLimits limits;
  limits.material_count = 1;
  const EncoderAdvancedOptions& a = options.advanced;
  static_assert(
      KeyframeEncodeOptions{}.position_bits == EncoderAdvancedOptions{}.keyframe_position_bits &&
          KeyframeEncodeOptions{}.uv_bits == EncoderAdvancedOptions{}.keyframe_uv_bits &&
          KeyframeEncodeOptions{}.compression_level ==
              EncoderAdvancedOptions{}.keyframe_compression_level,
      "one set of Draco defaults: the keyframe codec's are the encoder's");
  const KeyframeEncodeOptions draco_options{a.keyframe_position_bits, a.keyframe_uv_bits,
                                            a.keyframe_compression_level};
  for (const Submesh& sm : subs) {
    if (sm.triangle_count == 0) continue;
    Mesh sub = extract_submesh(mesh, sm.first_triangle, sm.triangle_count);
    sub = simplify_keyframe_mesh(sub, keyframe_simplify_error(options));
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> draco,
                          encode_keyframe_mesh(sub, draco_options));
    // The decoder's view of it: what the skin binding and the fit must index.
    auto decoded = decode_keyframe_mesh(draco, limits);
    if (!decoded.ok()) return decoded.status().with_context(mesh_path + ": Draco round trip");
    SubmeshEntry e;
    e.vertex_count = std::uint32_t(decoded->vertex_count());
    e.triangle_count = std::uint32_t(decoded->triangle_count());
    std::string texture, material;
    if (sm.material.valid() && sm.material.value() < mesh.materials.size()) {
      const Material& mat = mesh.materials[sm.material.value()];
      for (int c = 0; c < 3; ++c) e.diffuse[c] = std::clamp(mat.diffuse[c], 0.0f, 1.0f);
      if (!mat.texture.empty()) texture = resolve_texture_path(mesh_path, mat.texture);
      material = mat.name;
    }
    prepared.texture_paths.push_back(std::move(texture));
    prepared.material_names.push_back(std::move(material));
    const std::uint32_t base = std::uint32_t(kf.rest.size());
    kf.rest.insert(kf.rest.end(), decoded->positions.begin(), decoded->positions.end());
    for (const Triangle& t : decoded->triangles)
      kf.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    streams.push_back(std::move(draco));
    chunk.submeshes.push_back(e);
  }
  if (chunk.submeshes.empty()) return invalid_argument(mesh_path + ": keyframe has no triangles");
  if (kf.rest.size() > format::BaselineProfile::max_vertices_per_keyframe)
    return limit_exceeded(mesh_path + ": " + std::to_string(kf.rest.size()) +
                          " keyframe vertices, over the baseline profile's " +
                          std::to_string(format::BaselineProfile::max_vertices_per_keyframe));
  for (std::size_t j = 0; j < streams.size(); ++j) chunk.submeshes[j].draco = streams[j];
  chunk.vertex_count = std::uint32_t(kf.rest.size());
  chunk.triangle_count = std::uint32_t(kf.triangles.size());
  kf.weld = weld_classes(kf.rest);
  if (uses_subdivision(options))
    kf.subdivision =
        std::make_shared<const SubdivisionTopology>(subdivision_topology(kf.triangles, kf.weld));

  T3DV_RETURN_IF_ERROR(bind_keyframe(kf, mesh, graph).with_context(mesh_path));
  return prepared;
}

Result<EncodedKeyframe> finish_keyframe(PreparedKeyframe prepared, TextureTable& textures) {
  for (std::size_t j = 0; j < prepared.chunk.submeshes.size(); ++j) {
    if (prepared.texture_paths[j].empty()) continue;
    auto t = textures.add(prepared.texture_paths[j]);
    if (!t.ok())
      return t.status().with_context(prepared.mesh_path + ": material " +
                                     prepared.material_names[j]);
    prepared.chunk.submeshes[j].texture = *t;
  }
  prepared.keyframe.kfrm = encode_keyframe_chunk(prepared.chunk);
  return std::move(prepared.keyframe);
}

Result<EncodedKeyframe> encode_keyframe(const Mesh& mesh, const std::string& mesh_path,
                                        const ReebGraph& graph, const EncoderOptions& options,
                                        TextureTable& textures) {
  T3DV_ASSIGN_OR_RETURN(PreparedKeyframe prepared,
                        prepare_keyframe(mesh, mesh_path, graph, options));
  return finish_keyframe(std::move(prepared), textures);
}

}  // namespace t3dv::encoder_detail
