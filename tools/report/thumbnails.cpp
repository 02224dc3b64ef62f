// Keyframe thumbnails (thumbnails.h).
#include "thumbnails.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "html.h"
#include "raster.h"
#include "t3dv/decoder.h"
#include "t3dv/io.h"

namespace t3dv::report {

std::vector<KeyframeUse> keyframe_usage(const ContainerReader& file) {
  std::vector<KeyframeUse> use(file.keyframe_count());
  for (std::uint32_t k = 0; k < use.size(); ++k) use[k].keyframe = KeyframeIndex(k);
  for (std::uint32_t t = 0; t < file.header().frame_count; ++t) {
    const KeyframeIndex k = file.frame(FrameIndex(t)).keyframe;
    KeyframeUse& u = use[k.value()];
    if (u.frames++ == 0) u.first_frame = FrameIndex(t);
  }
  return use;
}

namespace {

// Decoded textures shared by the workers; a texture is decoded at most once per run (two
// workers needing the same one at the same moment may both decode it; the first insert wins).
class TextureCache {
 public:
  Result<std::shared_ptr<const Image>> get(const Decoder& dec, std::uint32_t t) {
    {
      std::lock_guard lock(m_);
      auto it = images_.find(t);
      if (it != images_.end()) return it->second;
    }
    auto tex = dec.texture(t);
    if (!tex.ok()) return tex.status().with_context("texture " + std::to_string(t));
    auto img = decode_image(tex->bytes);
    if (!img.ok()) return img.status().with_context("texture " + std::to_string(t));
    auto shared = std::make_shared<const Image>(std::move(img).value());
    std::lock_guard lock(m_);
    return images_.emplace(t, shared).first->second;
  }

 private:
  std::mutex m_;
  std::map<std::uint32_t, std::shared_ptr<const Image>> images_;
};

Result<Thumbnail> render_one(Decoder& dec, TextureCache& textures, const KeyframeUse& use,
                             int size) {
  Thumbnail th;
  th.keyframe = use.keyframe;
  th.frames = use.frames;
  th.first_frame = use.first_frame;
  DecodedFrame frame;
  T3DV_RETURN_IF_ERROR(dec.decode(use.first_frame, frame, /*normals=*/false));
  const Mesh mesh = frame.to_mesh();
  th.triangles = std::uint32_t(mesh.triangles.size());
  th.vertices = std::uint32_t(mesh.positions.size());
  // Material i of to_mesh() is submesh i; hold the textures while rendering.
  std::vector<std::shared_ptr<const Image>> held;
  std::vector<const Image*> material_textures(mesh.materials.size(), nullptr);
  for (std::size_t s = 0; s < frame.submeshes.size() && s < material_textures.size(); ++s) {
    const std::uint32_t t = frame.submeshes[s].texture;
    if (t == format::kNone || frame.uvs.empty()) continue;
    T3DV_ASSIGN_OR_RETURN(std::shared_ptr<const Image> img, textures.get(dec, t));
    held.push_back(img);
    material_textures[s] = img.get();
    th.textured = true;
  }
  RasterOptions ro;
  ro.width = ro.height = size;
  T3DV_ASSIGN_OR_RETURN(Image img, render_front_view(mesh, material_textures, ro));
  T3DV_ASSIGN_OR_RETURN(th.png_data_uri, png_data_uri(img));
  return th;
}

}  // namespace

Result<std::vector<Thumbnail>> render_thumbnails(const std::string& path,
                                                 const ContainerReader& file, std::size_t max_count,
                                                 int size, const std::function<void()>& on_done) {
  std::vector<KeyframeUse> use = keyframe_usage(file);
  std::erase_if(use, [](const KeyframeUse& u) { return u.frames == 0; });
  std::stable_sort(use.begin(), use.end(),
                   [](const KeyframeUse& a, const KeyframeUse& b) { return a.frames > b.frames; });
  if (use.size() > max_count) use.resize(max_count);

  std::vector<Thumbnail> out(use.size());
  std::vector<Status> errors(use.size());
  TextureCache textures;
  tbb::enumerable_thread_specific<std::optional<Result<Decoder>>> decoders;
  tbb::parallel_for(std::size_t(0), use.size(), [&](std::size_t i) {
    auto& slot = decoders.local();
    if (!slot) slot.emplace(Decoder::open(path));
    if (!slot->ok()) {
      errors[i] = slot->status();
    } else {
      auto th = render_one(slot->value(), textures, use[i], size);
      if (th.ok()) {
        out[i] = std::move(th).value();
      } else {
        errors[i] = th.status().with_context(path + ": keyframe " +
                                             std::to_string(use[i].keyframe.value()) + " (frame " +
                                             std::to_string(use[i].first_frame.value()) + ")");
      }
    }
    if (on_done) on_done();
  });
  for (const Status& s : errors) {
    if (!s.ok()) return s;
  }
  return out;
}

}  // namespace t3dv::report
