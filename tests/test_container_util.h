// Helpers of the container tests: a deterministic sample file built with ContainerWriter
// (synthetic payloads in the drafted chunk types), byte patching and "resealing" (recomputing
// every checksum after a deliberate edit, so that only the semantic damage remains).
#pragma once

#include <unistd.h>
#include <xxhash.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "t3dv/container.h"

namespace t3dv::test {

namespace f = format;

inline std::uint32_t get_u32(const std::vector<std::uint8_t>& b, std::uint64_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
         std::uint32_t(b[at + 3]) << 24;
}
inline std::uint64_t get_u64(const std::vector<std::uint8_t>& b, std::uint64_t at) {
  return std::uint64_t(get_u32(b, at)) | std::uint64_t(get_u32(b, at + 4)) << 32;
}
inline void put_u32(std::vector<std::uint8_t>& b, std::uint64_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
}
inline void put_u64(std::vector<std::uint8_t>& b, std::uint64_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
}
inline void put_u16(std::vector<std::uint8_t>& b, std::uint64_t at, std::uint16_t v) {
  b[at] = std::uint8_t(v);
  b[at + 1] = std::uint8_t(v >> 8);
}

/// A fresh directory under the system temp dir, removed with the object.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path =
        std::filesystem::temp_directory_path() /
        ("t3dv_container_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

inline std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
inline void write_all(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

/// Deterministic pseudo-random bytes (a 64-bit LCG; the sample must be reproducible byte for
/// byte, since golden files are compared with it).
inline std::vector<std::uint8_t> pseudo_bytes(std::uint64_t seed, std::size_t n) {
  std::vector<std::uint8_t> b(n);
  std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
  for (auto& x : b) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    x = std::uint8_t(s >> 56);
  }
  return b;
}

/// What the sample contains.
struct SampleSpec {
  std::uint32_t frames = 24;
  bool faststart = false;
  bool unknown_ancillary = false;  ///< add a 'zanc' chunk
  bool dictionary = true;          ///< add dict and skim chunks
  std::uint64_t stream_chunk_bytes = 4ull << 20;
};

/// Layout of the sample: two PNG-tagged textures, two keyframes (one textured submesh each plus
/// an untextured one in the second), a SKIN chunk per keyframe, an XFRM record per frame and a
/// RESD record on every frame from 4 on (intra frames every 8 frames), dict + skim.
inline constexpr std::uint32_t kSampleClasses = 3;

inline std::vector<std::uint8_t> sample_texture(std::uint32_t i) {
  std::vector<std::uint8_t> image = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  const auto tail = pseudo_bytes(100 + i, 40 + 13 * i);
  image.insert(image.end(), tail.begin(), tail.end());
  TextureChunk t;
  t.format = f::kTextureFormatPng;
  t.width = 64u << i;
  t.height = 32u << i;
  t.image = image;
  return encode_texture_chunk(t);
}

inline std::vector<std::uint8_t> sample_keyframe(std::uint32_t k) {
  const auto draco0 = pseudo_bytes(200 + k, 57 + 11 * k);
  const auto draco1 = pseudo_bytes(300 + k, 21);
  KeyframeChunk kf;
  SubmeshEntry s0;
  s0.texture = k;
  s0.vertex_count = 100 + k;
  s0.triangle_count = 180 + k;
  s0.draco = draco0;
  kf.submeshes.push_back(s0);
  if (k == 1) {
    SubmeshEntry s1;
    s1.texture = f::kNone;
    s1.vertex_count = 8;
    s1.triangle_count = 12;
    s1.diffuse[0] = 0.5f;
    s1.draco = draco1;
    kf.submeshes.push_back(s1);
  }
  for (const auto& s : kf.submeshes) {
    kf.vertex_count += s.vertex_count;
    kf.triangle_count += s.triangle_count;
  }
  return encode_keyframe_chunk(kf);
}

inline std::vector<std::uint8_t> sample_transform_record(std::uint32_t frame) {
  return pseudo_bytes(1000 + frame, 24 + frame % 5);
}
inline std::vector<std::uint8_t> sample_residual_record(std::uint32_t frame) {
  return pseudo_bytes(5000 + frame, 9 + frame % 3);
}
inline std::uint32_t sample_keyframe_of(std::uint32_t frame) {
  return (frame / 6) % 2;
}
inline bool sample_has_residual(std::uint32_t frame) {
  return frame >= 4;
}
inline std::uint32_t sample_intra_of(std::uint32_t frame) {
  return frame - (frame - 4) % 8;
}

/// Writes the sample to `path`.
inline Status write_sample(const std::string& path, const SampleSpec& spec = {}) {
  WriterOptions o;
  o.fps_num = 30000;
  o.fps_den = 1001;
  o.frame_count = spec.frames;
  o.faststart = spec.faststart;
  o.stream_chunk_bytes = spec.stream_chunk_bytes;
  T3DV_ASSIGN_OR_RETURN(ContainerWriter w, ContainerWriter::create(path, o));
  for (std::uint32_t t = 0; t < 2; ++t) {
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::kChunkTexture, sample_texture(t)).status());
  }
  for (std::uint32_t k = 0; k < 2; ++k) {
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::kChunkKeyframe, sample_keyframe(k)).status());
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::kChunkSkin, pseudo_bytes(400 + k, 30)).status());
  }
  T3DV_ASSIGN_OR_RETURN(StreamHandle xf, w.begin_stream(f::kChunkTransforms));
  T3DV_ASSIGN_OR_RETURN(StreamHandle rs, w.begin_stream(f::kChunkResiduals));
  for (std::uint32_t i = 0; i < spec.frames; ++i) {
    FrameRecordSpec fr;
    fr.keyframe = KeyframeIndex(sample_keyframe_of(i));
    T3DV_ASSIGN_OR_RETURN(RecordHandle x, w.append_record(xf, sample_transform_record(i)));
    fr.records.push_back(x);
    if (sample_has_residual(i)) {
      fr.residual_intra = FrameIndex(sample_intra_of(i));
      T3DV_ASSIGN_OR_RETURN(RecordHandle r, w.append_record(rs, sample_residual_record(i)));
      fr.records.push_back(r);
    }
    T3DV_RETURN_IF_ERROR(w.add_frame(fr));
  }
  if (spec.unknown_ancillary) {
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::fourcc("zanc"), pseudo_bytes(600, 19)).status());
  }
  if (spec.dictionary) {
    std::vector<std::uint8_t> dict = {kSampleClasses, 0, 0, 0, 0, 0, 0, 0};
    const auto rest = pseudo_bytes(700, 33);
    dict.insert(dict.end(), rest.begin(), rest.end());
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::kChunkDictionary, dict).status());
    T3DV_RETURN_IF_ERROR(w.add_chunk(f::kChunkSkim, pseudo_bytes(800, 26)).status());
  }
  return w.finish();
}

/// The sample's bytes.
inline std::vector<std::uint8_t> sample_bytes(const SampleSpec& spec = {}) {
  TempDir dir;
  const std::string p = dir.file("sample.t3dv");
  const Status s = write_sample(p, spec);
  if (!s.ok()) return {};
  return read_all(p);
}

/// One chunk found by walking the headers from the preamble (no reader involved).
struct WalkedChunk {
  std::uint32_t type;
  std::uint64_t offset;
  std::uint64_t payload_bytes;
};
inline std::vector<WalkedChunk> walk_chunks(const std::vector<std::uint8_t>& b) {
  std::vector<WalkedChunk> out;
  std::uint64_t at = f::kPreambleBytes;
  while (at + f::kChunkHeaderBytes <= b.size()) {
    const std::uint64_t n = get_u64(b, at + 8);
    if (n > b.size() - at - f::kChunkHeaderBytes) break;
    out.push_back({get_u32(b, at), at, n});
    at += f::kChunkHeaderBytes + n + ((8 - (n & 7)) & 7);
  }
  return out;
}
inline WalkedChunk find_walked(const std::vector<std::uint8_t>& b, std::uint32_t type) {
  for (const auto& c : walk_chunks(b)) {
    if (c.type == type) return c;
  }
  return {0, 0, 0};
}

/// Recomputes every checksum of a (deliberately edited) file: the preamble check, each chunk's
/// payload and header checksum, and the trailer's file checksum. The chunk sizes in the headers
/// are trusted, so edits must keep them.
inline void reseal(std::vector<std::uint8_t>& b) {
  put_u32(b, 12, std::uint32_t(XXH3_64bits(b.data(), 12)));
  const auto chunks = walk_chunks(b);
  for (const auto& c : chunks) {
    if (c.type == f::kChunkTrailer && c.payload_bytes >= f::kTrailerPayloadBytes) {
      put_u64(b, c.offset + f::kChunkHeaderBytes + 24, XXH3_64bits(b.data(), c.offset));
    }
    put_u64(b, c.offset + 16,
            XXH3_64bits(b.data() + c.offset + f::kChunkHeaderBytes, c.payload_bytes));
    put_u64(b, c.offset + 24, XXH3_64bits(b.data() + c.offset, 24));
  }
}

/// Offsets of the INDX tables in a sample.
struct IndexLayout {
  std::uint64_t payload = 0;      ///< INDX payload offset
  std::uint64_t chunk_table = 0;  ///< first chunk entry
  std::uint64_t frame_table = 0;  ///< first frame entry
  std::uint32_t chunk_count = 0;
  std::uint64_t frame_entry_bytes = 0;
};
inline IndexLayout index_layout(const std::vector<std::uint8_t>& b) {
  const auto idx = find_walked(b, f::kChunkIndex);
  IndexLayout l;
  l.payload = idx.offset + f::kChunkHeaderBytes;
  l.chunk_count = get_u32(b, l.payload);
  l.chunk_table = l.payload + f::kIndexPrefixBytes;
  l.frame_table = l.chunk_table + std::uint64_t(l.chunk_count) * f::kChunkEntryBytes;
  l.frame_entry_bytes = f::kFrameEntryPrefixBytes + get_u32(b, l.payload + 8) * f::kRecordRefBytes;
  return l;
}

/// A golden file: how it is made from the sample and what a reader must do with it.
struct GoldenCase {
  std::string name;  ///< tests/data/container/<name>.t3dv
  std::vector<std::uint8_t> bytes;
  bool open_ok = true;    ///< false: open must fail
  bool verify_ok = true;  ///< (when open succeeds) false: verify must fail
  StatusCode code = StatusCode::kOk;
  std::string message;  ///< a substring of the expected error message
};

inline std::uint32_t walked_index(const std::vector<std::uint8_t>& b, std::uint32_t type,
                                  std::uint32_t n = 0) {
  const auto chunks = walk_chunks(b);
  for (std::uint32_t i = 0; i < chunks.size(); ++i) {
    if (chunks[i].type == type && n-- == 0) return i;
  }
  return f::kNone;
}

/// The faststart layout of the format-1.0 writer, which valid_faststart.t3dv was frozen with:
/// the standard layout with INDX moved to chunk 1 (data chunks in the same order), made from a
/// standard-layout file. (Today's writer orders faststart data chunks by segment.)
inline std::vector<std::uint8_t> index_moved_to_chunk1(const std::vector<std::uint8_t>& b) {
  const auto chunks = walk_chunks(b);
  const std::uint32_t idx = walked_index(b, f::kChunkIndex);
  const WalkedChunk index = chunks[idx];
  const std::uint64_t index_bytes =
      f::kChunkHeaderBytes + index.payload_bytes + ((8 - (index.payload_bytes & 7)) & 7);
  const std::uint64_t data = chunks[1].offset;  // after HEAD
  std::vector<std::uint8_t> out(b.begin(), b.begin() + std::ptrdiff_t(data));
  const std::uint64_t head = f::kPreambleBytes + f::kChunkHeaderBytes;
  put_u32(out, head, get_u32(out, head) | f::kFileFlagFaststart);
  std::vector<std::uint8_t> indx(b.begin() + std::ptrdiff_t(index.offset),
                                 b.begin() + std::ptrdiff_t(index.offset + index_bytes));
  const std::uint64_t table = f::kChunkHeaderBytes + f::kIndexPrefixBytes;
  const std::uint32_t count = get_u32(indx, f::kChunkHeaderBytes);
  std::vector<std::uint8_t> entries(indx.begin() + std::ptrdiff_t(table),
                                    indx.begin() + std::ptrdiff_t(table + count * 24ull));
  auto entry = [&](std::uint32_t i) { return entries.begin() + std::ptrdiff_t(i * 24ull); };
  std::uint64_t at = table;
  auto put_entry = [&](std::uint32_t i, std::uint64_t offset) {
    std::copy(entry(i), entry(i) + 24, indx.begin() + std::ptrdiff_t(at));
    put_u64(indx, at + 8, offset);
    at += 24;
  };
  put_entry(0, get_u64(entries, 8));
  put_entry(idx, data);
  for (std::uint32_t i = 1; i < idx; ++i)
    put_entry(i, get_u64(entries, i * 24ull + 8) + index_bytes);
  put_entry(idx + 1, get_u64(entries, (idx + 1) * 24ull + 8));
  // Record references name chunks by index: the data chunks moved up by one.
  const std::uint32_t frames = get_u32(indx, f::kChunkHeaderBytes + 4);
  const std::uint32_t slots = get_u32(indx, f::kChunkHeaderBytes + 8);
  const std::uint64_t entry_bytes = f::kFrameEntryPrefixBytes + slots * f::kRecordRefBytes;
  for (std::uint32_t i = 0; i < frames; ++i) {
    for (std::uint32_t s = 0; s < slots; ++s) {
      const std::uint64_t ref = at + i * entry_bytes + f::kFrameEntryPrefixBytes + s * 24ull;
      if (get_u32(indx, ref) != f::kNone) put_u32(indx, ref, get_u32(indx, ref) + 1);
    }
  }
  out.insert(out.end(), indx.begin(), indx.end());
  out.insert(out.end(), b.begin() + std::ptrdiff_t(data), b.begin() + std::ptrdiff_t(index.offset));
  out.insert(out.end(), b.begin() + std::ptrdiff_t(index.offset + index_bytes), b.end());
  put_u64(out, out.size() - f::kTrailerPayloadBytes, data);  // the trailer's index_offset
  reseal(out);
  return out;
}

/// Every golden case, generated from the sample (the generator of tests/data/container/).
inline std::vector<GoldenCase> golden_cases() {
  std::vector<GoldenCase> out;
  const auto base = sample_bytes();
  const IndexLayout ix = index_layout(base);
  auto must_reject = [&](std::string name, std::vector<std::uint8_t> b, StatusCode code,
                         std::string msg, bool open_fails = true) {
    GoldenCase g;
    g.name = std::move(name);
    g.bytes = std::move(b);
    g.open_ok = !open_fails;
    g.verify_ok = false;
    g.code = code;
    g.message = std::move(msg);
    out.push_back(std::move(g));
  };
  auto accept = [&](std::string name, std::vector<std::uint8_t> b) {
    GoldenCase g;
    g.name = std::move(name);
    g.bytes = std::move(b);
    out.push_back(std::move(g));
  };
  accept("valid", base);
  accept("valid_faststart", index_moved_to_chunk1(base));
  // Today's faststart writer: 100 frames in four segments of 30 (chunks in first-use order).
  accept("valid_faststart_segments", sample_bytes({.frames = 100, .faststart = true}));
  accept("unknown_ancillary", sample_bytes({.unknown_ancillary = true}));
  {
    // A newer minor version: unknown file flags, reserved HEAD bytes and frame flags are ignored.
    auto b = base;
    put_u16(b, 10, 9);
    const std::uint64_t head = f::kPreambleBytes + f::kChunkHeaderBytes;
    put_u32(b, head, get_u32(b, head) | 0x80u);
    b[head + 40] = 0x5A;
    put_u32(b, ix.frame_table + 8, 0x4u);
    reseal(b);
    accept("newer_minor", b);
  }
  {
    // A codec-sized stream: records split over several XFRM and RESD chunks.
    accept("split_streams", sample_bytes({.stream_chunk_bytes = 100}));
  }
  {
    auto b = base;
    b[1] = 'X';
    reseal(b);
    must_reject("bad_magic", b, StatusCode::kParseError, "not a .t3dv file (bad magic)");
  }
  {
    auto b = base;
    put_u16(b, 8, f::kVersionMajor + 1);
    reseal(b);
    must_reject("newer_major", b, StatusCode::kUnsupported, "format version 2.0 is not supported");
  }
  {
    // A file of the 0.x drafts: the same layout, but another major version.
    auto b = base;
    put_u16(b, 8, 0);
    put_u16(b, 10, 2);
    reseal(b);
    must_reject("draft_major0", b, StatusCode::kUnsupported,
                "format version 0.2 is not supported (this reader reads major versions 1 and "
                "2; 0.x drafts must be re-encoded)");
  }
  {
    auto b = base;
    const std::uint32_t i = walked_index(b, f::kChunkSkin);
    const auto c = walk_chunks(b)[i];
    put_u32(b, c.offset, f::fourcc("QQQQ"));
    put_u32(b, ix.chunk_table + i * f::kChunkEntryBytes, f::fourcc("QQQQ"));
    reseal(b);
    must_reject("unknown_critical", b, StatusCode::kUnsupported,
                "unknown critical chunk QQQQ at byte " + std::to_string(c.offset));
  }
  {
    auto b = base;
    const auto c = walk_chunks(b)[walked_index(b, f::kChunkTexture, 1)];
    b[c.offset + f::kChunkHeaderBytes + 30] ^= 0x10;
    must_reject("checksum_mismatch", b, StatusCode::kCorrupt,
                "byte " + std::to_string(c.offset) + ": TEXR chunk: payload checksum mismatch",
                /*open_fails=*/false);
  }
  {
    auto b = base;
    const auto t = find_walked(b, f::kChunkTrailer);
    put_u64(b, t.offset + f::kChunkHeaderBytes, b.size() + 64);
    reseal(b);
    must_reject("index_past_end", b, StatusCode::kParseError,
                "index offset " + std::to_string(b.size() + 64) + " is not an aligned offset");
  }
  {
    auto b = base;
    const std::uint64_t e = ix.chunk_table + 3 * f::kChunkEntryBytes + 8;
    put_u64(b, e, get_u64(b, e) - 8);
    reseal(b);
    must_reject("overlapping_chunks", b, StatusCode::kCorrupt, "overlaps the previous chunk");
  }
  {
    auto b = base;
    put_u32(b, ix.payload + 8, 0xFFFFFFFFu);
    reseal(b);
    must_reject("overflowing_counts", b, StatusCode::kLimitExceeded,
                "4294967295 record slots (expected 2 to 8)");
  }
  {
    auto b = base;
    put_u32(b, ix.frame_table + 3 * ix.frame_entry_bytes, 2);
    reseal(b);
    must_reject("keyframe_out_of_range", b, StatusCode::kCorrupt,
                "frame 3: keyframe reference 2 out of range (the file has 2 keyframes)");
  }
  {
    auto b = base;
    put_u64(b, ix.frame_table + 2 * ix.frame_entry_bytes + f::kFrameEntryPrefixBytes + 8, 1u << 20);
    reseal(b);
    must_reject("record_outside_chunk", b, StatusCode::kCorrupt,
                "frame 2 record slot 0: record of");
  }
  {
    auto b = base;
    const auto c = walk_chunks(b)[walked_index(b, f::kChunkKeyframe, 0)];
    put_u32(b, c.offset + f::kChunkHeaderBytes + f::kKeyframePrefixBytes, 5);
    reseal(b);
    must_reject("texture_reference_out_of_range", b, StatusCode::kCorrupt,
                "submesh 0: texture reference 5 out of range (the file has 2 textures)",
                /*open_fails=*/false);
  }
  {
    auto b = base;
    b.resize(b.size() / 2);
    must_reject("truncated", b, StatusCode::kCorrupt, "truncated");
  }
  return out;
}

}  // namespace t3dv::test
