// SynthCapture: the in-memory generator (script -> timeline -> body -> mesh -> UVs).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "capture_impl.h"
#include "mesher.h"
#include "rng.h"
#include "script.h"
#include "texture.h"

namespace t3dv {
namespace {

// Grid step giving ~30k triangles at the default target (calibrated on the built-in
// script); the triangle count scales as 1 / step^2.
constexpr double kSpacingAt30k = 0.0228;
constexpr double kVertexNoise = 0.0005;  // metres, standard deviation, along the normal

Status check_options(const SynthOptions& o) {
  if (o.frames < 1 || o.frames > 1'000'000) {
    return invalid_argument("synth: frames must be in 1 ... 1000000 (got " +
                            std::to_string(o.frames) + ")");
  }
  if (o.triangles < 500 || o.triangles > 2'000'000) {
    return invalid_argument("synth: triangles must be in 500 ... 2000000 (got " +
                            std::to_string(o.triangles) + ")");
  }
  if (!(o.fps > 0) || o.fps > 1000) return invalid_argument("synth: fps must be in (0, 1000]");
  return {};
}

// Approximately normal (sum of four uniforms), unit variance, from a hash.
double gaussish(std::uint64_t h) {
  double s = 0;
  for (int i = 0; i < 4; ++i) s += synth::unit_double(synth::mix64(h + std::uint64_t(i)));
  return (s - 2.0) * std::sqrt(3.0);
}

}  // namespace

std::vector<std::string> synth_action_names() {
  return synth::action_names();
}
const std::string& synth_default_script() {
  return synth::default_script_text();
}

Result<SynthCapture> SynthCapture::create(const SynthOptions& options) {
  T3DV_RETURN_IF_ERROR(check_options(options));
  std::string text = synth::default_script_text();
  std::string name = "<built-in script>";
  if (!options.script_path.empty()) {
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes,
                          read_file_bytes(options.script_path, 1u << 20));
    text.assign(bytes.begin(), bytes.end());
    name = options.script_path;
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<synth::ScriptEntry> script, synth::parse_script(text, name));
  script = synth::shuffle_script(std::move(script), options.seed);
  std::vector<synth::TimedSegment> timed =
      synth::layout_script(script, options.frames, options.fps);
  auto impl = std::make_shared<Impl>(Impl{options, synth::Timeline(timed, options.fps), {}, {}});
  impl->frame_segment.resize(options.frames);
  for (std::size_t k = 0; k < timed.size(); ++k) {
    const synth::ActionInfo& info = synth::action_info(timed[k].entry.action);
    impl->segments.push_back(SynthSegment{info.name, timed[k].first, timed[k].last, info.hold});
    for (std::uint32_t f = timed[k].first; f <= timed[k].last; ++f) {
      impl->frame_segment[f] = std::uint32_t(k);
    }
  }
  impl->spacing = kSpacingAt30k * std::sqrt(30000.0 / options.triangles);
  impl->name_digits = std::max(5, int(std::to_string(options.frames - 1).size()));
  SynthCapture c;
  c.impl_ = std::move(impl);
  return c;
}

const SynthOptions& SynthCapture::options() const {
  return impl_->options;
}
std::uint32_t SynthCapture::frame_count() const {
  return impl_->options.frames;
}
double SynthCapture::fps() const {
  return impl_->options.fps;
}
const std::string& SynthCapture::label(FrameIndex f) const {
  return impl_->segments[impl_->frame_segment[f.value()]].action;
}
const std::vector<SynthSegment>& SynthCapture::segments() const {
  return impl_->segments;
}

std::vector<std::string> SynthCapture::joint_names() const {
  std::vector<std::string> out;
  for (int j = 0; j < synth::kJointCount; ++j) out.emplace_back(synth::joint_name(j));
  return out;
}

Result<std::vector<Vec3f>> SynthCapture::joints(FrameIndex f) const {
  if (!f.valid() || f.value() >= frame_count()) {
    return invalid_argument("synth: frame " + std::to_string(f.value()) + " out of range");
  }
  const synth::BodyState st = impl_->timeline.state(f.value() / fps());
  std::vector<Vec3f> out;
  for (const synth::Vec3& j : st.skeleton.joint) out.push_back(j.cast<float>());
  return out;
}

std::string SynthCapture::frame_file_name(FrameIndex f) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "frame_%0*u.obj", impl_->name_digits, f.value());
  return buf;
}

std::string SynthCapture::texture_file_name(FrameIndex f) const {
  if (!impl_->options.per_frame_atlas) return "texture.png";
  char buf[64];
  std::snprintf(buf, sizeof buf, "texture_%0*u.png", impl_->name_digits, f.value());
  return buf;
}

Result<SynthFrame> SynthCapture::frame(FrameIndex f) const {
  if (!f.valid() || f.value() >= frame_count()) {
    return invalid_argument("synth: frame " + std::to_string(f.value()) + " out of range");
  }
  const SynthOptions& o = impl_->options;
  const synth::BodyState st = impl_->timeline.state(f.value() / o.fps);
  std::vector<synth::Primitive> prims = synth::body_primitives(st.pose, st.skeleton, st.extras);
  synth::MesherOptions mo;
  mo.spacing = impl_->spacing;
  // A coarse grid cannot resolve limbs thinner than about one cell: they would break into
  // floating pieces. Like a coarse reconstruction, fatten them instead (no effect at the
  // default size, where the thinnest radius is > 1 cell).
  const double min_radius = 0.75 * mo.spacing;
  for (synth::Primitive& p : prims) {
    if (p.kind != synth::Primitive::Kind::kRoundCone) continue;
    if (p.ra >= min_radius && p.rb >= min_radius) continue;
    p.ra = std::max(p.ra, min_radius);
    p.rb = std::max(p.rb, min_radius);
    p.finish();
  }
  for (int a = 0; a < 3; ++a) {
    mo.offset[a] = synth::unit_double(synth::hash3(o.seed, f.value(), 0x6e1d00 + std::uint64_t(a)));
  }
  synth::RawMesh raw = synth::mesh_body(prims, mo);

  // Reconstruction noise along the normals (area-weighted vertex normals).
  std::vector<synth::Vec3> normal(raw.positions.size(), synth::Vec3::Zero());
  for (const auto& t : raw.triangles) {
    const synth::Vec3 n = (raw.positions[t[1]] - raw.positions[t[0]])
                              .cross(raw.positions[t[2]] - raw.positions[t[0]]);
    for (std::uint32_t v : t) normal[v] += n;
  }
  SynthFrame out;
  Mesh& mesh = out.mesh;
  mesh.positions.resize(raw.positions.size());
  const std::uint64_t noise_key = synth::hash3(o.seed, f.value(), 0x401ce);
  for (std::size_t v = 0; v < raw.positions.size(); ++v) {
    const double len = normal[v].norm();
    const synth::Vec3 n = len > 0 ? synth::Vec3(normal[v] / len) : synth::Vec3::Zero();
    const double d = kVertexNoise * gaussish(synth::mix64(noise_key ^ (std::uint64_t(v) << 3)));
    mesh.positions[v] = (raw.positions[v] + d * n).cast<float>();
  }
  mesh.triangles.reserve(raw.triangles.size());
  for (const auto& t : raw.triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
  const synth::AtlasLayout layout = synth::atlas_layout(o.per_frame_atlas, o.seed, f.value());
  synth::assign_uvs(raw, prims, layout, mesh);
  Material m;
  m.name = o.per_frame_atlas ? frame_file_name(f).substr(0, frame_file_name(f).size() - 4)
                             : std::string("synth");
  m.texture = texture_file_name(f);
  mesh.materials.push_back(m);
  mesh.submeshes.push_back(Submesh{0, std::uint32_t(mesh.triangles.size()), MaterialIndex(0)});
  for (const synth::Vec3& j : st.skeleton.joint) out.joints.push_back(j.cast<float>());
  out.label = label(f);
  return out;
}

Result<Image> SynthCapture::atlas(FrameIndex f) const {
  if (!f.valid() || f.value() >= frame_count()) {
    return invalid_argument("synth: frame " + std::to_string(f.value()) + " out of range");
  }
  return synth::render_atlas(
      synth::atlas_layout(impl_->options.per_frame_atlas, impl_->options.seed, f.value()));
}

}  // namespace t3dv
