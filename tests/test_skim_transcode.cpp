// skim_transcode and `t3dv skim` on a small synth capture with repetitions, encoded at store
// level 1 (so the file has interpolated transform records and predicted residual chains):
// every level's output has that level's timeline, verifies, and decodes byte-identically to the
// source frames (materialised frames within the quantisation bound); level 0 is the identity;
// skims of skims work; explicit timelines exercise materialisation and intra re-coding; bad
// input fails with a clear error and no output file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scratch_dir.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/codec_payloads.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/internal/synth.h"
#include "t3dv/io.h"
#include "t3dv/skim.h"
#include "t3dv/skim_transcode.h"
#include "t3dv/stored_dictionary.h"
#include "tool_run.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return test::scratch_dir("t3dv_skim_" + name);
}

/// The source file at store level 1 (or 0: every frame stored, with predicted residual chains),
/// encoded once per build of this binary (ctest runs every case in its own process; the cache
/// directory is keyed by the binary's modification time).
fs::path encode_source(std::uint32_t store_level, bool per_frame_atlas = false) {
  {
    struct stat st {};
    ::stat("/proc/self/exe", &st);
    const fs::path d = fs::temp_directory_path() /
                       ("t3dv_skim_fixture_" + std::to_string(std::int64_t(st.st_mtime)));
    const fs::path out =
        d / ("source" + std::to_string(store_level) + (per_frame_atlas ? "_atlas" : "") + ".t3dv");
    if (ContainerReader::open(out.string()).ok()) return out;
    fs::create_directories(d);
    const fs::path cap = d / ("capture_" + std::to_string(::getpid()));
    fs::create_directories(cap);
    // Two poses alternating: classes with long runs and cycles shorter than 2 s (level 2 cuts).
    std::ofstream(cap / "two.script") << "stand 0.3 blend=0.08\nraise_arms 0.3 blend=0.08\n";
    SynthOptions so;
    so.frames = 32;
    so.triangles = 1500;
    so.seed = 1;
    so.script_path = (cap / "two.script").string();
    so.per_frame_atlas = per_frame_atlas;  // one texture per keyframe
    EXPECT_TRUE(write_synth_capture(so, cap.string()).ok());
    auto capture = open_capture(cap.string());
    EXPECT_TRUE(capture.ok());
    EncoderOptions eo;
    eo.tau = 0.25;
    eo.store_level = store_level;
    eo.advanced.max_interpolation_error_mm =
        1000;  // drop every frame level 1 may drop: many anchors
    eo.advanced.refine_rounds = 0;
    // Long residual chains to cut: no tail guard giving the worst frames keyframes of their own.
    eo.advanced.tail_rounds = 0;
    eo.advanced.psnr_samples = 1;
    eo.threads = 2;
    auto s = encode_capture(*capture, out.string(), eo);  // atomic: concurrent runs are safe
    EXPECT_TRUE(s.ok()) << s.status().message();
    fs::remove_all(cap);
    return out;
  }
}

const fs::path& source_file() {
  static const fs::path file = encode_source(1);
  return file;
}

const fs::path& source_file_all_stored() {
  static const fs::path file = encode_source(0);
  return file;
}

std::vector<std::vector<std::uint8_t>> decode_all(const fs::path& p) {
  auto dec = Decoder::open(p.string());
  EXPECT_TRUE(dec.ok()) << dec.status().message();
  std::vector<std::vector<std::uint8_t>> out;
  if (!dec.ok()) return out;
  DecodedFrame f;
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    const Status s = dec->decode(FrameIndex(i), f, false);
    EXPECT_TRUE(s.ok()) << p << " frame " << i << ": " << s.message();
    out.push_back(f.canonical_bytes());
  }
  return out;
}

std::vector<DecodedFrame> decode_frames(const fs::path& p) {
  auto dec = Decoder::open(p.string());
  EXPECT_TRUE(dec.ok());
  std::vector<DecodedFrame> out;
  if (!dec.ok()) return out;
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    out.emplace_back();
    EXPECT_TRUE(dec->decode(FrameIndex(i), out.back(), false).ok());
  }
  return out;
}

std::vector<SkimLevel> skims_of(const fs::path& p) {
  auto r = ContainerReader::open(p.string());
  EXPECT_TRUE(r.ok());
  auto k = read_stored_skims(*r, r->header().frame_count);
  EXPECT_TRUE(k.ok()) << k.status().message();
  return k.ok() ? *k : std::vector<SkimLevel>{};
}

/// Per frame: 0 stored, 1 interpolated (the kind byte of its XFRM record).
std::vector<int> transform_kinds(const fs::path& p) {
  auto r = ContainerReader::open(p.string());
  EXPECT_TRUE(r.ok());
  std::vector<int> kinds;
  for (std::uint32_t i = 0; i < r->header().frame_count; ++i) {
    auto b = r->read_record(FrameIndex(i), format::kSlotTransforms);
    EXPECT_TRUE(b.ok() && !b->empty());
    kinds.push_back(b.ok() && !b->empty() ? (*b)[0] : -1);
  }
  return kinds;
}

/// Full validation as `t3dv verify` does it: framing and checksums, dict and skim chunks, and
/// every frame decoded.
void expect_verifies(const fs::path& p) {
  auto r = ContainerReader::open(p.string());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->verify().ok());
  auto d = read_stored_dictionary(*r);
  EXPECT_TRUE(d.ok()) << d.status().message();
  auto k = read_stored_skims(*r, r->header().frame_count);
  EXPECT_TRUE(k.ok()) << k.status().message();
  EXPECT_EQ(decode_all(p).size(), r->header().frame_count);
}

/// The bound of a materialised frame: each component of a translation is off by at most half
/// the step (2e-5 m, the encoder's default), each rotation by at most 2.5e-4 rad (smallest-three
/// with 15-bit components), which moves a vertex at most 2.5e-4 · its distance to the pivot
/// (bounded by the frame's extent); skinning is a convex combination of the bones' motions.
double materialised_bound(const DecodedFrame& f) {
  Vec3f lo = f.positions[0], hi = f.positions[0];
  for (const Vec3f& p : f.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = double((hi - lo).norm());
  return std::sqrt(3.0) / 2.0 * double(EncoderOptions{}.advanced.translation_step) +
         2.5e-4 * extent + 1e-6;
}

double max_vertex_distance(const DecodedFrame& a, const DecodedFrame& b) {
  EXPECT_EQ(a.positions.size(), b.positions.size());
  double worst = 0;
  for (std::size_t v = 0; v < std::min(a.positions.size(), b.positions.size()); ++v)
    worst = std::max(worst, double((a.positions[v] - b.positions[v]).norm()));
  return worst;
}

/// Output frame k decodes to source frame timeline[k]: byte-identically, or within the bound
/// when materialised. A texture ordinal may differ (unused textures are dropped) when the two
/// textures are the same image. Returns the largest deviation of a materialised frame.
double expect_frames_match(const fs::path& src, const fs::path& out,
                           const SkimTranscodeSummary& s) {
  const auto a = decode_frames(src);
  auto b = decode_frames(out);
  auto da = Decoder::open(src.string()), db = Decoder::open(out.string());
  EXPECT_TRUE(da.ok() && db.ok());
  EXPECT_EQ(b.size(), s.timeline.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(b.size(), s.timeline.size()); ++k) {
    const DecodedFrame& ref = a[s.timeline[k].value()];
    EXPECT_EQ(b[k].submeshes.size(), ref.submeshes.size());
    for (std::size_t i = 0; i < std::min(b[k].submeshes.size(), ref.submeshes.size()); ++i) {
      std::uint32_t& t = b[k].submeshes[i].texture;
      if (t == ref.submeshes[i].texture || t == format::kNone) continue;
      auto ta = da->texture(ref.submeshes[i].texture), tb = db->texture(t);
      EXPECT_TRUE(ta.ok() && tb.ok() && ta->bytes == tb->bytes) << out << " frame " << k;
      t = ref.submeshes[i].texture;
    }
    if (!s.materialised[k]) {
      EXPECT_EQ(b[k].canonical_bytes(), ref.canonical_bytes()) << out << " frame " << k;
    } else {
      EXPECT_EQ(b[k].triangles, ref.triangles);
      EXPECT_EQ(b[k].uvs, ref.uvs);
      const double d = max_vertex_distance(b[k], ref);
      EXPECT_LE(d, materialised_bound(ref)) << out << " frame " << k;
      worst = std::max(worst, d);
    }
  }
  return worst;
}

SkimTranscodeSummary transcode(const fs::path& in, const fs::path& out, SkimTranscodeOptions o) {
  auto s = skim_transcode(in.string(), out.string(), o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : SkimTranscodeSummary{};
}

SkimTranscodeOptions level(std::uint32_t l) {
  SkimTranscodeOptions o;
  o.level = l;
  return o;
}

TEST(SkimTranscode, TheFixtureExercisesEveryRecordKind) {
  const auto kinds = transform_kinds(source_file());
  EXPECT_GT(std::count(kinds.begin(), kinds.end(), int(format::kTransformInterpolated)), 4);
  const auto skims = skims_of(source_file());
  ASSERT_EQ(skims.size(), 4u);
  EXPECT_LT(skims[2].timeline.size(), skims[1].timeline.size());  // level 2 cuts something
}

TEST(SkimTranscode, EachLevelHasItsTimelineAndDecodesAsTheSource) {
  const fs::path dir = temp_dir("levels");
  const auto skims = skims_of(source_file());
  ASSERT_EQ(skims.size(), 4u);
  for (std::uint32_t l = 0; l < 4; ++l) {
    const fs::path out = dir / ("level" + std::to_string(l) + ".t3dv");
    const SkimTranscodeSummary s = transcode(source_file(), out, level(l));
    EXPECT_EQ(s.level, l);
    EXPECT_EQ(s.frames_in, 32u);
    EXPECT_EQ(s.frames_out, skims[l].timeline.size());
    EXPECT_EQ(s.timeline, skims[l].timeline);
    EXPECT_DOUBLE_EQ(s.ratio, 32.0 / double(s.frames_out));
    EXPECT_EQ(s.bytes_out, fs::file_size(out));
    expect_verifies(out);
    expect_frames_match(source_file(), out, s);
    // The skim levels cut whole class runs: nothing needs materialising, and interpolated
    // records survive.
    EXPECT_EQ(s.materialised_frames, 0u);
    const auto kinds = transform_kinds(out);
    EXPECT_EQ(std::uint32_t(std::count(kinds.begin(), kinds.end(), 0)), s.stored_frames);
    EXPECT_GT(std::count(kinds.begin(), kinds.end(), 1), 0);
    // The output's level 1 stores exactly the frames with stored records; its level 0 is all.
    const auto out_skims = skims_of(out);
    ASSERT_EQ(out_skims.size(), 4u);
    EXPECT_EQ(out_skims[0].timeline.size(), s.frames_out);
    EXPECT_EQ(out_skims[1].timeline.size(), s.frames_out);
    std::vector<FrameIndex> stored;
    for (std::uint32_t k = 0; k < kinds.size(); ++k)
      if (kinds[k] == 0) stored.push_back(FrameIndex(k));
    EXPECT_EQ(out_skims[1].stored, stored);
    if (l < 2) {
      EXPECT_LE(s.bytes_out, s.bytes_in);
    } else {
      EXPECT_LT(s.bytes_out, s.bytes_in);
    }
  }
  // Level 0 is the identity, to the byte.
  auto a = read_file_bytes(source_file().string()),
       b = read_file_bytes((dir / "level0.t3dv").string());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
}

// A newer minor's input (conformance vector newer_minor: version 1.1, non-zero reserved fields in
// every KFRM, TEXR, XFRM and RESD payload) is read with its reserved fields ignored; the output
// says 1.0, so they are written as zero: it verifies and decodes as the source.
TEST(SkimTranscode, ANewerMinorInputGivesAValidOutput) {
  const fs::path dir = temp_dir("newer_minor");
  const fs::path in = fs::path(T3DV_SOURCE_DIR) / "conformance" / "vectors" / "newer_minor.t3dv";
  for (std::uint32_t l = 1; l < 4; ++l) {
    const fs::path out = dir / ("level" + std::to_string(l) + ".t3dv");
    const SkimTranscodeSummary s = transcode(in, out, level(l));
    expect_verifies(out);
    expect_frames_match(in, out, s);
  }
}

TEST(SkimTranscode, DictionaryIsRemappedOntoTheOutput) {
  const fs::path dir = temp_dir("dict");
  const fs::path out = dir / "l2.t3dv";
  const SkimTranscodeSummary s = transcode(source_file(), out, level(2));
  auto ri = ContainerReader::open(source_file().string());
  auto ro = ContainerReader::open(out.string());
  ASSERT_TRUE(ri.ok() && ro.ok());
  auto di = read_stored_dictionary(*ri);
  auto d = read_stored_dictionary(*ro);
  ASSERT_TRUE(di.ok() && d.ok()) << d.status().message();
  ASSERT_EQ(d->dict.frame_count(), s.frames_out);
  ASSERT_EQ(d->dict.class_count(), di->dict.class_count());  // cuts never empty a class
  for (std::uint32_t k = 0; k < s.frames_out; ++k)
    EXPECT_EQ(d->dict.frame_class[k], di->dict.frame_class[s.timeline[k].value()]);
  std::uint64_t transitions = 0;
  for (const auto& t : d->dict.graph.counts()) transitions += t.count;
  EXPECT_EQ(transitions, s.frames_out - 1);
  for (std::uint32_t c = 0; c < d->dict.class_count(); ++c) {
    EXPECT_EQ(d->dict.classes[c].label, di->dict.classes[c].label);
    EXPECT_EQ(d->dict.classes[c].leader_descriptor, di->dict.classes[c].leader_descriptor);
    EXPECT_EQ(d->dict.frame_class[d->dict.classes[c].leader.value()], ClusterIndex(c));
  }
  EXPECT_EQ(d->dict.tau, di->dict.tau);
  EXPECT_EQ(ro->header().fps_num, ri->header().fps_num);
  EXPECT_EQ(ro->header().fps_den, ri->header().fps_den);
}

TEST(SkimTranscode, TargetRatioPicksTheNearestSkim) {
  const fs::path dir = temp_dir("ratio");
  const auto skims = skims_of(source_file());
  ASSERT_EQ(skims.size(), 4u);
  SkimTranscodeOptions one;
  one.target_ratio = 1.0;
  const SkimTranscodeSummary s1 = transcode(source_file(), dir / "r1.t3dv", one);
  EXPECT_EQ(s1.frames_out, 32u);
  EXPECT_EQ(s1.level, 1u);
  SkimTranscodeOptions big;
  big.target_ratio = 100.0;
  const SkimTranscodeSummary sb = transcode(source_file(), dir / "r100.t3dv", big);
  EXPECT_EQ(sb.timeline, skims[3].timeline);  // every cut applied: level 3's timeline
  expect_verifies(dir / "r100.t3dv");
  expect_frames_match(source_file(), dir / "r100.t3dv", sb);
  // A ratio between: the nearest of the prefixes, at least as near as levels 1 and 3.
  SkimTranscodeOptions mid;
  mid.target_ratio = 0.5 * (1.0 + sb.ratio);
  const SkimTranscodeSummary sm = transcode(source_file(), dir / "rmid.t3dv", mid);
  EXPECT_LE(std::abs(sm.ratio - *mid.target_ratio), std::abs(1.0 - *mid.target_ratio) + 1e-12);
  EXPECT_LE(std::abs(sm.ratio - *mid.target_ratio), std::abs(sb.ratio - *mid.target_ratio) + 1e-12);
  expect_frames_match(source_file(), dir / "rmid.t3dv", sm);
}

TEST(SkimTranscode, SkimOfASkim) {
  const fs::path dir = temp_dir("twice");
  const SkimTranscodeSummary s2 = transcode(source_file(), dir / "l2.t3dv", level(2));
  // Level 0 of a skim is that skim; its level 1 keeps its timeline.
  const SkimTranscodeSummary s20 = transcode(dir / "l2.t3dv", dir / "l2_l0.t3dv", level(0));
  EXPECT_EQ(decode_all(dir / "l2_l0.t3dv"), decode_all(dir / "l2.t3dv"));
  EXPECT_EQ(s20.frames_out, s2.frames_out);
  // Its own level 3, composed, still decodes as the source.
  const SkimTranscodeSummary s23 = transcode(dir / "l2.t3dv", dir / "l2_l3.t3dv", level(3));
  EXPECT_EQ(s23.frames_out, skims_of(dir / "l2.t3dv")[3].timeline.size());
  expect_verifies(dir / "l2_l3.t3dv");
  SkimTranscodeSummary composed = s23;
  for (std::size_t k = 0; k < composed.timeline.size(); ++k)
    composed.timeline[k] = s2.timeline[s23.timeline[k].value()];
  expect_frames_match(source_file(), dir / "l2_l3.t3dv", composed);
}

TEST(SkimTranscode, ExplicitTimelinesMaterialiseAndMakeResidualsIntra) {
  const fs::path dir = temp_dir("explicit");
  // Every other frame (cuts inside runs: anchors and residual bases disappear), and a range
  // starting in the middle of a run (frames renumbered, residual bases kept).
  std::vector<FrameIndex> odd, range;
  for (std::uint32_t f = 0; f < 32; f += 2) odd.push_back(FrameIndex(f));
  for (std::uint32_t f = 2; f < 23; ++f) range.push_back(FrameIndex(f));
  double worst = 0;
  std::uint32_t materialised = 0, intra = 0, predicted = 0;
  for (const fs::path& src : {source_file(), source_file_all_stored()}) {
    for (const auto* tl : {&odd, &range}) {
      SkimTranscodeOptions o;
      o.timeline = *tl;
      const fs::path out = dir / ((tl == &odd ? "odd_" : "range_") + src.stem().string() + ".t3dv");
      const SkimTranscodeSummary s = transcode(src, out, o);
      EXPECT_EQ(s.level, kExplicitTimeline);
      EXPECT_EQ(s.timeline, *tl);
      expect_verifies(out);
      worst = std::max(worst, expect_frames_match(src, out, s));
      materialised += s.materialised_frames;
      intra += s.residuals_made_intra;
      const auto kinds = transform_kinds(out);
      EXPECT_EQ(std::uint32_t(std::count(kinds.begin(), kinds.end(), 0)), s.stored_frames);
      auto r = ContainerReader::open(out.string());
      ASSERT_TRUE(r.ok());
      for (std::uint32_t k = 0; k < s.frames_out; ++k) {
        auto b = r->read_record(FrameIndex(k), format::kSlotResiduals);
        ASSERT_TRUE(b.ok());
        predicted += !b->empty() && (*b)[0] == format::kResidualPredicted;
      }
    }
  }
  EXPECT_GT(predicted, 0u);  // a predicted record kept with its base renumbered
  EXPECT_GT(materialised, 0u);
  EXPECT_GT(intra, 0u);
  std::printf(
      "materialised frames: %u, worst vertex deviation %.3g m; residuals made intra: %u, "
      "kept predicted: %u\n",
      materialised, worst, intra, predicted);
  // Not increasing, out of range, empty: rejected.
  for (std::vector<FrameIndex> bad :
       {std::vector<FrameIndex>{FrameIndex(3), FrameIndex(3)},
        std::vector<FrameIndex>{FrameIndex(32)}, std::vector<FrameIndex>{}}) {
    SkimTranscodeOptions o;
    o.timeline = bad;
    auto s = skim_transcode(source_file().string(), (dir / "bad.t3dv").string(), o);
    EXPECT_FALSE(s.ok());
    EXPECT_FALSE(fs::exists(dir / "bad.t3dv"));
  }
}

TEST(SkimTranscode, TexturesOfDroppedKeyframesAreDropped) {
  const fs::path src = encode_source(0, true);
  const fs::path dir = temp_dir("textures");
  auto in = Decoder::open(src.string());
  ASSERT_TRUE(in.ok());
  ASSERT_GE(in->keyframe_count(), 2u);
  ASSERT_EQ(in->texture_count(), in->keyframe_count());
  // The frames of the last keyframe only.
  const KeyframeIndex last(in->keyframe_count() - 1);
  SkimTranscodeOptions o;
  o.timeline.emplace();
  for (std::uint32_t f = 0; f < in->frame_count(); ++f)
    if (internal::decoder_container(*in).frame(FrameIndex(f)).keyframe == last)
      o.timeline->push_back(FrameIndex(f));
  ASSERT_FALSE(o.timeline->empty());
  const fs::path out = dir / "last.t3dv";
  const SkimTranscodeSummary s = transcode(src, out, o);
  EXPECT_EQ(s.keyframes_out, 1u);
  EXPECT_EQ(s.textures_out, 1u);
  EXPECT_EQ(s.textures_in, in->texture_count());
  expect_verifies(out);
  expect_frames_match(src, out, s);  // the same frames, texture ordinals renumbered
  auto o_dec = Decoder::open(out.string());
  ASSERT_TRUE(o_dec.ok());
  DecodedFrame a, b;
  ASSERT_TRUE(in->decode(s.timeline[0], a, false).ok());
  ASSERT_TRUE(o_dec->decode(FrameIndex(0), b, false).ok());
  ASSERT_FALSE(a.submeshes.empty());
  const std::uint32_t t_in = a.submeshes[0].texture, t_out = b.submeshes[0].texture;
  ASSERT_NE(t_in, format::kNone);
  EXPECT_EQ(t_out, 0u);
  auto ti = in->texture(t_in), to = o_dec->texture(t_out);
  ASSERT_TRUE(ti.ok() && to.ok());
  EXPECT_EQ(ti->bytes, to->bytes);
}

// --- the command line --------------------------------------------------------------------------

using ::t3dv::test::run_tool;
using ::t3dv::test::ToolRun;

TEST(SkimCli, JsonSummaryAndVerify) {
  const fs::path dir = temp_dir("cli");
  const std::string out = (dir / "l2.t3dv").string();
  ToolRun r = run_tool("skim " + source_file().string() + " --level 2 -o " + out + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"level", "frames_in", "frames_out", "ratio", "stored_frames",
                          "materialised_frames", "bytes_in", "bytes_out"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["level"], 2);
  EXPECT_EQ(j["frames_in"], 32);
  EXPECT_EQ(j["frames_out"], skims_of(source_file())[2].timeline.size());
  EXPECT_EQ(j["bytes_out"], fs::file_size(out));
  ToolRun v = run_tool("verify " + out);
  EXPECT_EQ(v.code, 0) << v.err;
  ToolRun t = run_tool("skim " + source_file().string() + " --target-ratio 1.5 -o " +
                       (dir / "r.t3dv").string());
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("skim level"), std::string::npos);
}

TEST(SkimCli, BadInputFailsClearlyWithNoOutput) {
  const fs::path dir = temp_dir("cli_bad");
  const std::string src = source_file().string();
  const std::string out = (dir / "out.t3dv").string();
  struct Case {
    std::string args;
    int code;
    std::string says;  // a substring of the error
  };
  // A corrupt copy: one byte flipped in the middle (a keyframe or record payload).
  const fs::path corrupt = dir / "corrupt.t3dv";
  fs::copy_file(src, corrupt);
  {
    auto bytes = read_file_bytes(corrupt.string());
    ASSERT_TRUE(bytes.ok());
    (*bytes)[bytes->size() / 2] ^= 0x5A;
    ASSERT_TRUE(write_file_atomic(corrupt.string(), bytes->data(), bytes->size()).ok());
  }
  const Case cases[] = {
      {"skim " + (dir / "missing.t3dv").string() + " --level 1 -o " + out, 1, "missing.t3dv"},
      {"skim " + corrupt.string() + " --level 2 -o " + out, 1, "corrupt.t3dv"},
      {"skim " + src + " --level 4 -o " + out, 2, "level"},
      {"skim " + src + " --target-ratio 0.5 -o " + out, 2, "target-ratio"},
      {"skim " + src + " --level 1 --target-ratio 2 -o " + out, 2, "excludes"},
      {"skim " + src + " -o " + out, 2, "--level"},
      {"skim " + src + " --level 1 -o " + src, 2, "is the input"},
  };
  const auto before = read_file_bytes(src);
  for (const Case& c : cases) {
    ToolRun r = run_tool(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // The input is untouched, and nothing else was left in the directory.
  const auto after = read_file_bytes(src);
  ASSERT_TRUE(before.ok() && after.ok());
  EXPECT_EQ(*after, *before);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);  // corrupt.t3dv
}

TEST(SkimTranscode, LibraryRejectsBadOptions) {
  const fs::path dir = temp_dir("opts");
  const std::string out = (dir / "o.t3dv").string();
  SkimTranscodeOptions none, both, bad_level, bad_ratio, nan_ratio;
  both.level = 1;
  both.target_ratio = 2;
  bad_level.level = 4;
  bad_ratio.target_ratio = 0.99;
  nan_ratio.target_ratio = std::nan("");
  for (const auto& o : {none, both, bad_level, bad_ratio, nan_ratio}) {
    auto s = skim_transcode(source_file().string(), out, o);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << s.status().message();
    EXPECT_FALSE(fs::exists(out));
  }
  auto same = skim_transcode(source_file().string(), source_file().string(), level(1));
  EXPECT_FALSE(same.ok());
  auto missing = skim_transcode((dir / "nope.t3dv").string(), out, level(1));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("nope.t3dv"), std::string::npos);
  auto no_dir = skim_transcode(source_file().string(), (dir / "no" / "o.t3dv").string(), level(1));
  EXPECT_FALSE(no_dir.ok());
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace t3dv
