// bench_subdiv_gate: a scratch experiment (not the format) for issue #6's highest quality. It
// decodes a .t3dv's frames (skinned + residual on keyframe connectivity), subdivides them
// (midpoint, 1 → 4 triangles, `--levels` times), moves each new vertex along a predicted
// normal onto the source frame's surface, quantised with `--step-mm`, and measures the
// conformance metric against the source. Prints mean/min PSNR per variant and the zstd size of
// the midpoint residuals (zigzag u16 planes, as RESD codes them) to estimate the bytes.
//
//   bench_subdiv_gate FILE.t3dv CAPTURE [--levels 1] [--step-mm 0.25,0.5,1] [--frames N]
#include <zstd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "t3dv/decoder.h"
#include "t3dv/internal/fitting.h"
#include "t3dv/internal/residual.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

using namespace t3dv;

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

/// Weld by the bit pattern of the (decoded) positions.
std::vector<std::uint32_t> weld_of(const std::vector<Vec3f>& p) {
  return weld_classes(p);
}

struct Level {
  std::vector<Vec3f> positions;
  std::vector<Triangle> triangles;
};

enum class Predict { kLinear, kCurved };

/// One midpoint subdivision. Returns the midpoint residual values (units) in `values`.
Level subdivide(const Level& in, const SurfaceTarget& target, float step, Predict predict,
                std::vector<std::int32_t>& values, std::vector<float>& raw) {
  const std::vector<std::uint32_t> weld = weld_of(in.positions);
  std::vector<Vec3f> normals(in.positions.size());
  weld_normals(in.positions, in.triangles, weld, normals);
  Level out;
  out.positions = in.positions;
  std::unordered_map<std::uint64_t, std::uint32_t> mid;
  mid.reserve(in.triangles.size() * 2);
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) -> std::uint32_t {
    const std::uint32_t ra = weld[a], rb = weld[b];
    auto [it, fresh] = mid.try_emplace(edge_key(ra, rb), std::uint32_t(out.positions.size()));
    if (!fresh) return it->second;
    const Vec3f pa = in.positions[ra], pb = in.positions[rb];
    const Vec3f na = normals[ra], nb = normals[rb];
    Vec3f m = (pa + pb) * 0.5f;
    if (predict == Predict::kCurved) {
      const Vec3f e = pb - pa;
      m += (nb * e.dot(nb) - na * e.dot(na)) * 0.125f;
    }
    Vec3f n = na + nb;
    const float l = n.norm();
    std::int32_t units = 0;
    if (l > 0) {
      n /= l;
      std::optional<float> s = target.along(m, n, 0.03f);
      if (!s) {
        const SurfaceHit hit = target.closest(m);
        const float d = (hit.point - m).dot(n);
        if (std::abs(d) <= 0.03f) s = d;
      }
      if (s) {
        units = std::int32_t(std::nearbyint(*s / step));
        raw.push_back(*s);
      }
      m += n * (float(units) * step);
    }
    values.push_back(units);
    out.positions.push_back(m);
    return it->second;
  };
  out.triangles.reserve(in.triangles.size() * 4);
  for (const Triangle& t : in.triangles) {
    const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                        ca = midpoint(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

std::size_t packed_bytes(const std::vector<std::int32_t>& v) {
  std::vector<std::uint8_t> planes(2 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::uint32_t z = (std::uint32_t(v[i]) << 1) ^ std::uint32_t(v[i] >> 31);
    planes[i] = std::uint8_t(z);
    planes[v.size() + i] = std::uint8_t(z >> 8);
  }
  std::vector<std::uint8_t> out(ZSTD_compressBound(planes.size()));
  return ZSTD_compress(out.data(), out.size(), planes.data(), planes.size(), 19);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("subdivision gate experiment");
  std::string file, capture;
  int levels = 1, frames = 1000, stride = 1;
  bool curved = false;
  std::vector<double> steps_mm = {0.25, 0.5, 1.0};
  app.add_option("file", file)->required();
  app.add_option("capture", capture)->required();
  app.add_option("--levels", levels);
  app.add_option("--frames", frames);
  app.add_option("--stride", stride);
  app.add_flag("--curved", curved);
  app.add_option("--step-mm", steps_mm)->delimiter(',');
  CLI11_PARSE(app, argc, argv);

  auto dec = Decoder::open(file);
  if (!dec.ok()) {
    std::fprintf(stderr, "%s\n", dec.status().message().c_str());
    return 1;
  }
  auto cap = open_capture(capture);
  if (!cap.ok()) {
    std::fprintf(stderr, "%s\n", cap.status().message().c_str());
    return 1;
  }
  const int n = std::min<int>(frames, (int(dec->frame_count()) + stride - 1) / stride);
  struct Acc {
    double psnr = 0, min = 1e9;
    std::size_t bytes = 0, values = 0;
    double abs_units = 0;
  };
  const int variants = int(steps_mm.size()) * 2;
  std::vector<std::vector<Acc>> acc(levels + 1, std::vector<Acc>(variants));
  double base_sum = 0, base_min = 1e9;
  DecodedFrame f;
  for (int k = 0; k < n; ++k) {
    const int i = k * stride;
    if (Status st = dec->decode(FrameIndex(i), f, true); !st.ok()) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    auto src = read_mesh(cap->frame_paths[i]);
    if (!src.ok()) return 1;
    auto target = SurfaceTarget::build(*src);
    if (!target.ok()) return 1;
    auto grid = grid_for_reference(*src);
    auto ref = voxelize(*src, *grid);
    Level base{f.positions, f.triangles};
    {
      Mesh m;
      m.positions = base.positions;
      m.triangles = base.triangles;
      auto vs = voxelize(m, *grid);
      const double p = compare_voxel_sets(*ref, *vs)->psnr_db;
      base_sum += p;
      base_min = std::min(base_min, p);
      std::printf("frame %2d base %.2f", i, p);
    }
    for (int s = 0; s < int(steps_mm.size()); ++s)
      for (int pr = 0; pr < (curved ? 2 : 1); ++pr) {
        Level cur = base;
        for (int l = 1; l <= levels; ++l) {
          std::vector<std::int32_t> values;
          std::vector<float> raw;
          cur = subdivide(cur, *target, float(steps_mm[s] / 1000.0),
                          pr ? Predict::kCurved : Predict::kLinear, values, raw);
          Mesh m;
          m.positions = cur.positions;
          m.triangles = cur.triangles;
          auto vs = voxelize(m, *grid);
          const double p = compare_voxel_sets(*ref, *vs)->psnr_db;
          Acc& a = acc[l][s * 2 + pr];
          a.psnr += p;
          a.min = std::min(a.min, p);
          a.bytes += packed_bytes(values);
          a.values += values.size();
          for (std::int32_t v : values) a.abs_units += std::abs(v);
          std::printf(" | L%d %.2gmm %s %.2f", l, steps_mm[s], pr ? "curv" : "lin", p);
        }
      }
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("\nbase (decoded, keyframe connectivity): mean %.2f min %.2f dB over %d frames\n",
              base_sum / n, base_min, n);
  for (int l = 1; l <= levels; ++l)
    for (int s = 0; s < int(steps_mm.size()); ++s)
      for (int pr = 0; pr < (curved ? 2 : 1); ++pr) {
        const Acc& a = acc[l][s * 2 + pr];
        std::printf(
            "level %d step %.3g mm %-6s: mean %.2f min %.2f dB, midpoints %zu/frame, "
            "zstd %.0f B/frame (%.2f bits/value), mean |r| %.2f units\n",
            l, steps_mm[s], pr ? "curved" : "linear", a.psnr / n, a.min, a.values / n,
            double(a.bytes) / n, 8.0 * a.bytes / a.values, a.abs_units / a.values);
      }
  return 0;
}
