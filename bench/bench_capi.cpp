// bench_capi FILE.t3dv [REPS]: the C interface's cost over the C++ decoder. For each of REPS
// (default 20) sequential passes over every frame (after one warm-up pass, so keyframes are
// cached as in playback), the per-frame median of: the C++ Decoder::decode; t3dv_decode_frame
// (+ t3dv_get_frame_view, zero-copy); t3dv_decode_frame + copies of positions, UVs and indices
// into caller buffers (what a player uploading to its own buffers does). Normals off.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "t3dv/decoder.h"
#include "t3dv/t3dv.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_capi FILE.t3dv [REPS]\n");
    return 2;
  }
  const int reps = argc > 2 ? std::atoi(argv[2]) : 20;
  auto cpp = t3dv::Decoder::open(argv[1]);
  // Three decoders, one per measurement, so that each decodes every frame once per pass.
  t3dv_decoder *c = nullptr, *c2 = nullptr;
  if (!cpp.ok() || t3dv_decoder_create(nullptr, &c) != T3DV_OK ||
      t3dv_decoder_open_file(c, argv[1]) != T3DV_OK ||
      t3dv_decoder_create(nullptr, &c2) != T3DV_OK ||
      t3dv_decoder_open_file(c2, argv[1]) != T3DV_OK) {
    std::fprintf(stderr, "bench_capi: cannot open %s\n", argv[1]);
    return 1;
  }
  const std::uint32_t n = cpp->frame_count();
  t3dv::DecodedFrame frame;
  std::vector<float> pos, uv;
  std::vector<std::uint32_t> idx;
  std::vector<double> t_cpp, t_view, t_copy;
  for (int r = 0; r <= reps; ++r) {
    for (std::uint32_t i = 0; i < n; ++i) {
      auto t0 = Clock::now();
      if (!cpp->decode(t3dv::FrameIndex(i), frame, false).ok()) return 1;
      auto t1 = Clock::now();
      t3dv_frame_info info{};
      info.struct_size = sizeof info;
      t3dv_frame_view view{};
      view.struct_size = sizeof view;
      if (t3dv_decode_frame(c, i, 0, &info) != T3DV_OK || t3dv_get_frame_view(c, &view) != T3DV_OK)
        return 1;
      auto t2 = Clock::now();
      if (t3dv_decode_frame(c2, i, 0, &info) != T3DV_OK) return 1;
      pos.resize(3 * std::size_t(info.vertex_count));
      uv.resize(2 * std::size_t(info.vertex_count));
      idx.resize(3 * std::size_t(info.triangle_count));
      t3dv_copy_attribute(c2, T3DV_ATTRIBUTE_POSITIONS, pos.data(), pos.size() * 4, 0);
      if (info.has_uvs) t3dv_copy_attribute(c2, T3DV_ATTRIBUTE_UVS, uv.data(), uv.size() * 4, 0);
      t3dv_copy_attribute(c2, T3DV_ATTRIBUTE_INDICES, idx.data(), idx.size() * 4, 0);
      auto t3 = Clock::now();
      if (r == 0) continue;  // warm-up pass
      auto ms = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double, std::milli>(b - a).count();
      };
      t_cpp.push_back(ms(t0, t1));
      t_view.push_back(ms(t1, t2));
      t_copy.push_back(ms(t2, t3));
    }
  }
  const double a = median(t_cpp), b = median(t_view), d = median(t_copy);
  std::printf(
      "%s: %u frames x %d passes, per-frame median ms: C++ decode %.4f, C decode+view "
      "%.4f (%+.1f %%), C decode+copies %.4f (%+.1f %%)\n",
      argv[1], n, reps, a, b, 100.0 * (b - a) / a, d, 100.0 * (d - a) / a);
  t3dv_decoder_destroy(c);
  t3dv_decoder_destroy(c2);
  return 0;
}
