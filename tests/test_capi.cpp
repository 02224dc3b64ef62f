// The C interface (t3dv/t3dv.h) against the C++ Decoder it wraps, on the conformance vectors:
// every frame's positions, normals, UVs, indices and submeshes byte-identical through copies and
// views; the three inputs (path, memory, reader callback); textures, dictionary and skims equal
// to the C++ readers'; errors as codes with messages; settings, allocator and log callbacks;
// the codec hooks (counting hooks around the defaults give identical output).
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "conformance_vectors.h"
#include "t3dv/codec_hooks.h"
#include "t3dv/decoder.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/stored_dictionary.h"
#include "t3dv/t3dv.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

using test::file_bytes;
using test::kVectors;
using test::valid_vectors;

struct Handle {
  t3dv_decoder* d = nullptr;
  explicit Handle(const t3dv_settings* s = nullptr) {
    EXPECT_EQ(t3dv_decoder_create(s, &d), T3DV_OK);
  }
  ~Handle() { t3dv_decoder_destroy(d); }
  operator t3dv_decoder*() const { return d; }
};

template <typename T>
bool same_bytes(const void* a, const std::vector<T>& b) {
  return b.empty() || std::memcmp(a, b.data(), b.size() * sizeof(T)) == 0;
}

// Frame i through the C interface equals the C++ decoder's, via copies and the view.
void expect_frame_equal(t3dv_decoder* d, Decoder& cpp, std::uint32_t i, bool normals) {
  SCOPED_TRACE("frame " + std::to_string(i));
  DecodedFrame ref;
  ASSERT_TRUE(cpp.decode(FrameIndex(i), ref, normals).ok());
  t3dv_frame_info info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(t3dv_decode_frame(d, i, normals ? T3DV_DECODE_NORMALS : 0, &info), T3DV_OK)
      << t3dv_decoder_error(d);
  ASSERT_EQ(info.vertex_count, ref.positions.size());
  ASSERT_EQ(info.triangle_count, ref.triangles.size());
  ASSERT_EQ(info.submesh_count, ref.submeshes.size());
  EXPECT_EQ(info.keyframe, ref.keyframe.value());
  EXPECT_EQ(info.has_uvs, !ref.uvs.empty());
  EXPECT_EQ(info.residual, ref.residual);
  EXPECT_EQ(info.subdivided, ref.subdivided);
  EXPECT_EQ(info.interpolated, ref.interpolated);

  std::vector<float> pos(3 * std::size_t(info.vertex_count));
  ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, pos.data(), pos.size() * 4, 0),
            T3DV_OK);
  EXPECT_TRUE(same_bytes(pos.data(), ref.positions));
  std::vector<std::uint32_t> idx(3 * std::size_t(info.triangle_count));
  ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_INDICES, idx.data(), idx.size() * 4, 0), T3DV_OK);
  EXPECT_TRUE(same_bytes(idx.data(), ref.triangles));
  if (info.has_uvs) {
    std::vector<float> uv(2 * std::size_t(info.vertex_count));
    ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_UVS, uv.data(), uv.size() * 4, 0), T3DV_OK);
    EXPECT_TRUE(same_bytes(uv.data(), ref.uvs));
  } else {
    EXPECT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_UVS, pos.data(), pos.size() * 4, 0),
              T3DV_ERROR_INVALID_ARGUMENT);
  }
  t3dv_frame_view view{};
  view.struct_size = sizeof view;
  ASSERT_EQ(t3dv_get_frame_view(d, &view), T3DV_OK);
  EXPECT_TRUE(same_bytes(view.positions, ref.positions));
  EXPECT_TRUE(same_bytes(view.indices, ref.triangles));
  EXPECT_EQ(view.uvs == nullptr, ref.uvs.empty());
  if (view.uvs) {
    EXPECT_TRUE(same_bytes(view.uvs, ref.uvs));
  }
  EXPECT_EQ(view.normals != nullptr, normals);
  if (normals) {
    EXPECT_TRUE(same_bytes(view.normals, ref.normals));
    std::vector<float> n(3 * std::size_t(info.vertex_count));
    ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_NORMALS, n.data(), n.size() * 4, 0), T3DV_OK);
    EXPECT_TRUE(same_bytes(n.data(), ref.normals));
  }
  std::vector<t3dv_submesh> subs(info.submesh_count);
  ASSERT_EQ(t3dv_copy_submeshes(d, subs.data(), subs.size()), T3DV_OK);
  for (std::size_t s = 0; s < subs.size(); ++s) {
    EXPECT_EQ(subs[s].first_triangle, ref.submeshes[s].first_triangle);
    EXPECT_EQ(subs[s].triangle_count, ref.submeshes[s].triangle_count);
    EXPECT_EQ(subs[s].texture, ref.submeshes[s].texture);
    EXPECT_EQ(subs[s].diffuse[1], ref.submeshes[s].diffuse.y());
    EXPECT_EQ(std::memcmp(&view.submeshes[s], &subs[s], sizeof(t3dv_submesh)), 0);
  }
}

TEST(CApi, Versions) {
  EXPECT_EQ(t3dv_version(), T3DV_VERSION);
  EXPECT_STREQ(t3dv_version_string(), T3DV_VERSION_STRING);
  std::uint32_t major = 0, minor = 9;
  t3dv_format_version(&major, &minor);
  EXPECT_EQ(major, format::kVersionMajorDerived);  // the newest it reads (1.x and 2.x)
  EXPECT_EQ(minor, format::kVersionMinor);
  EXPECT_STREQ(t3dv_status_name(T3DV_ERROR_CORRUPT), "corrupt data");
  EXPECT_STREQ(t3dv_status_name(T3DV_ERROR_OUT_OF_MEMORY), "out of memory");
  EXPECT_STREQ(t3dv_status_name(t3dv_status(99)), "unknown status");
}

TEST(CApi, EveryFrameOfEveryVectorEqualsTheCppDecoder) {
  const auto vectors = valid_vectors();
  ASSERT_GE(vectors.size(), 10u);
  for (const std::string& path : vectors) {
    SCOPED_TRACE(path);
    auto cpp = Decoder::open(path);
    ASSERT_TRUE(cpp.ok());
    Handle d;
    ASSERT_EQ(t3dv_decoder_open_file(d, path.c_str()), T3DV_OK) << t3dv_decoder_error(d);
    ASSERT_EQ(t3dv_frame_count(d), cpp->frame_count());
    EXPECT_EQ(t3dv_fps(d), cpp->fps());
    t3dv_file_info fi{};
    fi.struct_size = sizeof fi;
    ASSERT_EQ(t3dv_get_file_info(d, &fi), T3DV_OK);
    EXPECT_EQ(fi.keyframe_count, cpp->keyframe_count());
    EXPECT_EQ(fi.texture_count, cpp->texture_count());
    EXPECT_EQ(fi.version_minor, cpp->header().version_minor);
    for (std::uint32_t i = 0; i < cpp->frame_count(); ++i)
      expect_frame_equal(d, *cpp, i, /*normals=*/i % 2 == 0);
    // Frames out of order (cache hits and misses) give the same result.
    for (std::uint32_t i = cpp->frame_count(); i-- > 0;) expect_frame_equal(d, *cpp, i, true);
    for (std::uint32_t t = 0; t < fi.texture_count; ++t) {
      t3dv_texture tex{};
      tex.struct_size = sizeof tex;
      ASSERT_EQ(t3dv_get_texture(d, t, &tex), T3DV_OK);
      auto ref = cpp->texture(t);
      ASSERT_TRUE(ref.ok());
      EXPECT_EQ(tex.format, ref->format);
      EXPECT_EQ(tex.width, ref->width);
      ASSERT_EQ(tex.size, ref->bytes.size());
      EXPECT_TRUE(same_bytes(tex.data, ref->bytes));
    }
  }
}

TEST(CApi, DictionaryAndSkimsEqualTheCppReaders) {
  int with_dictionary = 0, with_skims = 0;
  for (const std::string& path : valid_vectors()) {
    SCOPED_TRACE(path);
    auto cpp = Decoder::open(path);
    ASSERT_TRUE(cpp.ok());
    Handle d;
    ASSERT_EQ(t3dv_decoder_open_file(d, path.c_str()), T3DV_OK);
    auto dict = read_stored_dictionary(internal::decoder_container(*cpp));
    t3dv_dictionary_info di{};
    di.struct_size = sizeof di;
    const t3dv_status s = t3dv_get_dictionary_info(d, &di);
    if (!dict.ok()) {
      EXPECT_NE(s, T3DV_OK);
    } else {
      ++with_dictionary;
      ASSERT_EQ(s, T3DV_OK) << t3dv_decoder_error(d);
      ASSERT_EQ(di.frame_count, dict->dict.frame_count());
      ASSERT_EQ(di.class_count, dict->dict.class_count());
      for (std::uint32_t f = 0; f < di.frame_count; ++f) {
        std::uint32_t c = 0, label = 0;
        ASSERT_EQ(t3dv_get_frame_class(d, f, &c, &label), T3DV_OK);
        EXPECT_EQ(c, dict->dict.frame_class[f].value());
        const std::string& want = dict->dict.classes[c].label;
        if (want.empty()) {
          EXPECT_EQ(label, T3DV_NONE);
        } else {
          ASSERT_NE(t3dv_label_text(d, label), nullptr);
          EXPECT_EQ(want, t3dv_label_text(d, label));
        }
      }
      EXPECT_EQ(t3dv_get_frame_class(d, di.frame_count, nullptr, nullptr),
                T3DV_ERROR_INVALID_ARGUMENT);
      EXPECT_EQ(t3dv_label_text(d, di.label_count), nullptr);
    }
    auto skims = read_stored_skims(internal::decoder_container(*cpp), cpp->frame_count());
    const std::uint32_t* levels = nullptr;
    std::size_t count = 0;
    const t3dv_status ss = t3dv_get_skim_levels(d, &levels, &count);
    if (!skims.ok()) {
      EXPECT_NE(ss, T3DV_OK);
      continue;
    }
    ++with_skims;
    ASSERT_EQ(ss, T3DV_OK);
    ASSERT_EQ(count, skims->size());
    for (std::size_t l = 0; l < count; ++l) {
      const SkimLevel& want = (*skims)[l];
      EXPECT_EQ(levels[l], want.level);
      const std::uint32_t *timeline = nullptr, *stored = nullptr;
      std::size_t nt = 0, ns = 0;
      ASSERT_EQ(t3dv_get_skim_timeline(d, levels[l], &timeline, &nt, &stored, &ns), T3DV_OK);
      ASSERT_EQ(nt, want.timeline.size());
      ASSERT_EQ(ns, want.stored.size());
      for (std::size_t k = 0; k < nt; ++k) EXPECT_EQ(timeline[k], want.timeline[k].value());
      for (std::size_t k = 0; k < ns; ++k) EXPECT_EQ(stored[k], want.stored[k].value());
    }
    const std::uint32_t* t = nullptr;
    std::size_t n = 0;
    EXPECT_EQ(t3dv_get_skim_timeline(d, 77, &t, &n, nullptr, nullptr), T3DV_ERROR_NOT_FOUND);
  }
  EXPECT_GT(with_dictionary, 0);
  EXPECT_GT(with_skims, 0);
}

struct CountingReader {
  std::vector<std::uint8_t> bytes;
  int reads = 0, closes = 0;
  std::uint64_t fail_at = UINT64_MAX;  // a read covering this offset fails
  static int read(void* o, std::uint64_t offset, void* buffer, std::size_t n) {
    auto* r = static_cast<CountingReader*>(o);
    ++r->reads;
    if (offset + n > r->bytes.size()) return 1;
    if (r->fail_at >= offset && r->fail_at < offset + n) return 1;
    std::memcpy(buffer, r->bytes.data() + offset, n);
    return 0;
  }
  static void close(void* o) { ++static_cast<CountingReader*>(o)->closes; }
  t3dv_reader reader() {
    t3dv_reader r{};
    r.struct_size = sizeof r;
    r.size = bytes.size();
    r.read = read;
    r.close = close;
    r.opaque = this;
    return r;
  }
};

TEST(CApi, MemoryAndReaderInputsDecodeTheSameFrames) {
  const std::string path = (kVectors / "residual_q5.t3dv").string();
  auto cpp = Decoder::open(path);
  ASSERT_TRUE(cpp.ok());
  std::vector<std::uint8_t> bytes = file_bytes(path);
  {
    Handle d;
    ASSERT_EQ(t3dv_decoder_open_memory(d, bytes.data(), bytes.size(), 0), T3DV_OK);
    for (std::uint32_t i = 0; i < cpp->frame_count(); ++i) expect_frame_equal(d, *cpp, i, true);
  }
  {
    Handle d;
    std::vector<std::uint8_t> copy = bytes;
    ASSERT_EQ(t3dv_decoder_open_memory(d, copy.data(), copy.size(), T3DV_MEMORY_COPY), T3DV_OK);
    std::fill(copy.begin(), copy.end(), 0);  // the handle holds its own copy
    for (std::uint32_t i = 0; i < cpp->frame_count(); ++i) expect_frame_equal(d, *cpp, i, false);
  }
  CountingReader r;
  r.bytes = bytes;
  {
    Handle d;
    const t3dv_reader rd = r.reader();
    ASSERT_EQ(t3dv_decoder_open_reader(d, &rd), T3DV_OK) << t3dv_decoder_error(d);
    for (std::uint32_t i = 0; i < cpp->frame_count(); ++i) expect_frame_equal(d, *cpp, i, true);
    EXPECT_GT(r.reads, 0);
    EXPECT_EQ(r.closes, 0);
  }
  EXPECT_EQ(r.closes, 1);  // closed once, by destroy
}

TEST(CApi, ReaderFailureIsAnIoErrorNamingTheOffset) {
  const std::string path = (kVectors / "paper.t3dv").string();
  CountingReader r;
  r.bytes = file_bytes(path);
  auto cpp = Decoder::open(path);
  ASSERT_TRUE(cpp.ok());
  // Fail inside frame 5's keyframe payload: open works, that frame fails, the others decode.
  const std::uint32_t k = internal::decoder_container(*cpp).frame(FrameIndex(5)).keyframe.value();
  const ChunkInfo& chunk =
      internal::decoder_container(*cpp)
          .chunks()[internal::decoder_container(*cpp).find_chunk(format::kChunkKeyframe, k)];
  r.fail_at = chunk.offset + 100;
  Handle d;
  const t3dv_reader rd = r.reader();
  ASSERT_EQ(t3dv_decoder_open_reader(d, &rd), T3DV_OK) << t3dv_decoder_error(d);
  EXPECT_EQ(t3dv_decode_frame(d, 5, 0, nullptr), T3DV_ERROR_IO);
  const std::string msg = t3dv_decoder_error(d);
  EXPECT_NE(msg.find("<reader>"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at byte"), std::string::npos) << msg;
  t3dv_frame_view view{};
  view.struct_size = sizeof view;
  EXPECT_EQ(t3dv_get_frame_view(d, &view), T3DV_ERROR_INVALID_ARGUMENT);  // no frame now
  std::uint32_t other = 0;
  while (internal::decoder_container(*cpp).frame(FrameIndex(other)).keyframe.value() == k) ++other;
  EXPECT_EQ(t3dv_decode_frame(d, other, 0, nullptr), T3DV_OK) << t3dv_decoder_error(d);
  EXPECT_STREQ(t3dv_decoder_error(d), "");
}

TEST(CApi, ErrorsAreCodesWithMessages) {
  Handle d;
  EXPECT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(t3dv_decoder_error(d)).find("no input"), std::string::npos);
  EXPECT_EQ(t3dv_decoder_open_file(d, "/nonexistent/x.t3dv"), T3DV_ERROR_NOT_FOUND);
  EXPECT_EQ(t3dv_frame_count(d), 0u);
  const std::string reject = (kVectors / "reject" / "r02_payload_checksum.t3dv").string();
  ASSERT_EQ(t3dv_decoder_open_file(d, reject.c_str()), T3DV_OK);
  EXPECT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_ERROR_CORRUPT);
  std::string msg = t3dv_decoder_error(d);
  EXPECT_EQ(msg.rfind("corrupt data: " + reject + ": byte ", 0), 0u) << msg;
  EXPECT_NE(msg.find("KFRM chunk"), std::string::npos) << msg;
  EXPECT_EQ(msg.find(reject + ": " + reject), std::string::npos) << msg;  // named once
  EXPECT_EQ(t3dv_decode_frame(d, 1000, 0, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_decode_frame(d, 0, 0x80, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  const std::string major = (kVectors / "reject" / "r21_newer_major.t3dv").string();
  EXPECT_EQ(t3dv_decoder_open_file(d, major.c_str()), T3DV_ERROR_UNSUPPORTED);
  EXPECT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_ERROR_INVALID_ARGUMENT);  // no input now
  const std::string r01 = (kVectors / "reject" / "r01_truncated.t3dv").string();
  EXPECT_EQ(t3dv_decoder_open_file(d, r01.c_str()), T3DV_ERROR_PARSE);
  // NULL handles never crash.
  EXPECT_EQ(t3dv_decode_frame(nullptr, 0, 0, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_frame_count(nullptr), 0u);
  t3dv_decoder_destroy(nullptr);
  t3dv_decoder_close(nullptr);
}

TEST(CApi, StridedCopiesAndBufferChecks) {
  Handle d;
  const std::string path = (kVectors / "paper.t3dv").string();
  ASSERT_EQ(t3dv_decoder_open_file(d, path.c_str()), T3DV_OK);
  t3dv_frame_info info{};
  info.struct_size = sizeof info;
  ASSERT_EQ(t3dv_decode_frame(d, 2, 0, &info), T3DV_OK);
  ASSERT_TRUE(info.has_uvs);
  const std::size_t n = info.vertex_count;
  // Interleaved x y z s t (20 bytes per vertex), as a vertex buffer.
  std::vector<float> inter(5 * n, -1.0f);
  ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, inter.data(), inter.size() * 4, 20),
            T3DV_OK);
  ASSERT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_UVS, inter.data() + 3, inter.size() * 4 - 12, 20),
            T3DV_OK);
  t3dv_frame_view v{};
  v.struct_size = sizeof v;
  ASSERT_EQ(t3dv_get_frame_view(d, &v), T3DV_OK);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(std::memcmp(&inter[5 * i], v.positions + 3 * i, 12), 0);
    EXPECT_EQ(std::memcmp(&inter[5 * i + 3], v.uvs + 2 * i, 8), 0);
  }
  // Exactly (n - 1) * stride + 12 bytes suffice; one fewer does not.
  EXPECT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, inter.data(), (n - 1) * 20 + 12, 20),
            T3DV_OK);
  EXPECT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, inter.data(), (n - 1) * 20 + 11, 20),
            T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_POSITIONS, inter.data(), inter.size() * 4, 8),
            T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_copy_attribute(d, T3DV_ATTRIBUTE_NORMALS, inter.data(), inter.size() * 4, 0),
            T3DV_ERROR_INVALID_ARGUMENT);  // decoded without normals
  EXPECT_EQ(t3dv_copy_attribute(d, t3dv_attribute(9), inter.data(), inter.size() * 4, 0),
            T3DV_ERROR_INVALID_ARGUMENT);
  t3dv_submesh sub[1];
  EXPECT_EQ(t3dv_copy_submeshes(d, sub, 0), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_copy_submeshes(d, sub, 1), T3DV_OK);
}

struct Counters {
  std::atomic<int> allocs{0}, frees{0};
  std::vector<std::pair<int, std::string>> logs;
};
void* count_alloc(void* o, std::size_t n) {
  ++static_cast<Counters*>(o)->allocs;
  return std::malloc(n);
}
void count_free(void* o, void* p) {
  ++static_cast<Counters*>(o)->frees;
  std::free(p);
}
void count_log(void* o, t3dv_log_level level, const char* m) {
  static_cast<Counters*>(o)->logs.emplace_back(int(level), m);
}

TEST(CApi, SettingsAllocatorAndLog) {
  Counters c;
  t3dv_settings s;
  t3dv_default_settings(&s);
  EXPECT_EQ(s.struct_size, sizeof s);
  EXPECT_EQ(s.limits.max_frames, format::BaselineProfile::max_frames);
  s.allocator = {count_alloc, count_free, &c};
  s.log = count_log;
  s.log_opaque = &c;
  s.log_level = T3DV_LOG_DEBUG;
  s.keyframe_cache_bytes = 1;  // every keyframe switch decodes again
  {
    Handle d(&s);
    EXPECT_EQ(c.allocs, 1);
    const std::string path = (kVectors / "paper.t3dv").string();
    std::vector<std::uint8_t> bytes = file_bytes(path);
    ASSERT_EQ(t3dv_decoder_open_memory(d, bytes.data(), bytes.size(), T3DV_MEMORY_COPY), T3DV_OK);
    EXPECT_EQ(c.allocs, 2);
    ASSERT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_OK);
    ASSERT_EQ(t3dv_decode_frame(d, 19, 0, nullptr), T3DV_OK);
    EXPECT_EQ(t3dv_decode_frame(d, 20, 0, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  }
  EXPECT_EQ(c.allocs, c.frees);
  int info = 0, debug = 0, error = 0;
  for (const auto& [level, m] : c.logs) {
    info += level == T3DV_LOG_INFO && m.find("20 frames") != std::string::npos;
    debug += level == T3DV_LOG_DEBUG && m.find("keyframe") != std::string::npos;
    error += level == T3DV_LOG_ERROR && m.find("frame 20 of 20") != std::string::npos;
  }
  EXPECT_EQ(info, 1);
  EXPECT_EQ(debug, 2);
  EXPECT_EQ(error, 1);

  // Invalid settings: no handle, the reason goes to the log.
  c.logs.clear();
  t3dv_decoder* d = nullptr;
  t3dv_settings bad = s;
  bad.limits.max_bones = 0;
  EXPECT_EQ(t3dv_decoder_create(&bad, &d), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(d, nullptr);
  ASSERT_EQ(c.logs.size(), 1u);
  EXPECT_NE(c.logs[0].second.find("limit"), std::string::npos);
  bad = s;
  bad.reserved[3] = 1;
  EXPECT_EQ(t3dv_decoder_create(&bad, &d), T3DV_ERROR_INVALID_ARGUMENT);
  bad = s;
  bad.struct_size = 8;
  EXPECT_EQ(t3dv_decoder_create(&bad, &d), T3DV_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(t3dv_decoder_create(&s, nullptr), T3DV_ERROR_INVALID_ARGUMENT);
  // A limit below the file's: LIMIT_EXCEEDED at open.
  t3dv_settings small;
  t3dv_default_settings(&small);
  small.limits.max_frames = 10;
  Handle h(&small);
  const std::string path = (kVectors / "paper.t3dv").string();
  EXPECT_EQ(t3dv_decoder_open_file(h, path.c_str()), T3DV_ERROR_LIMIT_EXCEEDED);
}

// The codec hooks: counting wrappers around the defaults see every keyframe and zstd frame and
// leave the output unchanged; a failing Draco hook fails the frame with its message.
std::atomic<int> g_draco{0}, g_zstd{0};
Status counting_draco(std::span<const std::uint8_t> b, DracoMeshData& out) {
  ++g_draco;
  return default_codec_hooks().draco_decode(b, out);
}
Status counting_zstd(std::span<const std::uint8_t> f, std::span<std::uint8_t> out,
                     std::size_t& written) {
  ++g_zstd;
  return default_codec_hooks().zstd_decompress(f, out, written);
}
Status failing_draco(std::span<const std::uint8_t>, DracoMeshData&) {
  return corrupt("keyframe bitstream: the test's Draco hook refused it");
}

TEST(CApi, CodecHooksReplaceTheLibrariesWithIdenticalOutput) {
  const std::string path = (kVectors / "subdivision.t3dv").string();
  auto cpp = Decoder::open(path);
  ASSERT_TRUE(cpp.ok());
  std::vector<DecodedFrame> ref(cpp->frame_count());
  for (std::uint32_t i = 0; i < cpp->frame_count(); ++i)
    ASSERT_TRUE(cpp->decode(FrameIndex(i), ref[i], false).ok());
  CodecHooks h;
  h.draco_decode = counting_draco;
  h.zstd_decompress = counting_zstd;  // zstd_frame_info: null selects the default
  set_codec_hooks(h);
  {
    Handle d;
    ASSERT_EQ(t3dv_decoder_open_file(d, path.c_str()), T3DV_OK);
    for (std::uint32_t i = 0; i < cpp->frame_count(); ++i) {
      ASSERT_EQ(t3dv_decode_frame(d, i, 0, nullptr), T3DV_OK);
      t3dv_frame_view v{};
      v.struct_size = sizeof v;
      ASSERT_EQ(t3dv_get_frame_view(d, &v), T3DV_OK);
      ASSERT_EQ(v.vertex_count, ref[i].positions.size());
      EXPECT_TRUE(same_bytes(v.positions, ref[i].positions));
      EXPECT_TRUE(same_bytes(v.indices, ref[i].triangles));
    }
  }
  EXPECT_EQ(g_draco, int(cpp->keyframe_count()));  // one decode per keyframe (cached)
  EXPECT_GT(g_zstd, int(cpp->frame_count()));      // SKIN + XFRM (+ RESD) payloads
  h = {};
  h.draco_decode = failing_draco;
  set_codec_hooks(h);
  {
    Handle d;
    ASSERT_EQ(t3dv_decoder_open_file(d, path.c_str()), T3DV_OK);
    EXPECT_EQ(t3dv_decode_frame(d, 0, 0, nullptr), T3DV_ERROR_CORRUPT);
    EXPECT_NE(std::string(t3dv_decoder_error(d)).find("the test's Draco hook"), std::string::npos);
  }
  set_codec_hooks({});
  EXPECT_EQ(codec_hooks().draco_decode, default_codec_hooks().draco_decode);
}

}  // namespace
}  // namespace t3dv
