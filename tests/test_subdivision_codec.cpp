// Subdivided residual layers end to end on a small synth capture at quality 9: the decoder
// outputs what the encoder measured (bit-exact), the subdivided frames have the level-1
// topology (4 triangles per keyframe triangle, submesh ranges scaled, UVs per vertex), seeking
// equals sequential decoding (one DecodedFrame reused across subdivided and plain frames), the
// guard never makes a frame worse than the same encode without subdivision, and the file says
// version 1.0 whether it subdivides or not (subdivision is part of every 1.x file).
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include "scratch_dir.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"
#include "t3dv/skim_transcode.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return test::scratch_dir("t3dv_subdiv_" + name);
}

struct Fixture {
  fs::path dir, capture, on, off;
  EncodeSummary s_on, s_off;
};

const Fixture& fixture() {
  static const Fixture fx = [] {
    Fixture f;
    f.dir = temp_dir("e2e");
    f.capture = f.dir / "capture";
    fs::create_directories(f.capture);
    std::ofstream(f.capture / "two.script") << "stand 0.3\nraise_arms 0.3\n";
    SynthOptions so;
    so.frames = 12;
    so.triangles = 2500;
    so.seed = 5;
    so.script_path = (f.capture / "two.script").string();
    EXPECT_TRUE(write_synth_capture(so, f.capture.string()).ok());
    auto cap = open_capture(f.capture.string());
    EXPECT_TRUE(cap.ok());
    EncoderOptions o;
    o.quality = 9;
    o.advanced.psnr_samples = 1;
    // Not the tail guard's test: on 12 frames it may give frames keyframes of their own, and
    // the two encodes must share their keyframes for the comparison below.
    o.advanced.tail_rounds = 0;
    f.on = f.dir / "on.t3dv";
    f.off = f.dir / "off.t3dv";
    auto a = encode_capture(*cap, f.on.string(), o);
    EXPECT_TRUE(a.ok()) << a.status().message();
    o.advanced.subdivision_quality = kMaxQuality + 1;
    auto b = encode_capture(*cap, f.off.string(), o);
    EXPECT_TRUE(b.ok()) << b.status().message();
    if (a.ok()) f.s_on = *a;
    if (b.ok()) f.s_off = *b;
    return f;
  }();
  return fx;
}

TEST(SubdivisionCodec, DecoderOutputsWhatTheEncoderMeasured) {
  const Fixture& fx = fixture();
  auto reader = ContainerReader::open(fx.on.string());
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(reader->verify().ok());
  EXPECT_EQ(reader->header().version_minor, format::kVersionMinor);
  auto dec = Decoder::open(fx.on.string());
  ASSERT_TRUE(dec.ok());
  const Capture cap = open_capture(fx.capture.string()).value();
  DecodedFrame f;
  std::uint32_t subdivided = 0;
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    ASSERT_TRUE(dec->decode(FrameIndex(i), f).ok()) << i;
    auto src = read_mesh(cap.frame_paths[i]);
    ASSERT_TRUE(src.ok());
    auto m = compare_meshes(*src, f.to_mesh());
    ASSERT_TRUE(m.ok());
    EXPECT_DOUBLE_EQ(m->psnr_db, fx.s_on.psnr_db[i]) << i;
    EXPECT_EQ(f.uvs.size(), f.positions.size());
    EXPECT_EQ(f.normals.size(), f.positions.size());
    std::uint32_t covered = 0;
    for (const DecodedSubmesh& s : f.submeshes) {
      EXPECT_EQ(s.first_triangle, covered);
      covered += s.triangle_count;
    }
    EXPECT_EQ(covered, f.triangles.size());
    for (const Triangle& t : f.triangles)
      for (std::uint32_t v : t) ASSERT_LT(v, f.positions.size());
    if (f.subdivided) {
      ++subdivided;
      EXPECT_TRUE(f.residual);
      EXPECT_EQ(f.triangles.size() % 4, 0u);
    }
  }
  EXPECT_GT(subdivided, 0u);  // quality 9 subdivides where it helps
}

TEST(SubdivisionCodec, SubdividedTopologyIsTheKeyframesRefined) {
  const Fixture& fx = fixture();
  auto on = Decoder::open(fx.on.string());
  auto off = Decoder::open(fx.off.string());
  ASSERT_TRUE(on.ok() && off.ok());
  DecodedFrame a, b;
  for (std::uint32_t i = 0; i < on->frame_count(); ++i) {
    ASSERT_TRUE(on->decode(FrameIndex(i), a).ok());
    ASSERT_TRUE(off->decode(FrameIndex(i), b).ok());
    EXPECT_FALSE(b.subdivided);
    if (!a.subdivided) {
      EXPECT_EQ(a.canonical_bytes(), b.canonical_bytes()) << i;  // the same fit and residual
      continue;
    }
    ASSERT_EQ(a.triangles.size(), 4 * b.triangles.size());
    // The keyframe's vertices come first, with their UVs; each triangle's corners are its
    // children's outer corners.
    for (std::size_t v = 0; v < b.uvs.size(); ++v) EXPECT_EQ(a.uvs[v], b.uvs[v]);
    for (std::size_t t = 0; t < b.triangles.size(); ++t) {
      EXPECT_EQ(a.triangles[4 * t][0], b.triangles[t][0]);
      EXPECT_EQ(a.triangles[4 * t + 1][1], b.triangles[t][1]);
      EXPECT_EQ(a.triangles[4 * t + 2][2], b.triangles[t][2]);
    }
    for (std::size_t s = 0; s < b.submeshes.size(); ++s) {
      EXPECT_EQ(a.submeshes[s].first_triangle, 4 * b.submeshes[s].first_triangle);
      EXPECT_EQ(a.submeshes[s].triangle_count, 4 * b.submeshes[s].triangle_count);
      EXPECT_EQ(a.submeshes[s].texture, b.submeshes[s].texture);
    }
    Mesh m = a.to_mesh();
    EXPECT_TRUE(validate_mesh(m, "subdivided").ok());
  }
}

TEST(SubdivisionCodec, GuardNeverMakesAFrameWorse) {
  const Fixture& fx = fixture();
  ASSERT_EQ(fx.s_on.psnr_db.size(), fx.s_off.psnr_db.size());
  double sum_on = 0, sum_off = 0;
  for (std::size_t i = 0; i < fx.s_on.psnr_db.size(); ++i) {
    EXPECT_GE(fx.s_on.psnr_db[i], fx.s_off.psnr_db[i]) << i;
    sum_on += fx.s_on.psnr_db[i];
    sum_off += fx.s_off.psnr_db[i];
  }
  EXPECT_GT(sum_on, sum_off);
  auto reader = ContainerReader::open(fx.off.string());
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->header().version_minor, format::kVersionMinor);
}

TEST(SubdivisionCodec, SeekingEqualsSequentialDecoding) {
  const Fixture& fx = fixture();
  auto seq = Decoder::open(fx.on.string());
  ASSERT_TRUE(seq.ok());
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<std::vector<Vec3f>> normals;
  DecodedFrame f;
  for (std::uint32_t i = 0; i < seq->frame_count(); ++i) {
    ASSERT_TRUE(seq->decode(FrameIndex(i), f).ok());
    bytes.push_back(f.canonical_bytes());
    normals.push_back(f.normals);
  }
  DecoderOptions tiny;
  tiny.cache_bytes = 1;
  auto rnd = Decoder::open(fx.on.string(), tiny);
  ASSERT_TRUE(rnd.ok());
  std::vector<std::uint32_t> order(seq->frame_count());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(4));
  DecodedFrame g;
  for (std::uint32_t i : order) {
    ASSERT_TRUE(rnd->decode(FrameIndex(i), g, i % 2 == 0).ok());
    EXPECT_EQ(g.canonical_bytes(), bytes[i]) << i;
    if (i % 2 == 0)
      EXPECT_EQ(g.normals, normals[i]) << i;
    else
      EXPECT_TRUE(g.normals.empty());
  }
}

TEST(SubdivisionCodec, SkimTranscodeKeepsSubdividedFrames) {
  // Every other frame: predicted residuals whose base is cut are re-coded intra, with their
  // midpoint blocks; each output frame decodes to its source frame's bytes.
  const Fixture& fx = fixture();
  SkimTranscodeOptions so;
  std::vector<FrameIndex> timeline;
  for (std::uint32_t i = 1; i < 12; i += 2) timeline.push_back(FrameIndex(i));
  so.timeline = timeline;
  const fs::path out = fx.dir / "skim.t3dv";
  auto s = skim_transcode(fx.on.string(), out.string(), so);
  ASSERT_TRUE(s.ok()) << s.status().message();
  auto reader = ContainerReader::open(out.string());
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->header().version_minor, format::kVersionMinor);
  auto src = Decoder::open(fx.on.string());
  auto dst = Decoder::open(out.string());
  ASSERT_TRUE(src.ok() && dst.ok());
  DecodedFrame a, b;
  for (std::uint32_t k = 0; k < timeline.size(); ++k) {
    ASSERT_TRUE(src->decode(timeline[k], a).ok());
    ASSERT_TRUE(dst->decode(FrameIndex(k), b).ok()) << k;
    EXPECT_EQ(a.subdivided, b.subdivided) << k;
    EXPECT_EQ(a.canonical_bytes(), b.canonical_bytes()) << k;
  }
}

}  // namespace
}  // namespace t3dv
