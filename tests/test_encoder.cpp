// The encoder and decoder end to end on small synth captures: files verify, every frame
// decodes, what the decoder outputs is what the encoder measured (bit-exact reconstruction),
// residuals never make a frame worse, the tail guard lifts frames far under the mean, the
// output is deterministic across thread counts, seeking
// equals sequential decoding, labels.json only feeds labels, and bad captures fail before any
// file appears.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "scratch_dir.h"
#include "t3dv/analysis_file.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"
#include "t3dv/synth.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return test::scratch_dir("t3dv_encoder_" + name);
}

/// A small capture shared by the tests of this binary (written once).
const fs::path& small_capture() {
  static const fs::path dir = [] {
    // Two poses, each held for a while: classes with several frames, as in a real capture.
    const fs::path d = temp_dir("capture");
    std::ofstream(d / "two.script") << "stand 0.5\nraise_arms 0.5\n";
    SynthOptions o;
    o.frames = 24;
    o.triangles = 2500;
    o.seed = 3;
    o.script_path = (d / "two.script").string();
    EXPECT_TRUE(write_synth_capture(o, d.string()).ok());
    return d;
  }();
  return dir;
}

Capture open(const fs::path& dir) {
  auto c = open_capture(dir.string());
  EXPECT_TRUE(c.ok()) << c.status().message();
  return *c;
}

EncodeSummary encode(const fs::path& capture, const fs::path& out, EncoderOptions o = {}) {
  o.psnr_samples = 2;
  auto s = encode_capture(open(capture), out.string(), o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : EncodeSummary{};
}

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  auto b = read_file_bytes(p.string());
  EXPECT_TRUE(b.ok());
  return b.ok() ? *b : std::vector<std::uint8_t>{};
}

#ifndef T3DV_ENCODER_SLOW_TESTS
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
#endif

#ifdef T3DV_ENCODER_SLOW_TESTS
TEST(Encoder, ResidualsNeverMakeAFrameWorse) {
  const fs::path dir = temp_dir("residuals");
  // The same keyframe meshes in both (each quality has its own simplification bound).
  EncoderOptions paper, q5;
  paper.quality = 0;
  paper.keyframe_error_mm = q5.keyframe_error_mm = 0.5;
  const EncodeSummary s0 = encode(small_capture(), dir / "q0.t3dv", paper);
  const EncodeSummary s5 = encode(small_capture(), dir / "q5.t3dv", q5);
  ASSERT_EQ(s0.psnr_db.size(), s5.psnr_db.size());
  ASSERT_EQ(s5.psnr_without_residual_db.size(), s5.psnr_db.size());
  double m0 = 0, m5 = 0;
  for (std::size_t f = 0; f < s0.psnr_db.size(); ++f) {
    EXPECT_GE(s5.psnr_db[f], s0.psnr_db[f]) << f;
    EXPECT_GE(s5.psnr_db[f], s5.psnr_without_residual_db[f]) << f;  // the guard, per frame
    EXPECT_EQ(s0.psnr_without_residual_db[f], s0.psnr_db[f]) << f;  // no residual layer
    m0 += s0.psnr_db[f];
    m5 += s5.psnr_db[f];
  }
  EXPECT_GT(m5, m0);  // and on average they help
  EXPECT_EQ(s0.chunk_bytes.count("RESD") ? s0.chunk_bytes.at("RESD") : 0u, 0u);
  EXPECT_LT(fs::file_size(dir / "q0.t3dv"), fs::file_size(dir / "q5.t3dv"));
}
#endif

#ifdef T3DV_ENCODER_SLOW_TESTS
TEST(Encoder, TheTailGuardLiftsFramesFarUnderTheMean) {
  // A 1 dB margin puts this capture's ordinary spread in the "tail", so the guard has work.
  const fs::path dir = temp_dir("tail");
  auto under = [](const EncodeSummary& s, double margin) {
    double mean = 0;
    for (double p : s.psnr_db) mean += std::min(p, 100.0);
    mean /= double(s.psnr_db.size());
    std::size_t n = 0;
    for (double p : s.psnr_db) n += std::min(p, 100.0) < mean - margin;
    return n;
  };
  EncoderOptions off, on;
  off.tail_rounds = 0;
  on.tail_margin_db = off.tail_margin_db = 1.0;
  on.tail_rounds = 3;
  const EncodeSummary s_off = encode(small_capture(), dir / "off.t3dv", off);
  const EncodeSummary s_on = encode(small_capture(), dir / "on.t3dv", on);
  const std::size_t allowed = std::size_t(std::floor(on.tail_share * 24));
  ASSERT_GT(under(s_off, 1.0), allowed);  // the premise: there is a tail to lift
  EXPECT_LT(under(s_on, 1.0), under(s_off, 1.0));
  EXPECT_GT(s_on.keyframe_count, s_off.keyframe_count);
  // What the decoder outputs is still what the encoder measured, new keyframes included.
  auto dec = Decoder::open((dir / "on.t3dv").string());
  ASSERT_TRUE(dec.ok()) << dec.status().message();
  const Capture cap = open(small_capture());
  DecodedFrame out;
  for (std::uint32_t f = 0; f < 24; ++f) {
    ASSERT_TRUE(dec->decode(FrameIndex(f), out).ok());
    auto src = read_mesh(cap.frame_paths[f]);
    ASSERT_TRUE(src.ok());
    auto m = compare_meshes(*src, out.to_mesh());
    ASSERT_TRUE(m.ok());
    EXPECT_DOUBLE_EQ(m->psnr_db, s_on.psnr_db[f]) << f;
  }
  fs::remove_all(dir);
}
#endif

#ifdef T3DV_ENCODER_SLOW_TESTS
TEST(Encoder, DeterministicForAnyThreadCount) {
  const fs::path dir = temp_dir("determinism");
  EncoderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  encode(small_capture(), dir / "j1.t3dv", one);
  encode(small_capture(), dir / "j2.t3dv", two);
  EXPECT_EQ(file_bytes(dir / "j1.t3dv"), file_bytes(dir / "j2.t3dv"));
}
#endif

#ifndef T3DV_ENCODER_SLOW_TESTS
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
#endif

#ifdef T3DV_ENCODER_SLOW_TESTS
TEST(Encoder, StoreLevelOneInterpolates) {
  // A held pose: the frames a level-1 skim drops are those of long runs of one class.
  const fs::path dir = temp_dir("level1");
  const fs::path capture = dir / "hold";
  std::ofstream(dir / "hold.script") << "stand 1.6\n";
  SynthOptions so;
  so.frames = 30;
  so.triangles = 5000;
  so.script_path = (dir / "hold.script").string();
  ASSERT_TRUE(write_synth_capture(so, capture.string()).ok());
  const EncodeSummary s0 = encode(capture, dir / "l0.t3dv");
  EncoderOptions o;
  o.store_level = 1;
  const EncodeSummary s1 = encode(capture, dir / "l1.t3dv", o);
  EXPECT_LT(s1.stored_frames, s0.stored_frames);
  auto dec = Decoder::open((dir / "l1.t3dv").string());
  ASSERT_TRUE(dec.ok());
  const Capture cap = open(capture);
  DecodedFrame f;
  std::uint32_t interpolated = 0;
  double loss = 0;
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    ASSERT_TRUE(dec->decode(FrameIndex(i), f).ok()) << i;
    if (!f.interpolated) continue;
    ++interpolated;
    auto src = read_mesh(cap.frame_paths[i]);
    ASSERT_TRUE(src.ok());
    auto m = compare_meshes(*src, f.to_mesh());
    ASSERT_TRUE(m.ok());
    loss += s0.psnr_db[i] - m->psnr_db;
  }
  EXPECT_EQ(interpolated, s1.frame_count - s1.stored_frames);
  if (interpolated) {
    EXPECT_LT(loss / interpolated, 6.0);
  }
}
#endif

#ifdef T3DV_ENCODER_SLOW_TESTS
TEST(Encoder, LabelsOnlyChangeTheDictionaryChunk) {
  const fs::path dir = temp_dir("labels");
  auto j = nlohmann::json::parse(std::ifstream(small_capture() / "labels.json"));
  for (auto& f : j["frames"]) f.erase("joints");
  std::ofstream(dir / "stripped.json") << j.dump();
  EncoderOptions full, stripped;
  full.labels_path = (small_capture() / "labels.json").string();
  stripped.labels_path = (dir / "stripped.json").string();
  encode(small_capture(), dir / "full.t3dv", full);
  encode(small_capture(), dir / "stripped.t3dv", stripped);
  EXPECT_EQ(file_bytes(dir / "full.t3dv"), file_bytes(dir / "stripped.t3dv"));
  // Without labels, only the dict chunk differs.
  encode(small_capture(), dir / "none.t3dv");
  auto a = ContainerReader::open((dir / "full.t3dv").string());
  auto b = ContainerReader::open((dir / "none.t3dv").string());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->chunks().size(), b->chunks().size());
  for (std::uint32_t c = 0; c < a->chunks().size(); ++c) {
    const std::uint32_t type = a->chunks()[c].type;
    if (type == format::kChunkDictionary || type == format::kChunkIndex ||
        type == format::kChunkTrailer)
      continue;
    EXPECT_EQ(*a->read_chunk(c), *b->read_chunk(c)) << format::type_name(type);
  }
}
#endif

#ifndef T3DV_ENCODER_SLOW_TESTS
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
#endif

#ifndef T3DV_ENCODER_SLOW_TESTS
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
}

TEST(Encoder, SimplifiedKeyframesCostLessAndStayClose) {
  // A 2 mm bound (0.4 of the metric's 5 mm voxel) against every vertex kept:
  // fewer keyframe vertices, fewer KFRM, SKIN and RESD bytes, and the frames still close.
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
#endif

}  // namespace
}  // namespace t3dv
