// bench_container [DIR]: write / open / random-access / verify figures of the container on a
// 30-minute synthetic file (payloads are pseudo-random bytes; the codec does not exist yet).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "t3dv/container.h"
#include "test_container_util.h"

using namespace t3dv;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : std::filesystem::temp_directory_path();
  const std::string path = (dir / "bench_container.t3dv").string();
  constexpr std::uint32_t kFrames = 45000, kKeyframes = 100;
  const auto draco = test::pseudo_bytes(1, 200000);
  KeyframeChunk kc;
  kc.submeshes.resize(1);
  kc.submeshes[0].vertex_count = kc.vertex_count = 8000;
  kc.submeshes[0].triangle_count = kc.triangle_count = 15000;
  kc.submeshes[0].draco = draco;
  const auto keyframe = encode_keyframe_chunk(kc);
  const auto xf = test::pseudo_bytes(2, 300);
  const auto rs = test::pseudo_bytes(3, 1000);
  for (bool faststart : {false, true}) {
    WriterOptions o;
    o.frame_count = kFrames;
    o.faststart = faststart;
    auto t0 = Clock::now();
    {
      auto w = ContainerWriter::create(path, o);
      if (!w.ok()) return std::fprintf(stderr, "%s\n", w.status().to_string().c_str()), 1;
      for (std::uint32_t k = 0; k < kKeyframes; ++k) {
        if (!w->add_chunk(format::kChunkKeyframe, keyframe).ok()) return 1;
      }
      auto sx = *w->begin_stream(format::kChunkTransforms);
      auto sr = *w->begin_stream(format::kChunkResiduals);
      for (std::uint32_t i = 0; i < kFrames; ++i) {
        FrameRecordSpec fr;
        fr.keyframe = KeyframeIndex(i % kKeyframes);
        fr.residual_intra = FrameIndex(i - i % 25);
        fr.records = {*w->append_record(sx, xf), *w->append_record(sr, rs)};
        if (!w->add_frame(fr).ok()) return 1;
      }
      const Status s = w->finish();
      if (!s.ok()) return std::fprintf(stderr, "%s\n", s.to_string().c_str()), 1;
    }
    const double write_s = seconds_since(t0);
    const double mb = double(std::filesystem::file_size(path)) / 1e6;

    t0 = Clock::now();
    constexpr int kOpens = 20;
    for (int i = 0; i < kOpens; ++i) {
      if (!ContainerReader::open(path).ok()) return 1;
    }
    const double open_ms = seconds_since(t0) / kOpens * 1e3;

    auto r = ContainerReader::open(path);
    std::uint64_t s = 7;
    constexpr int kReads = 20000;
    t0 = Clock::now();
    for (int i = 0; i < kReads; ++i) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      const FrameIndex f(std::uint32_t((s >> 33) % kFrames));
      if (!r->read_record(f, 0).ok() || !r->read_record(f, 1).ok()) return 1;
    }
    const double read_us = seconds_since(t0) / kReads * 1e6;

    t0 = Clock::now();
    const Status v = r->verify();
    const double verify_s = seconds_since(t0);
    if (!v.ok()) return std::fprintf(stderr, "%s\n", v.to_string().c_str()), 1;
    std::printf(
        "%-9s %7.1f MB, %zu chunks: write %6.1f MB/s, open %6.2f ms, random frame "
        "(2 records) %5.2f us, verify %6.1f MB/s\n",
        faststart ? "faststart" : "standard", mb, r->chunks().size(), mb / write_s, open_ms,
        read_us, mb / verify_s);
  }
  std::filesystem::remove(path);
  return 0;
}
