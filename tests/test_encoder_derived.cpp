// Derived keyframes (format 2.0, spec/t3dv-format-2.md) end to end: an encode that
// derives keyframes writes a 2.0 file whose every frame decodes to exactly what the encoder
// measured, in order and by random access, for any thread count; a skim of it keeps its chains;
// without the option the file is 1.0. Label slow: three encodes of a 30k-triangle capture (a
// derived keyframe follows the surface only on meshes as fine as a studio's: on 4k triangles
// its own frame loses ~11 dB and none is kept).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include "encoder_test_util.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/format.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"
#include "t3dv/skim_transcode.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace encoder_test;

/// A capture of fast, continuous motion (no holds): the encoder opens a keyframe every few
/// frames, which is where derived keyframes pay (written once).
const fs::path& fast_capture() {
  static const fs::path dir = [] {
    const fs::path d = temp_dir("fast_capture");
    std::ofstream(d / "fast.script")
        << "dance 0.8 speed=1.3 blend=0.3\nspin 0.6 blend=0.3\njump 0.6 speed=1.2 blend=0.3\n";
    SynthOptions o;
    o.frames = 24;
    o.triangles = 30000;
    o.seed = 2;
    o.script_path = (d / "fast.script").string();
    EXPECT_TRUE(write_synth_capture(o, d.string()).ok());
    return d;
  }();
  return dir;
}

TEST(Encoder, DerivedKeyframesDecodeAsTheEncoderMeasured) {
  const fs::path dir = temp_dir("derived");
  EncoderOptions o;
  o.advanced.derive_keyframes = true;
  const EncodeSummary s = encode(fast_capture(), dir / "d.t3dv", o);
  ASSERT_GT(s.derived_keyframe_count, 0u) << s.keyframe_count << " keyframes";
  EXPECT_LT(s.derived_keyframe_count, s.keyframe_count);  // the first is coded
  auto reader = ContainerReader::open((dir / "d.t3dv").string());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ(reader->header().version_major, format::kVersionMajorDerived);
  EXPECT_EQ(reader->count_chunks(format::kChunkDerivedKeyframe), s.derived_keyframe_count);
  EXPECT_EQ(reader->count_chunks(format::kChunkSkin) + s.derived_keyframe_count,
            reader->keyframe_count());
  EXPECT_TRUE(reader->verify().ok());
  // Every frame, in order and in a shuffled order with no keyframe cache (each derived
  // keyframe's chain rebuilt from its coded root): what the encoder measured, bit for bit.
  auto seq = Decoder::open((dir / "d.t3dv").string());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  const Capture cap = open(fast_capture());
  std::vector<std::vector<std::uint8_t>> bytes;
  DecodedFrame frame;
  for (std::uint32_t f = 0; f < seq->frame_count(); ++f) {
    ASSERT_TRUE(seq->decode(FrameIndex(f), frame).ok()) << f;
    bytes.push_back(frame.canonical_bytes());
    auto src = read_mesh(cap.frame_paths[f]);
    ASSERT_TRUE(src.ok());
    auto m = compare_meshes(*src, frame.to_mesh());
    ASSERT_TRUE(m.ok());
    EXPECT_DOUBLE_EQ(m->psnr_db, s.psnr_db[f]) << f;
  }
  DecoderOptions tiny;
  tiny.cache_bytes = 1;
  auto rnd = Decoder::open((dir / "d.t3dv").string(), tiny);
  ASSERT_TRUE(rnd.ok());
  std::vector<std::uint32_t> order(bytes.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(4));
  for (std::uint32_t i : order) {
    ASSERT_TRUE(rnd->decode(FrameIndex(i), frame).ok()) << i;
    EXPECT_EQ(frame.canonical_bytes(), bytes[i]) << i;
  }
  // A skim of the frames of derived keyframes only keeps their base chains, though no output
  // frame uses a base, and decodes as the source; one of coded keyframes' frames only is 1.0.
  std::vector<FrameIndex> derived_frames, coded_frames;
  std::uint32_t derived_keys_used = 0;
  std::vector<bool> seen(reader->keyframe_count(), false);
  for (std::uint32_t f = 0; f < reader->header().frame_count; ++f) {
    const KeyframeIndex k = reader->frame(FrameIndex(f)).keyframe;
    const bool derived =
        reader->chunks()[reader->keyframe_chunk(k)].type == format::kChunkDerivedKeyframe;
    (derived ? derived_frames : coded_frames).push_back(FrameIndex(f));
    if (derived && !seen[k.value()]) ++derived_keys_used;
    seen[k.value()] = true;
  }
  SkimTranscodeOptions only;
  only.timeline = derived_frames;
  auto skim = skim_transcode((dir / "d.t3dv").string(), (dir / "skim.t3dv").string(), only);
  ASSERT_TRUE(skim.ok()) << skim.status().message();
  EXPECT_GT(skim->keyframes_out, derived_keys_used);  // bases kept
  auto out = ContainerReader::open((dir / "skim.t3dv").string());
  ASSERT_TRUE(out.ok()) << out.status().message();
  EXPECT_EQ(out->header().version_major, format::kVersionMajorDerived);
  EXPECT_TRUE(out->verify().ok());
  auto dec = Decoder::open((dir / "skim.t3dv").string(), tiny);
  ASSERT_TRUE(dec.ok()) << dec.status().message();
  ASSERT_EQ(dec->frame_count(), derived_frames.size());
  for (std::uint32_t k = 0; k < derived_frames.size(); ++k) {
    if (skim->materialised[k]) continue;  // re-quantised transforms: not the source's bits
    ASSERT_TRUE(dec->decode(FrameIndex(k), frame).ok()) << k;
    EXPECT_EQ(frame.canonical_bytes(), bytes[derived_frames[k].value()]) << k;
  }
  only.timeline = coded_frames;
  ASSERT_TRUE(skim_transcode((dir / "d.t3dv").string(), (dir / "coded.t3dv").string(), only).ok());
  auto coded = ContainerReader::open((dir / "coded.t3dv").string());
  ASSERT_TRUE(coded.ok()) << coded.status().message();
  EXPECT_EQ(coded->header().version_major, format::kVersionMajor);
  EXPECT_EQ(coded->count_chunks(format::kChunkDerivedKeyframe), 0u);

  // The derive stage's closest-point queries run in parallel; the file does not depend on it.
  EncoderOptions one = o;
  one.threads = 1;
  encode(fast_capture(), dir / "d1.t3dv", one);
  EXPECT_EQ(file_bytes(dir / "d1.t3dv"), file_bytes(dir / "d.t3dv"));

  // Without the option the same capture is a 1.0 file.
  const EncodeSummary plain = encode(fast_capture(), dir / "p.t3dv");
  EXPECT_EQ(plain.derived_keyframe_count, 0u);
  auto p = ContainerReader::open((dir / "p.t3dv").string());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->header().version_major, format::kVersionMajor);
  EXPECT_LT(s.file_bytes, plain.file_bytes);
}

}  // namespace
}  // namespace t3dv
