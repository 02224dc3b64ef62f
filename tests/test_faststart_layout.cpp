// The faststart writer's segment layout: files of several shapes written from the same calls in
// both layouts read back identically (decode equivalence), frames become decodable in timeline
// order (from the index alone, faststart_needs.h), and the segment length keeps the chunk count
// within the profile's limit up to its longest files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <iostream>

#include "faststart_needs.h"
#include "t3dv/container.h"
#include "test_container_util.h"

namespace t3dv {
namespace {

using namespace test;

/// What a writer-made test file contains; records are synthetic but well-kinded (XFRM kind 0/1
/// with anchors, RESD intra/predicted with base frames), as the needs computation reads kinds.
struct Shape {
  std::string name;
  std::uint32_t frames = 60;
  std::uint32_t fps_num = 10, fps_den = 1;
  std::uint32_t keyframes = 3;
  std::uint32_t textures = 2;
  std::function<std::uint32_t(std::uint32_t)> keyframe_of = [](std::uint32_t) { return 0u; };
  /// Texture of keyframe k's first submesh (kNone: untextured).
  std::function<std::uint32_t(std::uint32_t)> texture_of = [](std::uint32_t k) { return k % 2; };
  bool interpolate = false;       ///< frames i % 4 != 0 interpolated between multiples of 4
  bool residuals = false;         ///< intra every 5 frames of a keyframe run, else predicted
  bool share = false;             ///< stored frames i % 7 == 3 reuse frame i - 1's XFRM record
  bool unreferenced = false;      ///< records no frame uses
  bool ancillary = false;         ///< dict, skim, an unknown ancillary chunk
  bool skins_after = false;       ///< all KFRM chunks, then all SKIN chunks
  bool garbage_keyframe = false;  ///< the last KFRM does not parse (its textures are unknown)
  std::uint64_t stream_chunk_bytes = 4ull << 20;
  DecoderLimits limits = {};
};

std::vector<std::uint8_t> keyframe_payload(const Shape& s, std::uint32_t k) {
  if (s.garbage_keyframe && k + 1 == s.keyframes) return pseudo_bytes(77, 13);
  const auto draco = pseudo_bytes(200 + k, 40 + k);
  KeyframeChunk kf;
  SubmeshEntry m;
  m.texture = s.texture_of(k);
  m.vertex_count = 10 + k;
  m.triangle_count = 12 + k;
  m.draco = draco;
  kf.submeshes.push_back(m);
  kf.vertex_count = m.vertex_count;
  kf.triangle_count = m.triangle_count;
  return encode_keyframe_chunk(kf);
}

std::vector<std::uint8_t> stored_transform(std::uint32_t i) {
  auto b = pseudo_bytes(1000 + i, 30 + i % 5);
  b[0] = 0;
  return b;
}
std::vector<std::uint8_t> interpolated_transform(std::uint32_t from, std::uint32_t to) {
  std::vector<std::uint8_t> b(16, 0);
  b[0] = format::kTransformInterpolated;
  put_u32(b, 4, from);
  put_u32(b, 8, to);
  return b;
}
std::vector<std::uint8_t> residual(std::uint32_t i, std::uint32_t base) {
  auto b = pseudo_bytes(5000 + i, 24 + i % 3);
  b[0] = base == format::kNone ? format::kResidualIntra : format::kResidualPredicted;
  put_u32(b, 12, base);
  return b;
}

bool interpolated(const Shape& s, std::uint32_t i) {
  const std::uint32_t a = i - i % 4, b = a + 4;
  return s.interpolate && i % 4 != 0 && b < s.frames && s.keyframe_of(a) == s.keyframe_of(i) &&
         s.keyframe_of(b) == s.keyframe_of(i);
}

Status write_shape(const std::string& path, const Shape& s, bool faststart) {
  WriterOptions o;
  o.fps_num = s.fps_num;
  o.fps_den = s.fps_den;
  o.frame_count = s.frames;
  o.faststart = faststart;
  o.stream_chunk_bytes = s.stream_chunk_bytes;
  o.limits = s.limits;
  T3DV_ASSIGN_OR_RETURN(ContainerWriter w, ContainerWriter::create(path, o));
  for (std::uint32_t t = 0; t < s.textures; ++t)
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkTexture, sample_texture(t % 3)).status());
  for (std::uint32_t k = 0; k < s.keyframes; ++k) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t ordinal,
                          w.add_chunk(format::kChunkKeyframe, keyframe_payload(s, k)));
    if (ordinal != k) return internal_error("add_chunk: KFRM ordinal " + std::to_string(ordinal));
    if (!s.skins_after)
      T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkSkin, pseudo_bytes(400 + k, 30)).status());
  }
  for (std::uint32_t k = 0; s.skins_after && k < s.keyframes; ++k)
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkSkin, pseudo_bytes(400 + k, 30)).status());
  T3DV_ASSIGN_OR_RETURN(StreamHandle xf, w.begin_stream(format::kChunkTransforms));
  T3DV_ASSIGN_OR_RETURN(StreamHandle rs, w.begin_stream(format::kChunkResiduals));
  RecordHandle previous;
  FrameIndex intra;
  std::uint32_t run = 0;
  for (std::uint32_t i = 0; i < s.frames; ++i) {
    if (s.unreferenced && i % 9 == 5)
      T3DV_RETURN_IF_ERROR(w.append_record(xf, pseudo_bytes(9000 + i, 20)).status());
    FrameRecordSpec fr;
    fr.keyframe = KeyframeIndex(s.keyframe_of(i));
    fr.records.resize(format::kRecordSlots);
    const bool new_run = i == 0 || s.keyframe_of(i) != s.keyframe_of(i - 1);
    run = new_run ? 0 : run + 1;
    if (interpolated(s, i)) {
      const std::uint32_t a = i - i % 4;
      T3DV_ASSIGN_OR_RETURN(fr.records[0], w.append_record(xf, interpolated_transform(a, a + 4)));
    } else if (s.share && i % 7 == 3 && !new_run) {
      fr.records[0] = previous;
    } else {
      T3DV_ASSIGN_OR_RETURN(fr.records[0], w.append_record(xf, stored_transform(i)));
    }
    previous = fr.records[0];
    if (s.residuals && !interpolated(s, i)) {
      const bool is_intra = new_run || run % 5 == 0 || !intra.valid();
      if (is_intra) intra = FrameIndex(i);
      std::uint32_t base = format::kNone;
      for (std::uint32_t j = i; !is_intra && j-- > intra.value();)
        if (!interpolated(s, j)) {
          base = j;
          break;
        }
      T3DV_ASSIGN_OR_RETURN(fr.records[1], w.append_record(rs, residual(i, base)));
      fr.residual_intra = intra;
    }
    T3DV_RETURN_IF_ERROR(w.add_frame(fr));
  }
  if (s.unreferenced) T3DV_RETURN_IF_ERROR(w.append_record(rs, pseudo_bytes(9999, 28)).status());
  T3DV_RETURN_IF_ERROR(w.end_stream(xf));
  T3DV_RETURN_IF_ERROR(w.end_stream(rs));
  if (s.ancillary) {
    std::vector<std::uint8_t> dict = {3, 0, 0, 0, 0, 0, 0, 0};  // class count, reserved
    const auto rest = pseudo_bytes(700, 40);
    dict.insert(dict.end(), rest.begin(), rest.end());
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkDictionary, dict).status());
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::kChunkSkim, pseudo_bytes(800, 26)).status());
    T3DV_RETURN_IF_ERROR(w.add_chunk(format::fourcc("zanc"), pseudo_bytes(600, 19)).status());
  }
  return w.finish();
}

std::vector<Shape> shapes() {
  std::vector<Shape> out;
  {
    Shape s;  // keyframes revisited out of order, textures first used by later keyframes
    s.name = "revisits";
    s.frames = 100;
    s.keyframes = 6;
    s.textures = 4;
    s.keyframe_of = [](std::uint32_t i) {
      static const std::uint32_t order[] = {3, 0, 3, 5, 1, 0, 4, 2, 5, 3, 1, 4, 0, 2, 5};
      return order[(i / 7) % 15];
    };
    s.texture_of = [](std::uint32_t k) { return (k * 3 + 1) % 4; };
    s.residuals = s.share = s.unreferenced = s.ancillary = true;
    s.stream_chunk_bytes = 150;  // segments split further at record boundaries
    out.push_back(s);
  }
  {
    Shape s;  // interpolation anchors across segment boundaries
    s.name = "interpolation";
    s.frames = 97;
    s.fps_num = 30000;
    s.fps_den = 1001;
    s.keyframes = 3;
    s.keyframe_of = [](std::uint32_t i) { return (i / 40) % 3; };
    s.interpolate = s.residuals = true;
    out.push_back(s);
  }
  {
    Shape s;
    s.name = "one_frame";
    s.frames = 1;
    s.keyframes = 1;
    s.textures = 1;
    s.residuals = s.ancillary = true;
    out.push_back(s);
  }
  {
    Shape s;  // 47 frames, S = 12: a short last segment; keyframe 1 and texture 2 unused
    s.name = "not_multiple";
    s.frames = 47;
    s.fps_num = 12;
    s.keyframes = 4;
    s.textures = 3;
    s.keyframe_of = [](std::uint32_t i) { return i < 30 ? 2u : (i < 40 ? 0u : 2u); };
    s.texture_of = [](std::uint32_t k) { return k == 0 ? format::kNone : k % 2; };
    s.share = s.residuals = true;
    out.push_back(s);
  }
  {
    Shape s;  // KFRMs then SKINs; the last KFRM unparseable (needs every texture)
    s.name = "skins_after";
    s.frames = 35;
    s.keyframes = 3;
    s.textures = 3;
    s.keyframe_of = [](std::uint32_t i) { return i < 25 ? 0u : 2u; };
    s.texture_of = [](std::uint32_t) { return 0u; };
    s.skins_after = s.garbage_keyframe = s.unreferenced = true;
    out.push_back(s);
  }
  {
    Shape s;
    s.name = "no_frames";
    s.frames = 0;
    s.keyframes = 1;
    s.textures = 1;
    s.unreferenced = true;
    out.push_back(s);
  }
  {
    Shape s;  // a chunk limit that forces longer segments
    s.name = "grown_segments";
    s.frames = 600;
    s.fps_num = 25;
    s.keyframes = 2;
    s.keyframe_of = [](std::uint32_t i) { return (i / 100) % 2; };
    s.residuals = true;
    s.limits.max_chunk_count = 40;
    out.push_back(s);
  }
  return out;
}

/// Every chunk of `type`, by ordinal, reads back the same in both files.
void expect_same_chunks(const ContainerReader& a, const ContainerReader& b, std::uint32_t type) {
  ASSERT_EQ(a.count_chunks(type), b.count_chunks(type)) << format::type_name(type);
  for (std::uint32_t n = 0; n < a.count_chunks(type); ++n) {
    auto pa = a.read_chunk(a.find_chunk(type, n));
    auto pb = b.read_chunk(b.find_chunk(type, n));
    ASSERT_TRUE(pa.ok() && pb.ok());
    EXPECT_EQ(*pa, *pb) << format::type_name(type) << " " << n;
  }
}

void expect_same_content(const ContainerReader& standard, const ContainerReader& fast) {
  EXPECT_EQ(standard.header().frame_count, fast.header().frame_count);
  EXPECT_EQ(standard.header().fps_num, fast.header().fps_num);
  for (std::uint32_t type : {format::kChunkTexture, format::kChunkKeyframe, format::kChunkSkin,
                             format::kChunkDictionary, format::kChunkSkim, format::fourcc("zanc")})
    expect_same_chunks(standard, fast, type);
  ASSERT_EQ(standard.record_slots(), fast.record_slots());
  for (std::uint32_t i = 0; i < standard.header().frame_count; ++i) {
    const FrameEntry a = standard.frame(FrameIndex(i)), b = fast.frame(FrameIndex(i));
    EXPECT_EQ(a.keyframe, b.keyframe) << i;
    EXPECT_EQ(a.residual_intra, b.residual_intra) << i;
    EXPECT_EQ(a.flags, b.flags) << i;
    for (std::uint32_t slot = 0; slot < standard.record_slots(); ++slot) {
      EXPECT_EQ(a.records[slot].present(), b.records[slot].present()) << i << " " << slot;
      auto ra = standard.read_record(FrameIndex(i), slot);
      auto rb = fast.read_record(FrameIndex(i), slot);
      ASSERT_TRUE(ra.ok() && rb.ok()) << rb.status().to_string();
      EXPECT_EQ(*ra, *rb) << "frame " << i << " slot " << slot;
    }
  }
}

/// The segment length the writer used for a file (the same pure function, same inputs).
std::uint32_t segment_frames_of(const ContainerReader& r, const Shape& s) {
  FaststartSegmentRequest q;
  q.frame_count = r.header().frame_count;
  q.fps_num = r.header().fps_num;
  q.fps_den = r.header().fps_den;
  q.streams = 2;
  q.other_chunks = std::uint32_t(r.chunks().size() - r.count_chunks(format::kChunkTransforms) -
                                 r.count_chunks(format::kChunkResiduals));
  q.limits = s.limits;
  auto seg = faststart_segment_frames(q);
  EXPECT_TRUE(seg.ok());
  return seg.ok() ? *seg : 1;
}

/// (b): frame 0 is decodable well before the end; no frame needs a chunk beyond the chunks that
/// hold the records of the segment after its own.
void expect_timeline_order(const ContainerReader& r, const Shape& s) {
  const std::uint32_t n = r.header().frame_count;
  if (n == 0) return;
  const std::uint32_t seg = segment_frames_of(r, s);
  const std::uint32_t segments = (n + seg - 1) / seg;
  std::vector<std::uint32_t> reach(segments + 1, 0);  // max record chunk of segments <= s
  for (std::uint32_t i = 0; i < n; ++i) {
    for (const RecordRef& ref : r.frame(FrameIndex(i)).records)
      if (ref.present()) reach[i / seg] = std::max(reach[i / seg], ref.chunk);
  }
  for (std::uint32_t k = 1; k < segments; ++k) reach[k] = std::max(reach[k], reach[k - 1]);
  const std::vector<std::uint64_t> ready = ready_bytes(r);
  // Bytes after the index (which every frame needs): frame 0 needs well under half of them.
  const std::uint64_t data = chunk_end(r.chunks()[1]);
  if (segments >= 3) {
    EXPECT_LT((ready[0] - data) * 2, r.file_bytes() - data) << "frame 0 ready at " << ready[0];
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t s_i = i / seg;
    const std::uint32_t bound =
        s_i + 1 < segments ? reach[s_i + 1] : std::uint32_t(r.chunks().size() - 1);
    const auto needed = chunks_needed(r, i);
    EXPECT_LE(needed.back(), bound) << "frame " << i << " of segment " << s_i;
  }
}

TEST(FaststartLayout, ShapesReadBackAsTheStandardLayoutAndArriveInOrder) {
  for (const Shape& s : shapes()) {
    SCOPED_TRACE(s.name);
    TempDir dir;
    const std::string std_path = dir.file("standard.t3dv"), fast_path = dir.file("fast.t3dv");
    const Status ws = write_shape(std_path, s, false);
    ASSERT_TRUE(ws.ok()) << ws.to_string();
    const Status wf = write_shape(fast_path, s, true);
    ASSERT_TRUE(wf.ok()) << wf.to_string();
    auto standard = ContainerReader::open(std_path, s.limits);
    ASSERT_TRUE(standard.ok()) << standard.status().to_string();
    auto fast = ContainerReader::open(fast_path, s.limits);
    ASSERT_TRUE(fast.ok()) << fast.status().to_string();
    if (!s.garbage_keyframe) {  // verify parses every KFRM
      EXPECT_TRUE(standard->verify().ok());
      const Status v = fast->verify();
      EXPECT_TRUE(v.ok()) << v.to_string();
    }
    EXPECT_EQ(fast->chunks()[1].type, format::kChunkIndex);
    EXPECT_NE(fast->header().flags & format::kFileFlagFaststart, 0u);
    EXPECT_LE(fast->chunks().size(), s.limits.max_chunk_count);
    expect_same_content(*standard, *fast);
    expect_timeline_order(*fast, s);
  }
}

TEST(FaststartLayout, KeyframesAndTexturesArriveBeforeTheirFirstFrame) {
  Shape s = shapes()[0];  // revisits: keyframe 3 first, texture 1 used by keyframe 0 first...
  TempDir dir;
  const std::string p = dir.file("fast.t3dv");
  ASSERT_TRUE(write_shape(p, s, true).ok());
  auto r = ContainerReader::open(p);
  ASSERT_TRUE(r.ok());
  // Keyframe 3 (frame 0's) needs keyframes 0..2 before it (order within KFRM is kept), and its
  // texture (3*3+1)%4 = 2 with textures 0 and 1 before it: all of them precede frame 0's XFRM.
  const std::uint32_t first_xfrm = r->find_chunk(format::kChunkTransforms);
  EXPECT_LT(r->find_chunk(format::kChunkKeyframe, 3), first_xfrm);
  EXPECT_LT(r->find_chunk(format::kChunkSkin, 3), first_xfrm);
  EXPECT_LT(r->find_chunk(format::kChunkTexture, 2), first_xfrm);
  // Keyframe 4, first used at frame 42 (segment 4), comes after segment 0's streams.
  EXPECT_GT(r->find_chunk(format::kChunkKeyframe, 4), first_xfrm);
  // Ancillary chunks come last.
  EXPECT_EQ(r->chunks()[r->chunks().size() - 2].type, format::fourcc("zanc"));
}

TEST(FaststartLayout, SampleFramesAllArriveEarly) {
  // The container sample in the faststart layout: frame 0 is decodable in the first part.
  SampleSpec spec;
  spec.faststart = true;
  spec.frames = 240;
  const auto bytes = sample_bytes(spec);
  auto r = ContainerReader::open(bytes);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  const auto ready = ready_bytes(*r);
  const std::uint64_t data = chunk_end(r->chunks()[1]);
  EXPECT_LT((ready[0] - data) * 4, bytes.size() - data);
  EXPECT_TRUE(r->verify().ok());
}

// --- (c) the segment length and the chunk-count bound ---------------------------------------

TEST(FaststartPlan, OneSecondSegmentsForShortFiles) {
  FaststartSegmentRequest q;
  q.frame_count = 150;
  q.fps_num = 25;
  q.streams = 2;
  q.other_chunks = 40;
  EXPECT_EQ(*faststart_segment_frames(q), 25u);
  q.fps_num = 30000;
  q.fps_den = 1001;
  EXPECT_EQ(*faststart_segment_frames(q), 30u);
  q.fps_num = 1;
  q.fps_den = 4;  // a quarter frame per second: one frame per segment
  EXPECT_EQ(*faststart_segment_frames(q), 1u);
  q.fps_num = 0;
  EXPECT_EQ(faststart_segment_frames(q).status().code(), StatusCode::kInvalidArgument);
}

TEST(FaststartPlan, LongestBaselineFilesFitTheChunkLimit) {
  const DecoderLimits baseline;
  for (std::uint32_t fps : {1u, 25u, 60u, 1000u}) {
    for (std::uint32_t other : {3u, 5u + 2 * 256, 3u + 2 * 4000 + 4000, 60000u}) {
      FaststartSegmentRequest q;
      q.frame_count = baseline.max_frames;
      q.fps_num = fps;
      q.streams = 2;
      q.other_chunks = other;
      const std::uint32_t seg = *faststart_segment_frames(q);
      SCOPED_TRACE(std::to_string(fps) + " fps, " + std::to_string(other) + " chunks: S " +
                   std::to_string(seg));
      EXPECT_GE(seg, fps);
      EXPECT_LE(faststart_chunk_bound(q, seg), baseline.max_chunk_count);
      // The smallest S that fits (or one second).
      if (seg > fps) {
        EXPECT_GT(faststart_chunk_bound(q, seg - 1), baseline.max_chunk_count);
      }
      // Every shorter file fits with its own S too.
      for (std::uint32_t frames : {1u, 1000u, 100000u, baseline.max_frames - 1}) {
        q.frame_count = frames;
        EXPECT_LE(faststart_chunk_bound(q, *faststart_segment_frames(q)), baseline.max_chunk_count);
      }
    }
  }
  // At 25 fps with 2 streams the baseline's longest file gets segments of 65 frames (2.6 s).
  FaststartSegmentRequest q;
  q.frame_count = baseline.max_frames;
  q.streams = 2;
  q.other_chunks = 10;
  EXPECT_EQ(*faststart_segment_frames(q), 65u);
}

TEST(FaststartPlan, NoRoomFallsBackToOneSegment) {
  FaststartSegmentRequest q;
  q.frame_count = 500;
  q.streams = 2;
  q.other_chunks = 9;
  q.limits.max_chunk_count = 10;
  EXPECT_EQ(*faststart_segment_frames(q), 500u);
}

TEST(FaststartLayout, TooManyChunksFailsClearly) {
  Shape s;
  s.frames = 20;
  s.keyframes = 3;
  // HEAD, 2 TEXR, 3 KFRM, 3 SKIN, INDX, TRLR: 11; the two streams need 2 more (the standard
  // layout fails too).
  s.limits.max_chunk_count = 12;
  s.residuals = true;
  TempDir dir;
  const Status st = write_shape(dir.file("x.t3dv"), s, true);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("chunks"), std::string::npos) << st.message();
  EXPECT_TRUE(std::filesystem::is_empty(dir.path));
}

TEST(FaststartLayout, FitsWheneverTheStandardLayoutFits) {
  // Segments full of small chunks: the first plan needs more chunks than the standard layout,
  // so the writer lengthens the segments (down to one, the standard packing) until they fit.
  Shape s;
  s.frames = 100;
  s.fps_num = 25;
  s.keyframes = 3;
  s.keyframe_of = [](std::uint32_t i) { return (i / 30) % 3; };
  s.residuals = true;
  s.stream_chunk_bytes = 100;
  TempDir dir;
  ASSERT_TRUE(write_shape(dir.file("standard.t3dv"), s, false).ok());
  auto standard = ContainerReader::open(dir.file("standard.t3dv"));
  ASSERT_TRUE(standard.ok());
  const auto count = std::uint32_t(standard->chunks().size());
  s.limits.max_chunk_count = count;
  const Status st = write_shape(dir.file("fast.t3dv"), s, true);
  ASSERT_TRUE(st.ok()) << st.to_string();
  auto fast = ContainerReader::open(dir.file("fast.t3dv"), s.limits);
  ASSERT_TRUE(fast.ok()) << fast.status().to_string();
  EXPECT_LE(fast->chunks().size(), count);
  EXPECT_TRUE(fast->verify().ok());
  expect_same_content(*standard, *fast);
  // With room for the per-second plan, it is used: more, per-segment stream chunks.
  s.limits = {};
  ASSERT_TRUE(write_shape(dir.file("fast2.t3dv"), s, true).ok());
  auto roomy = ContainerReader::open(dir.file("fast2.t3dv"));
  ASSERT_TRUE(roomy.ok());
  EXPECT_GT(roomy->chunks().size(), count);
}

/// Measurement helper: T3DV_FASTSTART_MEASURE=FILE prints, for frame 0 and the middle frame, the
/// fraction of the file's bytes that must have arrived before the frame is decodable.
TEST(FaststartMeasure, FractionOfTheFileBeforeAFrameIsDecodable) {
  const char* path = std::getenv("T3DV_FASTSTART_MEASURE");
  if (!path) GTEST_SKIP() << "set T3DV_FASTSTART_MEASURE=FILE";
  auto r = ContainerReader::open(std::string(path));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  const auto ready = ready_bytes(*r);
  ASSERT_FALSE(ready.empty());
  const std::uint32_t mid = std::uint32_t(ready.size() / 2);
  const double total = double(r->file_bytes());
  std::cout << path << ": " << r->file_bytes() << " bytes, " << r->chunks().size() << " chunks, "
            << ready.size() << " frames; frame 0 decodable after " << ready[0] / total << ", frame "
            << mid << " after " << ready[mid] / total << ", last frame after "
            << ready.back() / total << "\n";
}

}  // namespace
}  // namespace t3dv
