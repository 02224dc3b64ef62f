// Atlas rendering and UV charts.
#include "texture.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "rng.h"

namespace t3dv::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A tile spans 1.25 periods of the angular coordinate: seam triangles use u in [1, 1.25].
constexpr double kTileU = 1.25;
constexpr double kGutter = 3.0 / kAtlasSize;

struct TileRect {
  double u0, u1, v0, v1;
};
TileRect tile_rect(int slot) {
  const int col = slot % kTileColumns, row = slot / kTileColumns;
  return {double(col) / kTileColumns + kGutter, double(col + 1) / kTileColumns - kGutter,
          double(row) / kTileRows + kGutter, double(row + 1) / kTileRows - kGutter};
}

std::array<double, 3> hsv(double h, double s, double v) {
  const double i = std::floor(h * 6), f = h * 6 - i;
  const double p = v * (1 - s), q = v * (1 - f * s), t = v * (1 - (1 - f) * s);
  switch (int(i) % 6) {
    case 0:
      return {v, t, p};
    case 1:
      return {q, v, p};
    case 2:
      return {p, v, t};
    case 3:
      return {p, q, v};
    case 4:
      return {t, p, v};
    default:
      return {v, p, q};
  }
}

// The pattern of a part at chart coordinates (u periodic in [0, 1), v in [0, 1]): a colour
// per part, dark stripes along the bone (a count per part), a checker, a white line at the
// front (u = 0.5) and a gradient along the bone, so orientation and sliding are visible.
std::array<double, 3> pattern(int part, double u, double v) {
  auto c = hsv(std::fmod(0.13 + part * 0.618034, 1.0), 0.55, 0.92);
  double k = 0.72 + 0.28 * v;
  const int stripes = 3 + part % 4;
  if (std::fmod(v * stripes, 1.0) < 0.16) k *= 0.35;
  if ((int(std::floor(u * 8)) + int(std::floor(v * 6))) % 2) k *= 0.8;
  if (std::abs(u - 0.5) < 0.012) return {1.0, 1.0, 1.0};
  for (double& x : c) x *= k;
  return c;
}

struct Chart {
  Vec3 a, axis, e1, e2;
  double t0 = 0, t1 = 1;  // axial extent mapped to v in [0, 1]
};
Chart chart_of(const Primitive& p) {
  Chart c;
  c.a = p.a;
  const double len = (p.b - p.a).norm();
  c.axis = (p.b - p.a) / len;
  c.e1 = p.ref;
  c.e2 = c.axis.cross(c.e1);
  switch (p.kind) {
    case Primitive::Kind::kRoundCone:
      c.t0 = -p.ra;
      c.t1 = len + p.rb;
      break;
    case Primitive::Kind::kCappedCone:
      c.t0 = 0;
      c.t1 = len;
      break;
    case Primitive::Kind::kSphere:
      c.t0 = -p.ra;
      c.t1 = p.ra;
      break;
  }
  return c;
}

}  // namespace

AtlasLayout atlas_layout(bool per_frame, std::uint64_t seed, std::uint32_t frame) {
  AtlasLayout l;
  for (int i = 0; i < kPartCount; ++i) l.slot[std::size_t(i)] = i;
  l.tint = {1.0f, 1.0f, 1.0f};
  if (!per_frame) return l;
  Rng rng(hash3(seed, frame, 0xa71a5));
  std::array<int, kTileColumns * kTileRows> slots;
  for (int i = 0; i < int(slots.size()); ++i) slots[std::size_t(i)] = i;
  for (std::size_t i = slots.size(); i > 1; --i) std::swap(slots[i - 1], slots[rng.below(i)]);
  for (int i = 0; i < kPartCount; ++i) l.slot[std::size_t(i)] = slots[std::size_t(i)];
  for (float& t : l.tint) t = float(rng.uniform(0.8, 1.0));
  return l;
}

Image render_atlas(const AtlasLayout& layout) {
  Image img;
  img.width = img.height = kAtlasSize;
  img.channels = 3;
  img.pixels.assign(std::size_t(kAtlasSize) * kAtlasSize * 3, 0);
  std::array<int, kTileColumns * kTileRows> part_of_slot;
  part_of_slot.fill(-1);
  for (int p = 0; p < kPartCount; ++p) part_of_slot[std::size_t(layout.slot[std::size_t(p)])] = p;
  for (int y = 0; y < kAtlasSize; ++y) {
    const double v = 1.0 - (y + 0.5) / kAtlasSize;  // image rows go top to bottom
    const int row = std::min(kTileRows - 1, int(v * kTileRows));
    for (int x = 0; x < kAtlasSize; ++x) {
      const double u = (x + 0.5) / kAtlasSize;
      const int col = std::min(kTileColumns - 1, int(u * kTileColumns));
      const int slot = row * kTileColumns + col;
      const int part = part_of_slot[std::size_t(slot)];
      std::array<double, 3> c{0.5, 0.5, 0.5};
      if (part >= 0) {
        const TileRect r = tile_rect(slot);
        // Gutter pixels repeat the tile's edge so filtering does not bleed across tiles.
        const double lu = std::clamp((u - r.u0) / (r.u1 - r.u0), 0.0, 1.0) * kTileU;
        const double lv = std::clamp((v - r.v0) / (r.v1 - r.v0), 0.0, 1.0);
        c = pattern(part, std::fmod(lu, 1.0), lv);
      }
      std::uint8_t* px = &img.pixels[(std::size_t(y) * kAtlasSize + std::size_t(x)) * 3];
      for (int ch = 0; ch < 3; ++ch) {
        px[ch] = std::uint8_t(std::clamp(
            std::lround(c[std::size_t(ch)] * layout.tint[std::size_t(ch)] * 255.0), 0l, 255l));
      }
    }
  }
  return img;
}

void assign_uvs(const RawMesh& raw, const std::vector<Primitive>& prims, const AtlasLayout& layout,
                Mesh& mesh) {
  std::array<int, kPartCount> chart_prim;
  chart_prim.fill(-1);
  for (std::size_t i = prims.size(); i-- > 0;) chart_prim[std::size_t(prims[i].part)] = int(i);
  std::array<Chart, kPartCount> charts;
  for (int p = 0; p < kPartCount; ++p) {
    if (chart_prim[std::size_t(p)] >= 0) {
      charts[std::size_t(p)] = chart_of(prims[std::size_t(chart_prim[std::size_t(p)])]);
    }
  }
  mesh.uvs.clear();
  mesh.uv_triangles.clear();
  mesh.uv_triangles.reserve(raw.triangles.size());
  mesh.uvs.reserve(raw.positions.size() * 5 / 4);
  std::unordered_map<std::uint64_t, std::uint32_t> uv_index;
  uv_index.reserve(raw.positions.size() * 5 / 4);
  for (const auto& tri : raw.triangles) {
    const int pa = raw.vertex_part[tri[0]], pb = raw.vertex_part[tri[1]],
              pc = raw.vertex_part[tri[2]];
    int part = pa;
    if (pb == pc) part = pb;
    if (chart_prim[std::size_t(part)] < 0) part = pa;
    const Chart& ch = charts[std::size_t(part)];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = raw.positions[tri[std::size_t(k)]] - ch.a;
      const double t = d.dot(ch.axis);
      const Vec3 q = d - t * ch.axis;
      u[k] = (std::atan2(q.dot(ch.e2), q.dot(ch.e1)) + kPi) / (2 * kPi);
      v[k] = std::clamp((t - ch.t0) / (ch.t1 - ch.t0), 0.0, 1.0);
    }
    const double umin = std::min({u[0], u[1], u[2]}), umax = std::max({u[0], u[1], u[2]});
    const bool seam = umax - umin > 0.5;
    const TileRect r = tile_rect(layout.slot[std::size_t(part)]);
    Triangle uvt;
    for (int k = 0; k < 3; ++k) {
      const bool shifted = seam && u[k] < 0.5;
      const double lu = std::min(kTileU, u[k] + (shifted ? 1.0 : 0.0));
      const std::uint64_t key =
          (std::uint64_t(tri[std::size_t(k)]) << 8 | std::uint64_t(part) << 1) | (shifted ? 1 : 0);
      auto [it, fresh] = uv_index.try_emplace(key, std::uint32_t(mesh.uvs.size()));
      if (fresh) {
        mesh.uvs.emplace_back(float(r.u0 + (r.u1 - r.u0) * lu / kTileU),
                              float(r.v0 + (r.v1 - r.v0) * v[k]));
      }
      uvt[std::size_t(k)] = it->second;
    }
    mesh.uv_triangles.push_back(uvt);
  }
}

}  // namespace t3dv::synth
