// Container round trip, random access, writer atomicity, must-decode and must-fail golden files.
#include <gtest/gtest.h>

#include <cstdlib>

#include "t3dv/container.h"
#include "test_container_util.h"

namespace t3dv {
namespace {

using namespace test;
namespace fs = std::filesystem;

const std::string kGoldenDir = std::string(T3DV_TEST_DATA_DIR) + "/container";

std::vector<std::uint8_t> payload_of(const ContainerReader& r, std::uint32_t chunk) {
  auto p = r.read_chunk(chunk);
  EXPECT_TRUE(p.ok()) << p.status().to_string();
  return p.ok() ? *p : std::vector<std::uint8_t>{};
}

void expect_sample_content(const ContainerReader& r, const SampleSpec& spec) {
  const FileHeader& h = r.header();
  EXPECT_EQ(h.version_major, format::kVersionMajor);
  EXPECT_EQ(h.fps_num, 30000u);
  EXPECT_EQ(h.fps_den, 1001u);
  EXPECT_NEAR(h.fps(), 29.97, 1e-3);
  EXPECT_EQ(h.frame_count, spec.frames);
  EXPECT_EQ(h.profile, format::kProfileBaseline);
  EXPECT_EQ((h.flags & format::kFileFlagFaststart) != 0, spec.faststart);
  EXPECT_EQ(r.keyframe_count(), 2u);
  EXPECT_EQ(r.texture_count(), 2u);
  EXPECT_EQ(r.record_slots(), format::kRecordSlots);
  ASSERT_GE(r.chunks().size(), 3u);
  EXPECT_EQ(r.chunks().front().type, format::kChunkHeader);
  EXPECT_EQ(r.chunks().back().type, format::kChunkTrailer);
  EXPECT_EQ(r.chunks().back().offset + format::kTrailerChunkBytes, r.file_bytes());
  if (spec.faststart) {
    EXPECT_EQ(r.chunks()[1].type, format::kChunkIndex);
  }
  for (std::uint32_t t = 0; t < 2; ++t) {
    auto p = r.read_texture(t);
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    EXPECT_EQ(*p, sample_texture(t));
    auto tex = parse_texture_chunk(*p);
    ASSERT_TRUE(tex.ok()) << tex.status().to_string();
    EXPECT_EQ(tex->width, 64u << t);
    EXPECT_EQ(tex->height, 32u << t);
  }
  for (std::uint32_t k = 0; k < 2; ++k) {
    auto p = r.read_keyframe(KeyframeIndex(k));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, sample_keyframe(k));
    auto kf = parse_keyframe_chunk(*p, r.texture_count());
    ASSERT_TRUE(kf.ok()) << kf.status().to_string();
    EXPECT_EQ(kf->submeshes.size(), k == 0 ? 1u : 2u);
    EXPECT_EQ(kf->submeshes[0].texture, k);
    EXPECT_EQ(kf->submeshes[0].draco.size(), 57u + 11 * k);
  }
  for (std::uint32_t i = 0; i < spec.frames; ++i) {
    const FrameEntry e = r.frame(FrameIndex(i));
    EXPECT_EQ(e.keyframe, KeyframeIndex(sample_keyframe_of(i))) << i;
    auto x = r.read_record(FrameIndex(i), format::kSlotTransforms);
    ASSERT_TRUE(x.ok()) << x.status().to_string();
    EXPECT_EQ(*x, sample_transform_record(i)) << i;
    EXPECT_EQ(r.chunks()[e.records[0].chunk].type, format::kChunkTransforms);
    auto res = r.read_record(FrameIndex(i), format::kSlotResiduals);
    ASSERT_TRUE(res.ok());
    if (sample_has_residual(i)) {
      EXPECT_EQ(*res, sample_residual_record(i));
      EXPECT_EQ(e.residual_intra, FrameIndex(sample_intra_of(i)));
    } else {
      EXPECT_TRUE(res->empty());
      EXPECT_FALSE(e.residual_intra.valid());
      EXPECT_FALSE(e.records[1].present());
    }
  }
  const std::uint32_t dict = r.find_chunk(format::kChunkDictionary);
  ASSERT_NE(dict, format::kNone);
  auto summary = parse_dictionary_summary(payload_of(r, dict));
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->class_count, kSampleClasses);
  EXPECT_TRUE(r.verify().ok()) << r.verify().to_string();
}

TEST(Container, RoundTripStandardLayout) {
  TempDir dir;
  const std::string p = dir.file("a.t3dv");
  ASSERT_TRUE(write_sample(p).ok());
  auto r = ContainerReader::open(p);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  expect_sample_content(*r, {});
  EXPECT_EQ(r->file_bytes(), fs::file_size(p));
  // Only the final file remains in the directory (no temporary files left behind).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
}

TEST(Container, RoundTripFaststartLayout) {
  TempDir dir;
  const std::string p = dir.file("a.t3dv");
  SampleSpec spec;
  spec.faststart = true;
  ASSERT_TRUE(write_sample(p, spec).ok());
  auto r = ContainerReader::open(p);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  expect_sample_content(*r, spec);
  EXPECT_EQ(r->chunks()[1].offset,
            format::kPreambleBytes + format::kChunkHeaderBytes + format::kHeadPayloadBytes);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
  // Same content as the standard layout: same payloads, same size.
  const auto standard = sample_bytes();
  EXPECT_EQ(r->file_bytes(), standard.size());
}

TEST(Container, RoundTripFromMemoryAndSplitStreams) {
  SampleSpec spec;
  spec.stream_chunk_bytes = 64;  // forces many XFRM / RESD chunks
  const auto bytes = sample_bytes(spec);
  ASSERT_FALSE(bytes.empty());
  auto r = ContainerReader::open(std::span<const std::uint8_t>(bytes));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_GT(r->count_chunks(format::kChunkTransforms), 3u);
  EXPECT_GT(r->count_chunks(format::kChunkResiduals), 1u);
  expect_sample_content(*r, spec);
}

TEST(Container, WriterIsDeterministic) {
  EXPECT_EQ(sample_bytes(), sample_bytes());
}

TEST(Container, EveryByteIsInsideAChunk) {
  // Chunks tile the file from the preamble to the end: no unchecked gap anywhere.
  const auto b = sample_bytes();
  auto r = ContainerReader::open(std::span<const std::uint8_t>(b));
  ASSERT_TRUE(r.ok());
  std::uint64_t at = format::kPreambleBytes;
  for (const ChunkInfo& c : r->chunks()) {
    EXPECT_EQ(c.offset, at);
    EXPECT_EQ(c.offset % format::kAlignment, 0u);
    at = c.payload_offset() + c.payload_bytes + ((8 - (c.payload_bytes & 7)) & 7);
  }
  EXPECT_EQ(at, b.size());
}

TEST(Container, DestroyedWriterLeavesNothing) {
  TempDir dir;
  const std::string p = dir.file("never.t3dv");
  {
    WriterOptions o;
    o.frame_count = 1;
    auto w = ContainerWriter::create(p, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkTexture, sample_texture(0)).ok());
    EXPECT_FALSE(fs::exists(p));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::is_empty(dir.path));
}

TEST(Container, FailedFinishLeavesNothing) {
  TempDir dir;
  const std::string p = dir.file("bad.t3dv");
  for (int which = 0; which < 3; ++which) {
    WriterOptions o;
    o.frame_count = 2;
    o.faststart = which == 2;
    auto w = ContainerWriter::create(p, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkKeyframe, sample_keyframe(0)).ok());
    FrameRecordSpec fr;
    fr.keyframe = KeyframeIndex(which == 0 ? 0 : 1);  // 1: out of range
    ASSERT_TRUE(w->add_frame(fr).ok());
    if (which != 0) {
      ASSERT_TRUE(w->add_frame(fr).ok());
    }
    const Status s = w->finish();
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find(which == 0 ? "1 frames added" : "keyframe 1 out of range"),
              std::string::npos)
        << s.message();
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(fs::is_empty(dir.path));
    EXPECT_FALSE(w->finish().ok());  // the writer stays closed
  }
}

TEST(Container, FinishReplacesAtomically) {
  TempDir dir;
  const std::string p = dir.file("a.t3dv");
  write_all(p, {1, 2, 3});
  {
    WriterOptions o;
    o.frame_count = 1;
    auto w = ContainerWriter::create(p, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkTexture, sample_texture(0)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkKeyframe, sample_keyframe(0)).ok());
    EXPECT_EQ(read_all(p), (std::vector<std::uint8_t>{1, 2, 3}));  // untouched until finish
    FrameRecordSpec fr;
    fr.keyframe = KeyframeIndex(0);
    ASSERT_TRUE(w->add_frame(fr).ok());
    ASSERT_TRUE(w->finish().ok());
  }
  auto r = ContainerReader::open(p);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->verify().ok()) << r->verify().to_string();
}

TEST(Container, WriterRejectsBadArguments) {
  TempDir dir;
  WriterOptions o;
  o.fps_num = 0;
  EXPECT_EQ(ContainerWriter::create(dir.file("a.t3dv"), o).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ContainerWriter::create(dir.file("missing/a.t3dv"), {}).status().code(),
            StatusCode::kNotFound);
  o = {};
  o.limits.max_chunk_bytes = 100;
  auto w = ContainerWriter::create(dir.file("a.t3dv"), o);
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->add_chunk(format::kChunkIndex, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(w->add_chunk(format::fourcc("1abc"), {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(w->add_chunk(format::kChunkTexture, std::vector<std::uint8_t>(101)).status().code(),
            StatusCode::kInvalidArgument);
  ASSERT_TRUE(w->finish().ok());  // rejected calls wrote nothing; the file is still valid
  EXPECT_TRUE(ContainerReader::open(dir.file("a.t3dv")).ok());
}

TEST(Container, RandomAccessDamageIsLocal) {
  // A damaged record: open succeeds, other frames read fine, that frame and verify fail.
  auto b = sample_bytes();
  auto clean = ContainerReader::open(std::span<const std::uint8_t>(b));
  ASSERT_TRUE(clean.ok());
  const RecordRef ref = clean->frame(FrameIndex(5)).records[0];
  const std::uint64_t at = clean->chunks()[ref.chunk].payload_offset() + ref.offset;
  std::vector<std::uint8_t> damaged = b;
  damaged[at + 1] ^= 0x01;
  auto r = ContainerReader::open(std::span<const std::uint8_t>(damaged));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->read_record(FrameIndex(4), 0).ok());
  EXPECT_TRUE(r->read_record(FrameIndex(6), 0).ok());
  auto bad = r->read_record(FrameIndex(5), 0);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kCorrupt);
  EXPECT_NE(bad.status().message().find("record of frame 5 slot 0: checksum mismatch"),
            std::string::npos)
      << bad.status().message();
  EXPECT_FALSE(r->read_chunk(ref.chunk).ok());
  const Status v = r->verify();
  EXPECT_EQ(v.code(), StatusCode::kCorrupt);
  EXPECT_NE(v.message().find("XFRM chunk: payload checksum mismatch"), std::string::npos)
      << v.message();
}

TEST(Container, OverflowingCountsWithUnboundedLimits) {
  // With every limit lifted, the arithmetic itself must catch sizes that do not fit.
  DecoderLimits huge;
  huge.max_frames = huge.max_chunk_count = huge.max_record_slots = 0xFFFFFFFFu;
  huge.max_chunk_bytes = ~std::uint64_t(0);
  auto b = sample_bytes();
  const IndexLayout ix = index_layout(b);
  {
    auto m = b;
    put_u32(m, ix.payload + 8, 0xFFFFFFFFu);  // record slots
    put_u32(m, ix.payload + 4, 0xFFFFFFFFu);  // frame count
    put_u32(m, f::kPreambleBytes + f::kChunkHeaderBytes + 16, 0xFFFFFFFFu);
    reseal(m);
    auto r = ContainerReader::open(std::span<const std::uint8_t>(m), huge);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("need an overflowing count of"), std::string::npos)
        << r.status().message();
  }
  {
    auto m = b;
    put_u64(m, ix.chunk_table + 2 * f::kChunkEntryBytes + 16, ~std::uint64_t(0) - 7);
    reseal(m);
    auto r = ContainerReader::open(std::span<const std::uint8_t>(m), huge);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("extends past the end of the file"), std::string::npos)
        << r.status().message();
  }
}

TEST(Container, LimitsAreEnforced) {
  const auto b = sample_bytes();
  DecoderLimits l;
  l.max_frames = 10;
  auto r = ContainerReader::open(std::span<const std::uint8_t>(b), l);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  EXPECT_NE(r.status().message().find("24 frames, more than the limit of 10"), std::string::npos);
  l = {};
  l.max_chunk_count = 5;
  EXPECT_EQ(ContainerReader::open(std::span<const std::uint8_t>(b), l).status().code(),
            StatusCode::kLimitExceeded);
  l = {};
  l.max_chunk_bytes = 64;
  EXPECT_EQ(ContainerReader::open(std::span<const std::uint8_t>(b), l).status().code(),
            StatusCode::kLimitExceeded);
  l = {};
  l.max_texture_width = 100;  // the second texture is 128 wide: found by verify
  auto ok = ContainerReader::open(std::span<const std::uint8_t>(b), l);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->verify().code(), StatusCode::kLimitExceeded);
}

TEST(Container, PayloadParsersRejectMalformedTables) {
  auto kf = sample_keyframe(1);
  EXPECT_TRUE(parse_keyframe_chunk(kf, 2).ok());
  auto bad = kf;
  put_u32(bad, 0, 0x10000000u);  // submesh count far past the payload
  EXPECT_EQ(parse_keyframe_chunk(bad, 2).status().code(), StatusCode::kLimitExceeded);
  bad = kf;
  put_u32(bad, 0, 3);  // three entries do not fit before the bitstreams
  EXPECT_FALSE(parse_keyframe_chunk(bad, 2).ok());
  bad = kf;
  put_u64(bad, f::kKeyframePrefixBytes + f::kSubmeshEntryBytes + 32, 16);  // overlaps the table
  EXPECT_NE(parse_keyframe_chunk(bad, 2).status().message().find("overlaps"), std::string::npos);
  bad = kf;
  put_u32(bad, 4, 1);  // vertex total disagrees with the submeshes
  EXPECT_NE(parse_keyframe_chunk(bad, 2).status().message().find("sum to"), std::string::npos);
  auto tex = sample_texture(0);
  auto t = tex;
  put_u32(t, 0, 7);
  EXPECT_EQ(parse_texture_chunk(t).status().code(), StatusCode::kUnsupported);
  t = tex;
  t[17] = 'X';
  EXPECT_NE(parse_texture_chunk(t).status().message().find("PNG signature"), std::string::npos);
  t = tex;
  put_u32(t, 8, 0);
  EXPECT_FALSE(parse_texture_chunk(t).ok());
  EXPECT_FALSE(parse_dictionary_summary(std::vector<std::uint8_t>(7)).ok());
}

// Format 2.0 (spec/t3dv-format-2.md): keyframes are numbered over KFRM and KDRV, the j-th SKIN
// belongs to the j-th KFRM, KDRV needs a 2.0 file, and a 1.0 file holding one is rejected.
TEST(Container, DerivedKeyframesNumberAndBelongToVersion2) {
  TempDir dir;
  const std::string p = dir.file("v2.t3dv");
  {
    WriterOptions o;
    o.frame_count = 3;
    auto v1 = ContainerWriter::create(dir.file("v1.t3dv"), o);
    ASSERT_TRUE(v1.ok());
    const std::vector<std::uint8_t> kdrv(24, 1);
    EXPECT_EQ(v1->add_chunk(format::kChunkDerivedKeyframe, kdrv).status().code(),
              StatusCode::kInvalidArgument);
    o.version_major = format::kVersionMajorDerived;
    auto w = ContainerWriter::create(p, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkTexture, sample_texture(0)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkTexture, sample_texture(1)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkKeyframe, sample_keyframe(0)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkDerivedKeyframe, kdrv).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkKeyframe, sample_keyframe(1)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkSkin, std::vector<std::uint8_t>(8, 2)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkSkin, std::vector<std::uint8_t>(8, 3)).ok());
    for (std::uint32_t k = 0; k < 3; ++k) {
      FrameRecordSpec fr;
      fr.keyframe = KeyframeIndex(k);
      ASSERT_TRUE(w->add_frame(fr).ok());
    }
    ASSERT_TRUE(w->finish().ok());
  }
  auto r = ContainerReader::open(p);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->header().version_major, format::kVersionMajorDerived);
  ASSERT_EQ(r->keyframe_count(), 3u);
  EXPECT_EQ(r->chunks()[r->keyframe_chunk(KeyframeIndex(1))].type, format::kChunkDerivedKeyframe);
  EXPECT_EQ(r->skin_chunk(KeyframeIndex(1)), format::kNone);
  EXPECT_EQ(r->skin_chunk(KeyframeIndex(0)), r->find_chunk(format::kChunkSkin, 0));
  EXPECT_EQ(r->skin_chunk(KeyframeIndex(2)), r->find_chunk(format::kChunkSkin, 1));
  EXPECT_EQ(r->keyframe_chunk(KeyframeIndex(3)), format::kNone);
  const Status verified = r->verify();
  EXPECT_TRUE(verified.ok()) << verified.message();
  // The same bytes saying 1.0: KDRV is then an unknown critical chunk.
  auto bytes = read_all(p);
  bytes[8] = std::uint8_t(format::kVersionMajor);
  reseal(bytes);
  auto old = ContainerReader::open(std::span<const std::uint8_t>(bytes));
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(old.status().message().find("unknown critical chunk KDRV"), std::string::npos)
      << old.status().message();
  bytes[8] = 3;  // a major this reader does not read
  reseal(bytes);
  EXPECT_EQ(ContainerReader::open(std::span<const std::uint8_t>(bytes)).status().code(),
            StatusCode::kUnsupported);
}

TEST(Container, TypeRules) {
  EXPECT_TRUE(format::is_critical(format::kChunkKeyframe));
  EXPECT_FALSE(format::is_critical(format::kChunkDictionary));
  EXPECT_FALSE(format::is_critical(format::kChunkSkim));
  EXPECT_TRUE(format::is_valid_type(format::fourcc("ab12")));
  EXPECT_FALSE(format::is_valid_type(format::fourcc("1abc")));
  EXPECT_FALSE(format::is_valid_type(format::fourcc("ab c")));
  EXPECT_EQ(format::type_name(format::kChunkTrailer), "TRLR");
  EXPECT_EQ(format::type_name(0x00000001u), "0x00000001");
}

// --- golden files: tests/data/container/ is generated by golden_cases() -----------------------

TEST(ContainerGolden, FilesMatchTheGenerator) {
  // T3DV_UPDATE_GOLDENS=1 rewrites them (after a deliberate format change, with a changelog
  // entry in spec/t3dv-format.md).
  const bool update = std::getenv("T3DV_UPDATE_GOLDENS") != nullptr;
  for (const GoldenCase& g : golden_cases()) {
    const std::string path = kGoldenDir + "/" + g.name + ".t3dv";
    ASSERT_FALSE(g.bytes.empty()) << g.name;
    EXPECT_LE(g.bytes.size(), 1u << 20) << g.name;
    if (update) {
      fs::create_directories(kGoldenDir);
      write_all(path, g.bytes);
    }
    EXPECT_EQ(read_all(path), g.bytes) << path << " differs from its generator";
  }
}

TEST(ContainerGolden, EachFileHasItsOutcome) {
  for (const GoldenCase& g : golden_cases()) {
    SCOPED_TRACE(g.name);
    const std::string path = kGoldenDir + "/" + g.name + ".t3dv";
    auto r = ContainerReader::open(path);
    if (!g.open_ok) {
      ASSERT_FALSE(r.ok());
      EXPECT_EQ(r.status().code(), g.code) << r.status().to_string();
      EXPECT_NE(r.status().message().find(g.message), std::string::npos) << r.status().message();
      EXPECT_EQ(r.status().message().rfind(path, 0), 0u) << "the message names the file";
      continue;
    }
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    const Status v = r->verify();
    if (g.verify_ok) {
      EXPECT_TRUE(v.ok()) << v.to_string();
    } else {
      ASSERT_FALSE(v.ok());
      EXPECT_EQ(v.code(), g.code) << v.to_string();
      EXPECT_NE(v.message().find(g.message), std::string::npos) << v.message();
    }
  }
}

TEST(ContainerGolden, AcceptedVariants) {
  {
    auto r = ContainerReader::open(kGoldenDir + "/unknown_ancillary.t3dv");
    ASSERT_TRUE(r.ok());
    const std::uint32_t i = r->find_chunk(format::fourcc("zanc"));
    ASSERT_NE(i, format::kNone);
    EXPECT_FALSE(r->chunks()[i].known);
    expect_sample_content(*r, {});
  }
  {
    auto r = ContainerReader::open(kGoldenDir + "/newer_minor.t3dv");
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(r->header().version_minor, 9);
    EXPECT_EQ(r->frame(FrameIndex(0)).flags, 4u);
    EXPECT_TRUE(r->verify().ok());
  }
  {
    auto r = ContainerReader::open(kGoldenDir + "/valid_faststart.t3dv");
    ASSERT_TRUE(r.ok());
    SampleSpec s;
    s.faststart = true;
    expect_sample_content(*r, s);
  }
}

}  // namespace
}  // namespace t3dv
