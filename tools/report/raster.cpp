// The thumbnail rasteriser (raster.h): edge functions over each triangle's screen bbox, a float
// z-buffer per sample, premultiplied box filter down to the output size.
#include "raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace t3dv::report {
namespace {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

// Bilinear lookup with wrapping; rows top to bottom, so v = 1 is row 0.
Rgb sample_texture(const Image& img, float u, float v) {
  const float x = (u - std::floor(u)) * float(img.width) - 0.5f;
  const float y = (1.0f - (v - std::floor(v))) * float(img.height) - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - float(x0), fy = y - float(y0);
  auto texel = [&](int xi, int yi) {
    xi = ((xi % img.width) + img.width) % img.width;
    yi = ((yi % img.height) + img.height) % img.height;
    const std::uint8_t* p =
        &img.pixels[(std::size_t(yi) * std::size_t(img.width) + std::size_t(xi)) *
                    std::size_t(img.channels)];
    if (img.channels < 3) return Rgb{float(p[0]), float(p[0]), float(p[0])};
    return Rgb{float(p[0]), float(p[1]), float(p[2])};
  };
  const Rgb a = texel(x0, y0), b = texel(x0 + 1, y0), c = texel(x0, y0 + 1),
            d = texel(x0 + 1, y0 + 1);
  auto mix = [&](float p, float q, float s, float t) {
    return (p * (1 - fx) + q * fx) * (1 - fy) + (s * (1 - fx) + t * fx) * fy;
  };
  return {mix(a.r, b.r, c.r, d.r), mix(a.g, b.g, c.g, d.g), mix(a.b, b.b, c.b, d.b)};
}

Status check_inputs(const Mesh& mesh, const std::vector<const Image*>& textures,
                    const RasterOptions& o) {
  if (o.width < 1 || o.height < 1 || o.width > 4096 || o.height > 4096)
    return invalid_argument("raster: image size outside 1..4096");
  if (o.supersample < 1 || o.supersample > 4)
    return invalid_argument("raster: supersample outside 1..4");
  const std::size_t nv = mesh.positions.size();
  for (const Triangle& t : mesh.triangles) {
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv)
      return invalid_argument("raster: triangle index out of range");
  }
  if (mesh.has_uvs()) {
    if (mesh.uv_triangles.size() != mesh.triangles.size())
      return invalid_argument("raster: uv_triangles and triangles differ in count");
    for (const Triangle& t : mesh.uv_triangles) {
      if (t[0] >= mesh.uvs.size() || t[1] >= mesh.uvs.size() || t[2] >= mesh.uvs.size())
        return invalid_argument("raster: UV index out of range");
    }
  }
  for (const Image* img : textures) {
    if (!img) continue;
    if (img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4 ||
        img->pixels.size() !=
            std::size_t(img->width) * std::size_t(img->height) * std::size_t(img->channels))
      return invalid_argument("raster: malformed texture image");
  }
  return {};
}

}  // namespace

Result<Image> render_front_view(const Mesh& mesh,
                                const std::vector<const Image*>& material_textures,
                                const RasterOptions& o, RasterStats* stats) {
  T3DV_RETURN_IF_ERROR(check_inputs(mesh, material_textures, o));
  const int ss = o.supersample;
  const int W = o.width * ss, H = o.height * ss;
  const std::size_t samples = std::size_t(W) * std::size_t(H);
  std::vector<float> depth(samples, -std::numeric_limits<float>::infinity());
  std::vector<Rgb> color(samples);
  std::vector<std::uint8_t> covered(samples, 0);
  RasterStats st;

  // Per triangle: its material's texture (or none) and diffuse colour.
  std::vector<std::int32_t> tri_material(mesh.triangles.size(), -1);
  for (const Submesh& s : mesh.submeshes) {
    if (!s.material.valid() || s.material.value() >= mesh.materials.size()) continue;
    const std::size_t end = std::min<std::size_t>(mesh.triangles.size(),
                                                  std::size_t(s.first_triangle) + s.triangle_count);
    for (std::size_t t = s.first_triangle; t < end; ++t)
      tri_material[t] = std::int32_t(s.material.value());
  }

  const Bounds box = bounding_box(mesh);
  const float ex = box.empty() ? 0.0f : box.extent().x(),
              ey = box.empty() ? 0.0f : box.extent().y();
  const float margin = o.margin * float(std::min(W, H));
  const float avail_w = float(W) - 2 * margin, avail_h = float(H) - 2 * margin;
  float scale = 0;
  if (ex > 0 && ey > 0) {
    scale = std::min(avail_w / ex, avail_h / ey);
  } else if (ex > 0) {
    scale = avail_w / ex;
  } else if (ey > 0) {
    scale = avail_h / ey;
  }
  Vec3f light(o.light[0], o.light[1], o.light[2]);
  if (light.norm() > 0) light.normalize();

  if (scale > 0 && std::isfinite(scale)) {
    const Vec3f c = box.center();
    auto to_screen = [&](const Vec3f& p) {
      return Vec3f((p.x() - c.x()) * scale + float(W) * 0.5f,
                   float(H) * 0.5f - (p.y() - c.y()) * scale, p.z());
    };
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Triangle& tri = mesh.triangles[t];
      const Vec3f& pa = mesh.positions[tri[0]];
      const Vec3f& pb = mesh.positions[tri[1]];
      const Vec3f& pc = mesh.positions[tri[2]];
      const Vec3f a = to_screen(pa), b = to_screen(pb), q = to_screen(pc);
      // Signed doubled area in screen space; its sign only tells the winding.
      const float area = (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x());
      if (!(std::fabs(area) > 1e-12f)) continue;
      Vec3f n = (pb - pa).cross(pc - pa);
      const float len = n.norm();
      const float lambert = len > 0 ? std::fabs(n.dot(light)) / len : 0.0f;
      const float shade = o.ambient + (1.0f - o.ambient) * lambert;
      const std::int32_t m = tri_material[t];
      const Image* tex = (m >= 0 && std::size_t(m) < material_textures.size())
                             ? material_textures[std::size_t(m)]
                             : nullptr;
      const bool textured = tex && mesh.has_uvs();
      Rgb flat{float(o.base_color[0]), float(o.base_color[1]), float(o.base_color[2])};
      if (m >= 0) {
        const Vec3f& d = mesh.materials[std::size_t(m)].diffuse;
        flat = {flat.r * d.x(), flat.g * d.y(), flat.b * d.z()};
        if (tex) flat = {255.0f * d.x(), 255.0f * d.y(), 255.0f * d.z()};
      }
      const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), q.x()}))));
      const int x1 = std::min(W - 1, int(std::ceil(std::max({a.x(), b.x(), q.x()}))));
      const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), q.y()}))));
      const int y1 = std::min(H - 1, int(std::ceil(std::max({a.y(), b.y(), q.y()}))));
      if (x0 > x1 || y0 > y1) continue;
      const float inv = 1.0f / area;
      bool drew = false;
      for (int y = y0; y <= y1; ++y) {
        const float py = float(y) + 0.5f;
        for (int x = x0; x <= x1; ++x) {
          const float px = float(x) + 0.5f;
          // Barycentric weights of a, b, q (normalised by the signed area: both windings).
          const float w0 = ((b.x() - px) * (q.y() - py) - (b.y() - py) * (q.x() - px)) * inv;
          const float w1 = ((q.x() - px) * (a.y() - py) - (q.y() - py) * (a.x() - px)) * inv;
          const float w2 = 1.0f - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = w0 * a.z() + w1 * b.z() + w2 * q.z();
          const std::size_t k = std::size_t(y) * std::size_t(W) + std::size_t(x);
          if (!(z > depth[k])) continue;
          depth[k] = z;
          Rgb col = flat;
          if (textured) {
            const Triangle& ut = mesh.uv_triangles[t];
            const Vec2f uv = w0 * mesh.uvs[ut[0]] + w1 * mesh.uvs[ut[1]] + w2 * mesh.uvs[ut[2]];
            const Rgb tc = sample_texture(*tex, uv.x(), uv.y());
            col = {tc.r * flat.r / 255.0f, tc.g * flat.g / 255.0f, tc.b * flat.b / 255.0f};
          }
          color[k] = {col.r * shade, col.g * shade, col.b * shade};
          covered[k] = 1;
          drew = true;
        }
      }
      st.triangles_drawn += drew;
    }
  }

  // Box filter, premultiplied: a pixel's alpha is its covered fraction blended over the
  // background's alpha.
  Image out;
  out.width = o.width;
  out.height = o.height;
  out.channels = 4;
  out.pixels.resize(std::size_t(o.width) * std::size_t(o.height) * 4);
  const float bg_a = float(o.background[3]) / 255.0f;
  const float per = 1.0f / float(ss * ss);
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      float r = 0, g = 0, b = 0, a = 0;
      int hits = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const std::size_t k =
              std::size_t(y * ss + sy) * std::size_t(W) + std::size_t(x * ss + sx);
          if (covered[k]) {
            r += color[k].r;
            g += color[k].g;
            b += color[k].b;
            a += 1.0f;
            ++hits;
          } else {
            r += float(o.background[0]) * bg_a;
            g += float(o.background[1]) * bg_a;
            b += float(o.background[2]) * bg_a;
            a += bg_a;
          }
        }
      }
      std::uint8_t* p = &out.pixels[(std::size_t(y) * std::size_t(o.width) + std::size_t(x)) * 4];
      const float alpha = a * per;
      auto to8 = [](float v) { return std::uint8_t(std::clamp(std::lround(v), 0l, 255l)); };
      if (a > 0) {
        p[0] = to8(r / a);
        p[1] = to8(g / a);
        p[2] = to8(b / a);
      } else {
        p[0] = p[1] = p[2] = 0;
      }
      p[3] = to8(alpha * 255.0f);
      if (hits > 0) ++st.covered_pixels;
    }
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace t3dv::report
