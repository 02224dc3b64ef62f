// Push streams (spec/t3dv-format.md §6.4) on the conformance vectors: a frame is reported
// decodable exactly when the last byte of the last chunk its decode reads has arrived (computed
// here independently, from the complete file's index and the records' prefixes as the spec lays
// them out), decodes then bit-identically to the whole file, and everything else is "need more
// input", never an error or a guess. Plus the failures a stream can meet: truncation, bytes
// after the end, a damaged trailer or payload; the C interface; keyframe prefetch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "conformance_vectors.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/t3dv.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
namespace f = format;

using test::file_bytes;
using test::kVectors;
using test::valid_vectors;

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
         std::uint32_t(b[at + 3]) << 24;
}

std::uint64_t chunk_end(const ChunkInfo& c) {
  return c.payload_offset() + c.payload_bytes + (8 - c.payload_bytes % 8) % 8;
}

// The oracle: per frame, the byte count after which every chunk its decode reads has arrived
// (§6.4 item 3), from the complete file. The links are read at the offsets of §7.3 / §7.4.
std::vector<std::uint64_t> needed_bytes(const ContainerReader& r) {
  const auto chunks = r.chunks();
  const std::uint32_t n = r.header().frame_count;
  std::vector<std::uint64_t> need(n, 0);
  auto use_chunk = [&](std::uint32_t i, std::uint32_t c) {
    need[i] = std::max(need[i], chunk_end(chunks[c]));
  };
  auto use_record = [&](std::uint32_t i, std::uint32_t j, std::uint32_t slot) {
    const RecordRef& ref = r.frame(FrameIndex(j)).records[slot];
    if (!ref.present()) return std::vector<std::uint8_t>{};
    use_chunk(i, ref.chunk);
    return *r.read_record(FrameIndex(j), slot);
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    // Keyframe k is the k-th KFRM or KDRV; a derived one needs its base chain, down to a coded
    // root and the SKIN of that KFRM (spec/t3dv-format-2.md §2, §6).
    KeyframeIndex k = r.frame(FrameIndex(i)).keyframe;
    for (;;) {
      const std::uint32_t c = r.keyframe_chunk(k);
      use_chunk(i, c);
      if (chunks[c].type != f::kChunkDerivedKeyframe) break;
      k = KeyframeIndex(u32_at(*r.read_chunk(c), 0));
    }
    use_chunk(i, r.skin_chunk(k));
    const auto xfrm = use_record(i, i, f::kSlotTransforms);
    if (xfrm.size() == 16 && xfrm[0] == f::kTransformInterpolated) {
      use_record(i, u32_at(xfrm, 4), f::kSlotTransforms);
      use_record(i, u32_at(xfrm, 8), f::kSlotTransforms);
    }
    for (std::uint32_t at = i;;) {
      const auto resd = use_record(i, at, f::kSlotResiduals);
      if (resd.size() < 24 || resd[0] != f::kResidualPredicted) break;
      at = u32_at(resd, 12);
    }
  }
  return need;
}

struct Reference {
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint64_t> need;
  std::vector<std::vector<std::uint8_t>> frames;  // canonical bytes of each frame
  bool faststart = false;
};

Reference reference(const std::string& path) {
  Reference ref;
  ref.bytes = file_bytes(path);
  auto dec = Decoder::open(path);
  EXPECT_TRUE(dec.ok()) << dec.status().to_string();
  if (!dec.ok()) return ref;
  ref.need = needed_bytes(internal::decoder_container(*dec));
  ref.faststart = (dec->header().flags & f::kFileFlagFaststart) != 0;
  DecodedFrame frame;
  for (std::uint32_t i = 0; i < dec->frame_count(); ++i) {
    EXPECT_TRUE(dec->decode(FrameIndex(i), frame).ok());
    ref.frames.push_back(frame.canonical_bytes());
  }
  return ref;
}

// Checks every frame's readiness at `arrived` bytes against the oracle; decodes each frame the
// first time it is ready and compares it with the whole file's decode.
void check_frames(Decoder& dec, const Reference& ref, std::uint64_t arrived,
                  std::vector<bool>& decoded) {
  if (!dec.opened()) {
    // Only a faststart file opens early; before that no frame is ready.
    EXPECT_TRUE(!ref.faststart || arrived < ref.bytes.size()) << arrived;
    if (!ref.need.empty()) {
      EXPECT_EQ(dec.ready(FrameIndex(0)).code(), StatusCode::kNeedMoreInput) << arrived;
    }
    return;
  }
  for (std::uint32_t i = 0; i < ref.need.size(); ++i) {
    const Status s = dec.ready(FrameIndex(i));
    const bool expect = arrived >= ref.need[i];
    ASSERT_EQ(s.ok(), expect) << "frame " << i << " at " << arrived << " bytes (needs "
                              << ref.need[i] << "): " << s.to_string();
    if (!expect) {
      ASSERT_EQ(s.code(), StatusCode::kNeedMoreInput) << s.to_string();
    }
    if (expect && !decoded[i]) {
      DecodedFrame frame;
      const Status d = dec.decode(FrameIndex(i), frame);
      ASSERT_TRUE(d.ok()) << "frame " << i << ": " << d.to_string();
      EXPECT_EQ(frame.canonical_bytes(), ref.frames[i]) << "frame " << i;
      decoded[i] = true;
    }
  }
}

// Feeds the whole file, checking the readiness of every frame one byte before and at every
// chunk end (the only places it can change) and at piece boundaries of `piece` bytes.
void stream_and_check(const Reference& ref, std::uint64_t piece) {
  Decoder dec = Decoder::open_stream();
  std::vector<std::uint64_t> marks;
  {
    auto whole = ContainerReader::open(ref.bytes);
    ASSERT_TRUE(whole.ok());
    for (const ChunkInfo& c : whole->chunks()) {
      marks.push_back(chunk_end(c) - 1);
      marks.push_back(chunk_end(c));
    }
  }
  for (std::uint64_t at = piece; at < ref.bytes.size(); at += piece) marks.push_back(at);
  std::sort(marks.begin(), marks.end());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
  std::vector<bool> decoded(ref.need.size(), false);
  std::uint64_t arrived = 0;
  for (std::uint64_t mark : marks) {
    if (mark > ref.bytes.size() || mark <= arrived) continue;
    ASSERT_TRUE(dec.push({ref.bytes.data() + arrived, std::size_t(mark - arrived)}).ok());
    arrived = mark;
    check_frames(dec, ref, arrived, decoded);
    if (::testing::Test::HasFatalFailure()) return;
  }
  ASSERT_TRUE(dec.end_of_input().ok());
  ASSERT_TRUE(dec.opened());
  EXPECT_TRUE(internal::decoder_container(dec).complete());
  check_frames(dec, ref, arrived, decoded);
  EXPECT_TRUE(std::all_of(decoded.begin(), decoded.end(), [](bool b) { return b; }));
  EXPECT_TRUE(internal::decoder_container(dec).verify().ok());
}

TEST(PushStream, EveryVectorFrameIsReadyExactlyWhenItsChunksHaveArrived) {
  const auto vectors = valid_vectors();
  ASSERT_GE(vectors.size(), 10u);
  for (const std::string& path : vectors) {
    SCOPED_TRACE(path);
    const Reference ref = reference(path);
    stream_and_check(ref, 4096);
    if (HasFatalFailure()) return;
    if (ref.faststart && !ref.need.empty()) {
      const double size = double(ref.bytes.size());
      std::cout << fs::path(path).filename().string() << ": frame 0 decodable at "
                << 100.0 * double(ref.need[0]) / size << " % of the file, frame "
                << ref.need.size() / 2 << " at "
                << 100.0 * double(ref.need[ref.need.size() / 2]) / size << " %\n";
      EXPECT_LT(ref.need[0], ref.bytes.size());
    }
  }
}

// One decoder fed byte by byte, every frame checked at each arrival.
TEST(PushStream, ByteByByteOnAFaststartVector) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  ASSERT_TRUE(ref.faststart);
  Decoder dec = Decoder::open_stream();
  std::vector<bool> decoded(ref.need.size(), false);
  for (std::size_t at = 0; at < ref.bytes.size(); ++at) {
    ASSERT_TRUE(dec.push({ref.bytes.data() + at, 1}).ok()) << at;
    check_frames(dec, ref, at + 1, decoded);
    if (HasFatalFailure()) return;
  }
  EXPECT_TRUE(internal::decoder_container(dec).complete());
  EXPECT_TRUE(dec.end_of_input().ok());
}

TEST(PushStream, AStandardLayoutFileOpensAtTheEndOfInput) {
  const Reference ref = reference((kVectors / "paper.t3dv").string());
  ASSERT_FALSE(ref.faststart);
  Decoder dec = Decoder::open_stream();
  ASSERT_TRUE(dec.push(ref.bytes).ok());
  EXPECT_FALSE(dec.opened());
  EXPECT_EQ(dec.ready(FrameIndex(0)).code(), StatusCode::kNeedMoreInput);
  DecodedFrame frame;
  EXPECT_EQ(dec.decode(FrameIndex(0), frame).code(), StatusCode::kNeedMoreInput);
  ASSERT_TRUE(dec.end_of_input().ok());
  ASSERT_TRUE(dec.decode(FrameIndex(0), frame).ok());
  EXPECT_EQ(frame.canonical_bytes(), ref.frames[0]);
}

TEST(PushStream, ATruncatedStreamFailsAtTheEndOfInput) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  for (std::size_t cut : {std::size_t(10), std::size_t(200), ref.bytes.size() - 1}) {
    Decoder dec = Decoder::open_stream();
    ASSERT_TRUE(dec.push({ref.bytes.data(), cut}).ok());
    const Status s = dec.end_of_input();
    EXPECT_EQ(s.code(), StatusCode::kParseError) << cut;
    EXPECT_NE(s.message().find(cut > 200 ? "truncated" : "<stream>"), std::string::npos)
        << s.to_string();
    // Sticky: the stream stays failed.
    EXPECT_FALSE(dec.push({ref.bytes.data() + cut, 1}).ok());
    EXPECT_FALSE(dec.ready(FrameIndex(0)).ok());
    EXPECT_NE(dec.ready(FrameIndex(0)).code(), StatusCode::kNeedMoreInput);
  }
}

TEST(PushStream, BytesAfterTheEndFailTheStream) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  std::vector<std::uint8_t> longer = ref.bytes;
  longer.push_back(0);
  Decoder dec = Decoder::open_stream();
  const Status s = dec.push(longer);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_NE(s.message().find("after the end of the file"), std::string::npos) << s.to_string();
}

TEST(PushStream, ADamagedTrailerFailsTheFileAfterEarlyFrames) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  std::vector<std::uint8_t> bad = ref.bytes;
  bad[bad.size() - 20] ^= 1;  // inside TRLR's payload (the end marker)
  Decoder dec = Decoder::open_stream();
  ASSERT_TRUE(dec.push({bad.data(), bad.size() - 1}).ok());
  DecodedFrame frame;
  ASSERT_TRUE(dec.decode(FrameIndex(0), frame).ok());  // decodable before the trailer
  const Status s = dec.push({bad.data() + bad.size() - 1, 1});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("trailer"), std::string::npos) << s.to_string();
  EXPECT_FALSE(dec.decode(FrameIndex(0), frame).ok());
  EXPECT_FALSE(dec.end_of_input().ok());
}

TEST(PushStream, ADamagedPayloadFailsOnlyTheFramesThatNeedIt) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  auto whole = ContainerReader::open(ref.bytes);
  ASSERT_TRUE(whole.ok());
  // The last XFRM chunk: damage one payload byte (its header and index entries stay intact).
  std::uint32_t xfrm = f::kNone;
  for (std::uint32_t c = 0; c < whole->chunks().size(); ++c)
    if (whole->chunks()[c].type == f::kChunkTransforms) xfrm = c;
  ASSERT_NE(xfrm, f::kNone);
  std::vector<std::uint8_t> bad = ref.bytes;
  bad[whole->chunks()[xfrm].payload_offset()] ^= 0x40;
  Decoder dec = Decoder::open_stream();
  // Everything but the last byte: the damaged chunk has arrived and failed its check. (Once the
  // file is complete, readiness is trivially true and decoding reports the damage, §6.2.)
  ASSERT_TRUE(dec.push({bad.data(), bad.size() - 1}).ok());
  std::uint32_t failed = 0;
  for (std::uint32_t i = 0; i < ref.need.size(); ++i) {
    const bool uses = whole->frame(FrameIndex(i)).records[f::kSlotTransforms].chunk == xfrm;
    const Status s = dec.ready(FrameIndex(i));
    if (uses) {
      EXPECT_EQ(s.code(), StatusCode::kCorrupt) << i << ": " << s.to_string();
      ++failed;
    }
  }
  EXPECT_GT(failed, 0u);
  ASSERT_TRUE(dec.push({bad.data() + bad.size() - 1, 1}).ok());  // the trailer is intact
  DecodedFrame frame;
  for (std::uint32_t i = 0; i < ref.need.size(); ++i) {
    const bool uses = whole->frame(FrameIndex(i)).records[f::kSlotTransforms].chunk == xfrm;
    EXPECT_EQ(dec.decode(FrameIndex(i), frame).ok(), !uses) << i;
  }
}

TEST(PushStream, CInterface) {
  const Reference ref = reference((kVectors / "faststart.t3dv").string());
  t3dv_decoder* d = nullptr;
  ASSERT_EQ(t3dv_decoder_create(nullptr, &d), T3DV_OK);
  ASSERT_EQ(t3dv_decoder_open_stream(d), T3DV_OK);
  t3dv_file_info info{};
  info.struct_size = sizeof info;
  EXPECT_EQ(t3dv_get_file_info(d, &info), T3DV_NEED_MORE_INPUT);
  EXPECT_EQ(t3dv_frame_count(d), 0u);
  EXPECT_EQ(t3dv_decoder_push(d, ref.bytes.data(), std::size_t(ref.need[0] - 1)), T3DV_OK);
  ASSERT_EQ(t3dv_get_file_info(d, &info), T3DV_OK);
  EXPECT_EQ(info.frame_count, ref.need.size());
  EXPECT_EQ(info.file_bytes, ref.bytes.size());
  EXPECT_EQ(t3dv_frame_ready(d, 0), T3DV_NEED_MORE_INPUT);
  EXPECT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_NEED_MORE_INPUT);
  EXPECT_NE(std::string(t3dv_decoder_error(d)).find("need more input"), std::string::npos);
  EXPECT_EQ(t3dv_stream_bytes(d), ref.need[0] - 1);
  const std::size_t rest = ref.bytes.size() - std::size_t(ref.need[0] - 1);
  EXPECT_EQ(t3dv_decoder_push(d, ref.bytes.data() + ref.need[0] - 1, 1), T3DV_OK);
  EXPECT_EQ(t3dv_frame_ready(d, 0), T3DV_OK);
  t3dv_frame_info fi{};
  fi.struct_size = sizeof fi;
  ASSERT_EQ(t3dv_decode_frame(d, 0, 0, &fi), T3DV_OK);
  std::vector<float> positions(std::size_t(fi.vertex_count) * 3);
  ASSERT_EQ(
      t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, positions.data(), positions.size() * 4, 0),
      T3DV_OK);
  EXPECT_EQ(std::memcmp(positions.data(), ref.frames[0].data() + 16, positions.size() * 4), 0);
  EXPECT_EQ(t3dv_decoder_push(d, ref.bytes.data() + ref.need[0], rest - 1), T3DV_OK);
  EXPECT_EQ(t3dv_decoder_push_end(d), T3DV_OK);
  EXPECT_EQ(t3dv_decoder_push(d, ref.bytes.data(), 1), T3DV_ERROR_PARSE);  // past the end
  // push on a handle that is not a stream
  ASSERT_EQ(t3dv_decoder_open_memory(d, ref.bytes.data(), ref.bytes.size(), 0), T3DV_OK);
  EXPECT_EQ(t3dv_decoder_push(d, ref.bytes.data(), 1), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_frame_ready(d, 0), T3DV_OK);
  t3dv_decoder_destroy(d);
}

// Prefetch (worker and explicit) changes when keyframes are decoded, never what a frame is.
TEST(Prefetch, WorkerAndExplicitCallsDecodeTheSameFrames) {
  for (const char* name : {"revisit.t3dv", "atlas.t3dv", "cycles.t3dv"}) {
    SCOPED_TRACE(name);
    const Reference ref = reference((kVectors / name).string());
    DecoderOptions options;
    options.prefetch_frames = 16;
    auto dec = Decoder::open((kVectors / name).string(), options);
    ASSERT_TRUE(dec.ok());
    DecodedFrame frame;
    for (std::uint32_t i = 0; i < ref.frames.size(); ++i) {
      ASSERT_TRUE(dec->decode(FrameIndex(i), frame).ok());
      EXPECT_EQ(frame.canonical_bytes(), ref.frames[i]) << i;
    }
    auto plain = Decoder::open((kVectors / name).string());
    ASSERT_TRUE(plain.ok());
    auto loaded = plain->prefetch(FrameIndex(0), std::uint32_t(ref.frames.size()));
    ASSERT_TRUE(loaded.ok());
    EXPECT_EQ(*loaded, plain->keyframe_count());  // the vectors' keyframes fit the cache
    const std::uint64_t loads = plain->stats().keyframe_loads;
    for (std::uint32_t i = 0; i < ref.frames.size(); ++i) {
      ASSERT_TRUE(plain->decode(FrameIndex(i), frame).ok());
      EXPECT_EQ(frame.canonical_bytes(), ref.frames[i]) << i;
    }
    EXPECT_EQ(plain->stats().keyframe_loads, loads);  // every keyframe was already there
  }
}

// The worker prefetches while bytes are still arriving: playback in order as frames become
// ready gives the whole file's frames.
TEST(Prefetch, DuringAPushStream) {
  for (const char* name : {"faststart.t3dv", "atlas.t3dv"}) {
    SCOPED_TRACE(name);
    const Reference ref = reference((kVectors / name).string());
    DecoderOptions options;
    options.prefetch_frames = 8;
    Decoder dec = Decoder::open_stream(options);
    DecodedFrame frame;
    std::uint32_t next = 0;
    for (std::size_t at = 0; at < ref.bytes.size(); at += 1024) {
      const std::size_t n = std::min<std::size_t>(1024, ref.bytes.size() - at);
      ASSERT_TRUE(dec.push({ref.bytes.data() + at, n}).ok());
      while (next < ref.frames.size() && dec.ready(FrameIndex(next)).ok()) {
        ASSERT_TRUE(dec.decode(FrameIndex(next), frame).ok());
        EXPECT_EQ(frame.canonical_bytes(), ref.frames[next]) << next;
        ++next;
      }
    }
    ASSERT_TRUE(dec.end_of_input().ok());
    for (; next < ref.frames.size(); ++next) {
      ASSERT_TRUE(dec.decode(FrameIndex(next), frame).ok());
      EXPECT_EQ(frame.canonical_bytes(), ref.frames[next]) << next;
    }
  }
}

// A chain's depth is its own (spec/t3dv-format-2.md §7), not counted from whatever keyframe of
// it is cached: r108's frame 0 needs 65 links, its frame 1 keyframe 33 of the same chain.
TEST(Decoder, DerivationDepthIsTheChainsWhateverIsCached) {
  const std::string path = (kVectors / "reject" / "r108_kdrv_depth_65.t3dv").string();
  for (const bool middle_first : {false, true}) {
    SCOPED_TRACE(middle_first ? "keyframe 33 cached first" : "fresh decoder");
    auto dec = Decoder::open(path);
    ASSERT_TRUE(dec.ok()) << dec.status().to_string();
    DecodedFrame frame;
    if (middle_first) {
      ASSERT_TRUE(dec->decode(FrameIndex(1), frame).ok());
    }
    const Status deep = dec->decode(FrameIndex(0), frame);
    EXPECT_EQ(deep.code(), StatusCode::kLimitExceeded) << deep.to_string();
    EXPECT_TRUE(dec->decode(FrameIndex(1), frame).ok());  // 33 links are within the profile
  }
}

}  // namespace
}  // namespace t3dv
