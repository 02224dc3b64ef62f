// The encoder and decoder end to end on a small synth capture: files verify, every frame
// decodes, what the decoder outputs is what the encoder measured (bit-exact reconstruction), a
// stored analysis changes nothing, seeking equals sequential decoding, one-frame captures work,
// and bad captures fail before any file appears. The tests that encode the capture several
// times are in test_encoder_properties.cpp (label slow).
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "encoder_test_util.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace encoder_test;

TEST(Encoder, RoundTripMatchesTheEncodersMeasurement) {
  const fs::path out = temp_dir("roundtrip") / "a.t3dv";
  const EncodeSummary s = encode(small_capture(), out);
  ASSERT_EQ(s.frame_count, 24u);
  EXPECT_GE(s.keyframe_count, 1u);
  auto reader = ContainerReader::open(out.string());
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(reader->verify().ok());
  auto dec = Decoder::open(out.string());
  ASSERT_TRUE(dec.ok()) << dec.status().message();
  ASSERT_EQ(dec->frame_count(), 24u);
  const Capture cap = open(small_capture());
  DecodedFrame frame;
  for (std::uint32_t f = 0; f < 24; f += 4) {
    ASSERT_TRUE(dec->decode(FrameIndex(f), frame).ok());
    EXPECT_FALSE(frame.uvs.empty());
    EXPECT_EQ(frame.uvs.size(), frame.positions.size());
    auto src = read_mesh(cap.frame_paths[f]);
    ASSERT_TRUE(src.ok());
    auto m = compare_meshes(*src, frame.to_mesh());
    ASSERT_TRUE(m.ok());
    // The decoder reproduces exactly what the encoder simulated.
    EXPECT_DOUBLE_EQ(m->psnr_db, s.psnr_db[f]) << f;
    EXPECT_GT(m->psnr_db, 40.0) << f;
  }
  EXPECT_GE(dec->texture_count(), 1u);
  auto tex = dec->texture(0);
  ASSERT_TRUE(tex.ok());
  EXPECT_EQ(tex->width, 1024u);
}

TEST(Encoder, TheSameFileWithOrWithoutAStoredAnalysis) {
  // `encode --analysis F.t3da` must give the bytes of an encode that analyses the capture
  // itself (the file stores vertex μ in 16 bits; the in-memory analysis is kept at that
  // precision).
  const fs::path dir = temp_dir("stored_analysis");
  const Capture cap = open(small_capture());
  CaptureAnalysisOptions ao;
  ao.topology.levels = EncoderOptions{}.levels;
  auto analysis = analyze_capture(cap, ao);
  ASSERT_TRUE(analysis.ok());
  ASSERT_TRUE(write_analysis(*analysis, (dir / "a.t3da").string()).ok());
  EncoderOptions with;
  with.analysis_path = (dir / "a.t3da").string();
  encode(small_capture(), dir / "own.t3dv");
  encode(small_capture(), dir / "stored.t3dv", with);
  EXPECT_EQ(file_bytes(dir / "own.t3dv"), file_bytes(dir / "stored.t3dv"));
  fs::remove_all(dir);
}

TEST(Encoder, SeekingEqualsSequentialDecoding) {
  const fs::path dir = temp_dir("seek");
  encode(small_capture(), dir / "a.t3dv");
  auto seq = Decoder::open((dir / "a.t3dv").string());
  ASSERT_TRUE(seq.ok());
  std::vector<std::vector<std::uint8_t>> bytes;
  DecodedFrame f;
  for (std::uint32_t i = 0; i < seq->frame_count(); ++i) {
    ASSERT_TRUE(seq->decode(FrameIndex(i), f).ok());
    bytes.push_back(f.canonical_bytes());
  }
  DecoderOptions tiny;
  tiny.cache_bytes = 1;  // every keyframe switch reloads
  auto rnd = Decoder::open((dir / "a.t3dv").string(), tiny);
  ASSERT_TRUE(rnd.ok());
  std::vector<std::uint32_t> order(seq->frame_count());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(9));
  DecodedFrame g;
  for (std::uint32_t i : order) {
    ASSERT_TRUE(rnd->decode(FrameIndex(i), g).ok());
    EXPECT_EQ(g.canonical_bytes(), bytes[i]) << i;
  }
  EXPECT_FALSE(rnd->decode(FrameIndex(seq->frame_count()), g).ok());
}

TEST(Encoder, OneFrameCapture) {
  const fs::path dir = temp_dir("one");
  const Capture cap = open(small_capture());
  auto s = encode_capture(open_capture(cap.frame_paths[7]).value(), (dir / "one.t3dv").string(),
                          EncoderOptions{});
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->frame_count, 1u);
  auto dec = Decoder::open((dir / "one.t3dv").string());
  ASSERT_TRUE(dec.ok());
  DecodedFrame f;
  EXPECT_TRUE(dec->decode(FrameIndex(0), f).ok());
  EXPECT_GT(s->psnr_db[0], 55.0);  // its own keyframe
}

TEST(Encoder, BadCapturesFailBeforeAnyFileAppears) {
  const fs::path dir = temp_dir("bad");
  const Capture good = open(small_capture());
  auto expect_fails = [&](const Capture& c, const EncoderOptions& o, const std::string& what) {
    const fs::path out = dir / "out.t3dv";
    auto s = encode_capture(c, out.string(), o);
    EXPECT_FALSE(s.ok()) << what;
    if (!s.ok()) {
      EXPECT_NE(s.status().message().find(what), std::string::npos) << s.status().message();
    }
    EXPECT_FALSE(fs::exists(out)) << what;
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find("out.t3dv"), std::string::npos)
          << e.path();  // no temporary left behind either
  };
  // A missing frame.
  Capture missing = good;
  missing.frame_paths[4] = (dir / "frame_gone.obj").string();
  expect_fails(missing, {}, "frame_gone.obj");
  // Labels for another frame count.
  EncoderOptions wrong_labels;
  std::ofstream(dir / "labels.json") << R"({"fps": 25, "frames": [{"label": "a"}]})";
  wrong_labels.labels_path = (dir / "labels.json").string();
  expect_fails(good, wrong_labels, "labels.json");
  // One frame in millimetres.
  auto mesh = read_mesh(good.frame_paths[2]);
  ASSERT_TRUE(mesh.ok());
  for (auto& p : mesh->positions) p *= 1000.0f;
  mesh->materials.clear();
  mesh->submeshes.clear();
  ASSERT_TRUE(write_obj(*mesh, (dir / "mm.obj").string()).ok());
  Capture mixed = good;
  mixed.frame_paths[2] = (dir / "mm.obj").string();
  expect_fails(mixed, {}, "mixed units");
  // An unreadable texture (the keyframe's material points at garbage).
  const fs::path broken = temp_dir("badtex");
  for (const auto& e : fs::directory_iterator(small_capture()))
    fs::copy(e.path(), broken / e.path().filename());
  std::ofstream(broken / "texture.png", std::ios::trunc) << "not a png";
  expect_fails(open(broken), {}, "texture.png");
  // Options out of range.
  EncoderOptions q;
  q.quality = 10;
  expect_fails(good, q, "quality must be in 0..9");
  for (double bad : {-2.0, std::nan(""), double(INFINITY)}) {
    EncoderOptions k;
    k.keyframe_error_mm = bad;
    expect_fails(good, k, "keyframe error must be");
  }
  for (double bad : {-1.0, 101.0, std::nan("")}) {
    EncoderOptions c;
    c.advanced.coarse_keyframe_factor = bad;
    expect_fails(good, c, "coarse keyframe factor must be in [0, 100]");
  }
}

TEST(Encoder, SimplifiedKeyframesCostLessAndStayClose) {
  // A 2 mm bound (0.4 of the metric's 5 mm voxel) against every vertex kept: fewer keyframe
  // vertices, fewer KFRM, SKIN and RESD bytes, and the frames still close.
  const fs::path dir = temp_dir("simplify");
  EncoderOptions all, fewer;
  all.keyframe_error_mm = 0;
  fewer.keyframe_error_mm = 2;
  const EncodeSummary s_all = encode(small_capture(), dir / "all.t3dv", all);
  const EncodeSummary s_fewer = encode(small_capture(), dir / "fewer.t3dv", fewer);
  for (const char* chunk : {"KFRM", "SKIN", "RESD"})
    EXPECT_LT(s_fewer.chunk_bytes.at(chunk), s_all.chunk_bytes.at(chunk)) << chunk;
  auto vertices = [](const fs::path& file) {
    auto d = Decoder::open(file.string());
    EXPECT_TRUE(d.ok());
    DecodedFrame out;
    EXPECT_TRUE(d->decode(FrameIndex(0), out, false).ok());
    return out.positions.size();
  };
  EXPECT_LT(vertices(dir / "fewer.t3dv"), vertices(dir / "all.t3dv"));
  auto mean = [](const EncodeSummary& s) {
    double m = 0;
    for (double p : s.psnr_db) m += std::min(p, 100.0);
    return m / double(s.psnr_db.size());
  };
  EXPECT_GT(mean(s_fewer), mean(s_all) - 3.0) << mean(s_all);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace t3dv
