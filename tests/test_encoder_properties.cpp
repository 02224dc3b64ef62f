// The encoder's properties that take several encodes of a small synth capture (label slow, not
// run under the sanitizers): residuals never make a frame worse, the tail guard lifts frames far
// under the mean, the output is deterministic across thread counts, store level 1
// interpolates, labels.json only changes the dictionary chunk, and only keyframes serving few
// frames are tried coarser.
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
  off.advanced.tail_rounds = 0;
  on.advanced.tail_margin_db = off.advanced.tail_margin_db = 1.0;
  on.advanced.tail_rounds = 3;
  const EncodeSummary s_off = encode(small_capture(), dir / "off.t3dv", off);
  const EncodeSummary s_on = encode(small_capture(), dir / "on.t3dv", on);
  const std::size_t allowed = std::size_t(std::floor(on.advanced.tail_share * 24));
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

TEST(Encoder, DeterministicForAnyThreadCount) {
  const fs::path dir = temp_dir("determinism");
  EncoderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  encode(small_capture(), dir / "j1.t3dv", one);
  encode(small_capture(), dir / "j2.t3dv", two);
  EXPECT_EQ(file_bytes(dir / "j1.t3dv"), file_bytes(dir / "j2.t3dv"));
}

TEST(Encoder, OnlyKeyframesServingFewFramesAreTriedCoarser) {
  // The trial changes keyframes only (the frames' assignment stays): one serving more than
  // coarse_keyframe_frames frames is the same KFRM as with the trial off, one serving fewer has
  // at most as many vertices, and some got coarser (the premise: the trial has work here).
  const fs::path dir = temp_dir("coarse");
  EncoderOptions off;
  off.advanced.coarse_keyframe_factor = 0;
  encode(small_capture(), dir / "off.t3dv", off);
  auto reader_off = ContainerReader::open((dir / "off.t3dv").string());
  ASSERT_TRUE(reader_off.ok()) << reader_off.status().message();
  auto served = [](const ContainerReader& r) {
    std::vector<std::uint32_t> n(r.keyframe_count());
    for (std::uint32_t f = 0; f < r.header().frame_count; ++f)
      ++n[r.frame(FrameIndex(f)).keyframe.value()];
    return n;
  };
  const std::vector<std::uint32_t> n_off = served(*reader_off);
  std::vector<std::uint32_t> sorted = n_off;
  std::sort(sorted.begin(), sorted.end());
  EncoderOptions on;
  on.advanced.coarse_keyframe_factor = 4;
  on.advanced.coarse_keyframe_frames = sorted[sorted.size() / 2];  // both branches are taken
  encode(small_capture(), dir / "on.t3dv", on);
  auto reader_on = ContainerReader::open((dir / "on.t3dv").string());
  ASSERT_TRUE(reader_on.ok()) << reader_on.status().message();
  ASSERT_EQ(served(*reader_on), n_off);
  auto vertices = [](const ContainerReader& r, std::uint32_t k) {
    auto bytes = r.read_keyframe(KeyframeIndex(k));
    EXPECT_TRUE(bytes.ok());
    auto chunk = parse_keyframe_chunk(*bytes, r.texture_count());
    EXPECT_TRUE(chunk.ok());
    return chunk.ok() ? chunk->vertex_count : 0;
  };
  std::uint32_t coarser = 0;
  for (std::uint32_t k = 0; k < n_off.size(); ++k) {
    if (n_off[k] > on.advanced.coarse_keyframe_frames) {
      EXPECT_EQ(reader_on->read_keyframe(KeyframeIndex(k)).value(),
                reader_off->read_keyframe(KeyframeIndex(k)).value())
          << k;
    } else {
      EXPECT_LE(vertices(*reader_on, k), vertices(*reader_off, k)) << k;
      coarser += vertices(*reader_on, k) < vertices(*reader_off, k);
    }
  }
  EXPECT_GT(coarser, 0u);
  fs::remove_all(dir);
}

TEST(Encoder, PaperModeKeyframesTakeQualityOnesBound) {
  // Paper mode's default simplification bound is quality 1's (half its 4 mm step): the same
  // file as that bound given explicitly, and fewer keyframe bytes than a finer bound.
  const fs::path dir = temp_dir("paper_bound");
  EncoderOptions by_default, explicit_2mm, finer;
  by_default.quality = explicit_2mm.quality = finer.quality = 0;
  explicit_2mm.keyframe_error_mm = residual_step_mm(1) / 2;
  finer.keyframe_error_mm = 0.5;
  const EncodeSummary d = encode(small_capture(), dir / "default.t3dv", by_default);
  encode(small_capture(), dir / "2mm.t3dv", explicit_2mm);
  const EncodeSummary f = encode(small_capture(), dir / "finer.t3dv", finer);
  EXPECT_EQ(file_bytes(dir / "default.t3dv"), file_bytes(dir / "2mm.t3dv"));
  ASSERT_TRUE(d.chunk_bytes.count("KFRM") && f.chunk_bytes.count("KFRM"));
  EXPECT_LT(d.chunk_bytes.at("KFRM"), f.chunk_bytes.at("KFRM"));
}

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

}  // namespace
}  // namespace t3dv
