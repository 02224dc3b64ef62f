// ContainerWriter: streams chunks to a temporary file beside the target and renames it on
// finish(). The file checksum is accumulated while writing (XXH3 streaming state), so the data is
// written once; the faststart layout writes whole chunks and records to a second temporary file
// and copies them once, after the index, in segment order (finish_faststart).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>

#include "bytes.h"
#include "t3dv/container.h"
#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/temp_files.h"

namespace t3dv {

using namespace byte_codec;
using namespace container_detail;
namespace f = format;

namespace {

Status write_all(int fd, const std::uint8_t* p, std::size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return io_error(path + ": write failed: " + std::strerror(errno));
    p += w;
    n -= std::size_t(w);
  }
  return {};
}

std::vector<std::uint8_t> chunk_header(std::uint32_t type, std::uint32_t flags,
                                       std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> h;
  ByteWriter w(h);
  w.u32(type);
  w.u32(flags);
  w.u64(payload.size());
  w.u64(xxh3_64(payload));
  w.u64(XXH3_64bits(h.data(), h.size()));
  return h;
}

/// Keyframe k is the k-th KFRM or KDRV chunk (KDRV: format 2.0 only).
bool is_keyframe_type(std::uint32_t t) {
  return t == f::kChunkKeyframe || t == f::kChunkDerivedKeyframe;
}

bool reserved_type(std::uint32_t t) {
  return t == f::kChunkHeader || t == f::kChunkIndex || t == f::kChunkTrailer;
}

std::uint64_t chunk_bytes(std::uint64_t payload) {
  return f::kChunkHeaderBytes + payload + padding_after(payload);
}

/// The `to` anchor of an interpolated XFRM record (spec §7.3), or kNone: the faststart layout
/// places the anchor's record no later than the first frame interpolated towards it.
std::uint32_t interpolation_target(std::uint32_t stream_type, std::span<const std::uint8_t> rec) {
  if (stream_type != f::kChunkTransforms || rec.size() != f::kTransformInterpolatedBytes ||
      rec[0] != f::kTransformInterpolated) {
    return f::kNone;
  }
  return load_u32(rec.data() + 8);
}

/// Suffix minimum in place: v[k] = min(v[k..]). Chunks of one type keep their relative order (the
/// k-th KFRM is keyframe k), so each is placed by the earliest use of itself or a later one.
void suffix_min(std::vector<std::uint32_t>& v) {
  for (std::size_t k = v.size(); k-- > 1;) v[k - 1] = std::min(v[k - 1], v[k]);
}

}  // namespace

std::uint64_t faststart_chunk_bound(const FaststartSegmentRequest& r,
                                    std::uint32_t segment_frames) {
  const std::uint64_t s = std::max<std::uint32_t>(segment_frames, 1);
  const std::uint64_t segments = (std::uint64_t(r.frame_count) + s - 1) / s;
  return std::uint64_t(r.other_chunks) + std::uint64_t(r.streams) * (2 * segments + 1);
}

Result<std::uint32_t> faststart_segment_frames(const FaststartSegmentRequest& r) {
  if (r.fps_num == 0 || r.fps_den == 0)
    return invalid_argument("frame rate terms must be positive");
  const std::uint64_t second = (std::uint64_t(r.fps_num) + r.fps_den - 1) / r.fps_den;
  std::uint64_t s = std::max<std::uint64_t>(second, 1);
  if (r.streams == 0 || r.frame_count == 0) return std::uint32_t(std::min<std::uint64_t>(s, ~0u));
  // Per stream: one chunk for the unreferenced records, two per segment (a split).
  const std::uint64_t fixed = std::uint64_t(r.other_chunks) + r.streams;
  const std::uint64_t room =
      r.limits.max_chunk_count > fixed ? r.limits.max_chunk_count - fixed : 0;
  const std::uint64_t max_segments = room / (2ull * r.streams);
  // No room even for one segment: one segment, as the standard layout; the writer then reports
  // the chunk count it actually needs if that exceeds the limit.
  if (max_segments == 0)
    return std::max<std::uint32_t>(r.frame_count, std::uint32_t(std::min<std::uint64_t>(s, ~0u)));
  s = std::max(s, (std::uint64_t(r.frame_count) + max_segments - 1) / max_segments);
  return std::uint32_t(std::min<std::uint64_t>(s, ~0u));
}

struct ContainerWriter::Impl {
  std::string path;
  WriterOptions opt;
  temp_files::TempEntry out;           // the file that becomes `path`
  temp_files::TempEntry data;          // faststart only: the data chunks, copied after the index
  XXH3_state_t* hash = nullptr;        // file checksum of `out`, bytes [0, trailer)
  std::uint64_t out_pos = 0;           // bytes written to `out`
  std::uint64_t data_pos = 0;          // bytes written to the data file (faststart)
  std::vector<std::uint8_t> data_buf;  // faststart: records not yet written, ending at data_pos
  std::vector<ChunkInfo> chunks;       // final offsets, except data chunks of faststart (relative)
  bool failed = false;
  bool finished = false;

  struct Stream {
    std::uint32_t type;
    std::vector<std::uint8_t> buf;
    std::vector<std::uint32_t> pending;  // records in buf
    bool open = true;
  };
  struct Record {
    std::uint32_t chunk = f::kNone;
    std::uint32_t bytes = 0;
    std::uint64_t offset = 0;
    std::uint64_t xxh3 = 0;
    std::uint32_t stream = 0;
    std::uint32_t interpolated_to = f::kNone;  // faststart: the `to` anchor frame (XFRM kind 1)
    std::uint64_t data_offset = 0;             // faststart: where its bytes are in `data`
  };
  std::vector<Stream> streams;
  std::vector<Record> records;
  std::vector<FrameRecordSpec> frames;
  std::map<std::uint32_t, std::uint32_t> type_counts;  // chunks added per type (add_chunk)
  /// Faststart: the textures each KFRM's materials name, in add order (unparseable: all).
  struct KeyframeTextures {
    bool all = false;
    std::vector<std::uint32_t> textures;
  };
  std::vector<KeyframeTextures> keyframe_textures;

  ~Impl() {
    if (hash) XXH3_freeState(hash);
  }

  /// Fails the writer: every later call returns an error and the temp files are removed.
  Status fail(Status s) {
    failed = true;
    out.discard();
    data.discard();
    return s;
  }

  Status emit(int fd, std::span<const std::uint8_t> bytes, bool hashed) {
    T3DV_RETURN_IF_ERROR(write_all(fd, bytes.data(), bytes.size(), path));
    if (hashed) XXH3_64bits_update(hash, bytes.data(), bytes.size());
    return {};
  }

  /// Writes header, payload and padding to `fd` and advances `pos` (hashed: part of `out`).
  Status emit_chunk(int fd, std::uint64_t& pos, std::uint32_t type,
                    std::span<const std::uint8_t> payload, bool hashed) {
    const auto h = chunk_header(type, 0, payload);
    static constexpr std::uint8_t kZeros[8] = {};
    const std::uint64_t pad = padding_after(payload.size());
    T3DV_RETURN_IF_ERROR(emit(fd, h, hashed));
    T3DV_RETURN_IF_ERROR(emit(fd, payload, hashed));
    T3DV_RETURN_IF_ERROR(emit(fd, {kZeros, std::size_t(pad)}, hashed));
    pos += h.size() + payload.size() + pad;
    return {};
  }

  /// Writes one chunk (header, payload, padding) to `out`, or to `data` when faststart.
  Status write_chunk(std::uint32_t type, std::span<const std::uint8_t> payload) {
    const bool to_data = opt.faststart && !reserved_type(type);
    if (to_data) T3DV_RETURN_IF_ERROR(flush_data());
    const int fd = to_data ? data.fd() : out.fd();
    std::uint64_t& pos = to_data ? data_pos : out_pos;
    ChunkInfo c;
    c.type = type;
    c.offset = pos;
    c.payload_bytes = payload.size();
    c.payload_xxh3 = xxh3_64(payload);
    T3DV_RETURN_IF_ERROR(emit_chunk(fd, pos, type, payload, !to_data));
    chunks.push_back(c);
    return {};
  }

  Status check_chunk(std::uint32_t type, std::uint64_t bytes) const {
    if (!f::is_valid_type(type) || reserved_type(type)) {
      return invalid_argument(path + ": cannot add a chunk of type " + f::type_name(type));
    }
    if (type == f::kChunkDerivedKeyframe && opt.version_major != f::kVersionMajorDerived) {
      return invalid_argument(path + ": a KDRV chunk needs a format 2.0 file");
    }
    if (bytes > opt.limits.max_chunk_bytes) {
      return invalid_argument(path + ": " + f::type_name(type) + " payload of " +
                              std::to_string(bytes) + " bytes exceeds the limit of " +
                              std::to_string(opt.limits.max_chunk_bytes));
    }
    // Room for this chunk, INDX and TRLR (and HEAD, already counted).
    if (chunks.size() + 3 > opt.limits.max_chunk_count) {
      return invalid_argument(path + ": more than " + std::to_string(opt.limits.max_chunk_count) +
                              " chunks");
    }
    return {};
  }

  Status flush_stream(std::uint32_t id) {
    Stream& s = streams[id];
    if (s.pending.empty()) return {};
    T3DV_RETURN_IF_ERROR(check_chunk(s.type, s.buf.size()));
    const auto chunk = std::uint32_t(chunks.size());
    T3DV_RETURN_IF_ERROR(write_chunk(s.type, s.buf));
    for (std::uint32_t r : s.pending) records[r].chunk = chunk;
    s.pending.clear();
    s.buf.clear();
    return {};
  }

  Status check_frames() const {
    std::uint32_t keyframes = 0;
    for (const ChunkInfo& c : chunks) keyframes += is_keyframe_type(c.type);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const FrameRecordSpec& fr = frames[i];
      const std::string at = path + ": frame " + std::to_string(i) + ": ";
      if (!fr.keyframe.valid() || fr.keyframe.value() >= keyframes) {
        return invalid_argument(at + "keyframe " + std::to_string(fr.keyframe.value()) +
                                " out of range (" + std::to_string(keyframes) + " keyframes)");
      }
      if (fr.residual_intra.valid()) {
        const std::uint32_t j = fr.residual_intra.value();
        if (j > i || (j < i && frames[j].residual_intra != FrameIndex(j))) {
          return invalid_argument(at + "residual intra frame " + std::to_string(j) +
                                  " is not an earlier intra frame");
        }
      }
      if (fr.flags & ~f::kKnownFrameFlags) return invalid_argument(at + "unknown frame flags");
      if (fr.records.size() > f::kRecordSlots)
        return invalid_argument(at + "too many record slots");
      for (std::size_t s = 0; s < fr.records.size(); ++s) {
        if (!fr.records[s].valid()) continue;
        if (fr.records[s].id >= records.size())
          return invalid_argument(at + "unknown record handle");
        const std::uint32_t want =
            s == f::kSlotTransforms ? f::kChunkTransforms : f::kChunkResiduals;
        const Record& r = records[fr.records[s].id];
        if (streams[r.stream].type != want) {
          return invalid_argument(at + "record slot " + std::to_string(s) + " needs a " +
                                  f::type_name(want) + " record");
        }
        if (s == f::kSlotResiduals && !fr.residual_intra.valid()) {
          return invalid_argument(at + "a residual record needs a residual intra frame");
        }
      }
    }
    return {};
  }

  std::vector<std::uint8_t> head_payload() const {
    std::vector<std::uint8_t> p;
    ByteWriter w(p);
    w.u32(opt.faststart ? f::kFileFlagFaststart : 0);
    w.u32(opt.profile);
    w.u32(opt.fps_num);
    w.u32(opt.fps_den);
    w.u32(opt.frame_count);
    w.zeros(f::kHeadPayloadBytes - p.size());
    return p;
  }

  std::vector<std::uint8_t> index_payload(std::uint32_t chunk_count) const {
    std::vector<std::uint8_t> p;
    p.reserve(std::size_t(f::kIndexPrefixBytes + chunk_count * f::kChunkEntryBytes +
                          frames.size() *
                              (f::kFrameEntryPrefixBytes + f::kRecordSlots * f::kRecordRefBytes)));
    ByteWriter w(p);
    w.u32(chunk_count);
    w.u32(std::uint32_t(frames.size()));
    w.u32(f::kRecordSlots);
    w.u32(0);
    for (const ChunkInfo& c : chunks) {
      w.u32(c.type);
      w.u32(c.flags);
      w.u64(c.offset);
      w.u64(c.payload_bytes);
    }
    return p;
  }

  void append_frames(std::vector<std::uint8_t>& p) const {
    ByteWriter w(p);
    for (const FrameRecordSpec& fr : frames) {
      w.u32(fr.keyframe.value());
      w.u32(fr.residual_intra.valid() ? fr.residual_intra.value() : f::kNone);
      w.u32(fr.flags);
      w.u32(0);
      for (std::uint32_t s = 0; s < f::kRecordSlots; ++s) {
        const bool has = s < fr.records.size() && fr.records[s].valid();
        if (!has) {
          w.u32(f::kNone);
          w.u32(0);
          w.u64(0);
          w.u64(0);
          continue;
        }
        const Record& r = records[fr.records[s].id];
        w.u32(r.chunk);
        w.u32(r.bytes);
        w.u64(r.offset);
        w.u64(r.xxh3);
      }
    }
  }

  Status finish();
  Status write_trailer_and_rename(std::uint64_t index_offset, std::uint32_t chunk_count,
                                  std::uint64_t trailer_offset);

  // --- faststart layout -----------------------------------------------------------------------
  /// One chunk of the faststart data, in final order: a chunk added whole (`added`, its index in
  /// `chunks`), or `count` records of a stream from position `first` of `stream_records`.
  struct Placed {
    std::uint32_t added = f::kNone;
    std::uint32_t stream = 0;
    std::size_t first = 0;
    std::size_t count = 0;
    std::uint64_t payload_bytes = 0;
  };
  std::vector<std::vector<std::uint32_t>> stream_records;  // per stream, records in chunk order
  std::vector<std::uint8_t> span_buf;                      // emit_placed: records read at once

  void note_keyframe_textures(std::span<const std::uint8_t> kfrm) {
    // Texture references are checked by readers against the final count; here any is accepted.
    auto parsed = parse_keyframe_chunk(kfrm, f::kNone, opt.limits, f::Reserved::kIgnore);
    KeyframeTextures t;
    t.all = !parsed.ok();
    if (parsed.ok())
      for (const SubmeshEntry& s : parsed->submeshes)
        if (s.texture != f::kNone) t.textures.push_back(s.texture);
    keyframe_textures.push_back(std::move(t));
  }

  /// Faststart: a record goes straight to the data file; its chunk is chosen at finish().
  Result<RecordHandle> append_to_data(std::uint32_t stream, std::span<const std::uint8_t> rec) {
    if (records.size() + 1 >= f::kNone) return invalid_argument(path + ": too many records");
    Record r;
    r.stream = stream;
    r.bytes = std::uint32_t(rec.size());
    r.xxh3 = xxh3_64(rec);
    r.interpolated_to = interpolation_target(streams[stream].type, rec);
    r.data_offset = data_pos;
    // Records are small and many: batched into large writes (as the standard layout's streams).
    data_buf.insert(data_buf.end(), rec.begin(), rec.end());
    data_pos += rec.size();
    if (data_buf.size() >= kDataBufferBytes) {
      Status s = flush_data();
      if (!s.ok()) return fail(s);
    }
    records.push_back(r);
    return RecordHandle{std::uint32_t(records.size() - 1)};
  }

  static constexpr std::size_t kDataBufferBytes = 1u << 20;
  Status flush_data() {
    T3DV_RETURN_IF_ERROR(emit(data.fd(), data_buf, false));
    data_buf.clear();
    return {};
  }

  Status read_data(std::uint64_t offset, std::size_t n, std::uint8_t* dst) const {
    while (n > 0) {
      const ssize_t got = ::pread(data.fd(), dst, n, off_t(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return io_error(path + ": reading back the temporary data file failed");
      dst += got;
      offset += std::uint64_t(got);
      n -= std::size_t(got);
    }
    return {};
  }

  std::vector<std::uint32_t> record_first_use() const;
  std::vector<std::uint32_t> keyframe_first_use() const;
  std::vector<std::uint32_t> texture_first_use(const std::vector<std::uint32_t>& keyframe) const;
  std::vector<Placed> pack_stream(std::uint32_t stream, const std::vector<std::uint32_t>& segment,
                                  std::vector<std::uint32_t>& chunk_segment);
  Result<std::vector<Placed>> plan_faststart(std::uint32_t segment_frames);
  Status emit_placed(const Placed& p, std::vector<std::uint8_t>& buf);
  Status finish_faststart();
  /// INDX's payload size for `chunk_count` chunks and the frames added (spec §6.1); an error
  /// when it exceeds the chunk size limit.
  Result<std::uint64_t> checked_index_payload_bytes(std::uint32_t chunk_count) const {
    const std::uint64_t bytes =
        f::kIndexPrefixBytes + std::uint64_t(chunk_count) * f::kChunkEntryBytes +
        frames.size() * (f::kFrameEntryPrefixBytes + f::kRecordSlots * f::kRecordRefBytes);
    if (bytes > opt.limits.max_chunk_bytes) {
      return invalid_argument(path + ": the index of " + std::to_string(bytes) +
                              " bytes exceeds the chunk size limit");
    }
    return bytes;
  }
};

Status ContainerWriter::Impl::finish() {
  if (opt.faststart) return finish_faststart();
  for (std::uint32_t i = 0; i < streams.size(); ++i) {
    T3DV_RETURN_IF_ERROR(flush_stream(i));
    streams[i].open = false;
  }
  if (frames.size() != opt.frame_count) {
    return invalid_argument(path + ": " + std::to_string(frames.size()) +
                            " frames added, the header announces " +
                            std::to_string(opt.frame_count));
  }
  T3DV_RETURN_IF_ERROR(check_frames());
  // Chunk table: everything written so far, then INDX, then TRLR.
  const auto chunk_count = std::uint32_t(chunks.size() + 2);
  T3DV_ASSIGN_OR_RETURN(const std::uint64_t index_payload_bytes,
                        checked_index_payload_bytes(chunk_count));
  const std::uint64_t index_chunk_bytes =
      f::kChunkHeaderBytes + index_payload_bytes + padding_after(index_payload_bytes);
  const std::uint64_t index_offset = out_pos;
  chunks.push_back({f::kChunkIndex, 0, index_offset, index_payload_bytes, 0, true});
  const std::uint64_t trailer_offset = index_offset + index_chunk_bytes;
  chunks.push_back({f::kChunkTrailer, 0, trailer_offset, f::kTrailerPayloadBytes, 0, true});

  std::vector<std::uint8_t> index = index_payload(chunk_count);
  append_frames(index);
  chunks.pop_back();  // write_chunk records INDX and TRLR again; keep the table exact
  chunks.pop_back();
  T3DV_RETURN_IF_ERROR(write_chunk(f::kChunkIndex, index));
  return write_trailer_and_rename(index_offset, chunk_count, trailer_offset);
}

Status ContainerWriter::Impl::write_trailer_and_rename(std::uint64_t index_offset,
                                                       std::uint32_t chunk_count,
                                                       std::uint64_t trailer_offset) {
  std::vector<std::uint8_t> trailer;
  ByteWriter w(trailer);
  w.u64(index_offset);
  w.u64(chunk_count);
  w.u64(trailer_offset + f::kTrailerChunkBytes);
  w.u64(XXH3_64bits_digest(hash));
  w.bytes(f::kEndMarker);
  T3DV_RETURN_IF_ERROR(emit_chunk(out.fd(), out_pos, f::kChunkTrailer, trailer, true));
  if (out_pos != trailer_offset + f::kTrailerChunkBytes) {
    return internal_error(path + ": writer layout mismatch");
  }
  if (::fsync(out.fd()) != 0) return io_error(path + ": fsync failed: " + std::strerror(errno));
  T3DV_RETURN_IF_ERROR(out.close_and_rename(path));
  finished = true;
  return {};
}

// --- faststart layout -------------------------------------------------------------------------

/// The first frame that needs each record: its own slots, and for a stored anchor the first
/// frame interpolated towards it (the `from` anchor precedes the frame). kNone: unreferenced.
std::vector<std::uint32_t> ContainerWriter::Impl::record_first_use() const {
  std::vector<std::uint32_t> first(records.size(), f::kNone);
  auto use = [&](RecordHandle h, std::uint32_t frame) {
    if (h.valid()) first[h.id] = std::min(first[h.id], frame);
  };
  for (std::uint32_t i = 0; i < frames.size(); ++i)
    for (RecordHandle h : frames[i].records) use(h, i);
  for (std::uint32_t i = 0; i < frames.size(); ++i) {
    const std::vector<RecordHandle>& rs = frames[i].records;
    if (rs.empty() || !rs[0].valid()) continue;
    const std::uint32_t to = records[rs[0].id].interpolated_to;
    if (to < frames.size() && !frames[to].records.empty()) use(frames[to].records[0], i);
  }
  return first;
}

/// Per keyframe (KFRM or KDRV ordinal), the first frame by which it must have arrived: its own
/// first use, or an earlier one of a later keyframe (order among keyframes is kept, so a derived
/// keyframe's base, an earlier one, arrives before it). kNone: never.
std::vector<std::uint32_t> ContainerWriter::Impl::keyframe_first_use() const {
  std::uint32_t keyframes = 0;
  for (const ChunkInfo& c : chunks) keyframes += is_keyframe_type(c.type);
  std::vector<std::uint32_t> first(keyframes, f::kNone);
  for (std::uint32_t i = 0; i < frames.size(); ++i) {
    const std::uint32_t k = frames[i].keyframe.value();
    first[k] = std::min(first[k], i);  // k < keyframes: check_frames
  }
  suffix_min(first);
  return first;
}

/// Per texture (TEXR ordinal), the first frame by which it must have arrived: the earliest
/// keyframe whose materials name it, then made monotone like the keyframes.
std::vector<std::uint32_t> ContainerWriter::Impl::texture_first_use(
    const std::vector<std::uint32_t>& keyframe) const {
  const auto it = type_counts.find(f::kChunkTexture);
  std::vector<std::uint32_t> first(it == type_counts.end() ? 0 : it->second, f::kNone);
  for (std::size_t k = 0; k < keyframe.size() && k < keyframe_textures.size(); ++k) {
    if (keyframe[k] == f::kNone) continue;
    const KeyframeTextures& kt = keyframe_textures[k];
    if (kt.all) {
      for (std::uint32_t& t : first) t = std::min(t, keyframe[k]);
      continue;
    }
    for (std::uint32_t t : kt.textures)
      if (t < first.size()) first[t] = std::min(first[t], keyframe[k]);
  }
  suffix_min(first);
  return first;
}

/// Splits one stream into chunks: its records grouped by segment (append order within one), a
/// chunk closed at a segment change or before it would exceed the chunk size. Sets each record's
/// payload offset; chunk_segment receives the segment of each chunk returned.
std::vector<ContainerWriter::Impl::Placed> ContainerWriter::Impl::pack_stream(
    std::uint32_t stream, const std::vector<std::uint32_t>& segment,
    std::vector<std::uint32_t>& chunk_segment) {
  std::vector<std::uint32_t>& ids = stream_records[stream];
  for (std::uint32_t r = 0; r < records.size(); ++r)
    if (records[r].stream == stream) ids.push_back(r);
  std::stable_sort(ids.begin(), ids.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return segment[a] < segment[b]; });
  const std::uint64_t limit = std::min(opt.stream_chunk_bytes, opt.limits.max_chunk_bytes);
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    Record& r = records[ids[i]];
    const bool fresh =
        placed.empty() || segment[ids[i]] != chunk_segment.back() ||
        (placed.back().payload_bytes > 0 && placed.back().payload_bytes + r.bytes > limit);
    if (fresh) {
      placed.push_back({f::kNone, stream, i, 0, 0});
      chunk_segment.push_back(segment[ids[i]]);
    }
    r.offset = placed.back().payload_bytes;
    placed.back().payload_bytes += r.bytes;
    ++placed.back().count;
  }
  return placed;
}

/// The data chunks in faststart order: per segment its first-needed textures, then keyframes
/// with their skin bindings, then its stream chunks; then the never-needed chunks' segment
/// (unused keyframes, unreferenced records); then the ancillary and other chunks, in add order:
/// playback needs none of them (dict is large; skim is small but only a skim player reads it,
/// and it can seek to it through the index), and an unknown type has no known first use.
Result<std::vector<ContainerWriter::Impl::Placed>> ContainerWriter::Impl::plan_faststart(
    std::uint32_t segment_frames) {
  const auto segments = std::uint32_t((frames.size() + segment_frames - 1) / segment_frames);
  const std::uint32_t tail = segments;  // chunks no frame needs
  auto segment_of = [&](std::uint32_t frame) {
    return frame == f::kNone ? tail : frame / segment_frames;
  };
  std::vector<std::vector<Placed>> textures(tail + 1), keyframes(tail + 1), stream_chunks(tail + 1);
  std::vector<Placed> others;
  const std::vector<std::uint32_t> key_first = keyframe_first_use();
  const std::vector<std::uint32_t> tex_first = texture_first_use(key_first);
  std::map<std::uint32_t, std::uint32_t> ordinal;
  std::uint32_t keyframe = 0;
  std::vector<std::uint32_t> coded_keyframe;  // per KFRM ordinal: its keyframe number
  for (std::uint32_t i = 1; i < chunks.size(); ++i) {
    const ChunkInfo& c = chunks[i];
    const std::uint32_t n = ordinal[c.type]++;
    const Placed p{i, 0, 0, 0, c.payload_bytes};
    if (c.type == f::kChunkTexture) {
      textures[segment_of(tex_first[n])].push_back(p);
    } else if (is_keyframe_type(c.type)) {
      if (c.type == f::kChunkKeyframe) coded_keyframe.push_back(keyframe);
      keyframes[segment_of(key_first[keyframe++])].push_back(p);
    } else if (c.type == f::kChunkSkin) {
      // The j-th SKIN belongs to the j-th KFRM (a SKIN may precede its KFRM in the chunk list).
      std::uint32_t k = f::kNone;
      if (n < coded_keyframe.size()) {
        k = coded_keyframe[n];
      } else {
        std::uint32_t kfrm = 0, number = 0;
        for (const ChunkInfo& d : chunks) {
          if (!is_keyframe_type(d.type)) continue;
          if (d.type == f::kChunkKeyframe && kfrm++ == n) {
            k = number;
            break;
          }
          ++number;
        }
      }
      keyframes[segment_of(k < key_first.size() ? key_first[k] : f::kNone)].push_back(p);
    } else {
      others.push_back(p);
    }
  }
  std::vector<std::uint32_t> record_segment = record_first_use();
  for (std::uint32_t& s : record_segment) s = segment_of(s);
  stream_records.assign(streams.size(), {});
  for (std::uint32_t s = 0; s < streams.size(); ++s) {
    std::vector<std::uint32_t> chunk_segment;
    const std::vector<Placed> packed = pack_stream(s, record_segment, chunk_segment);
    for (std::size_t c = 0; c < packed.size(); ++c)
      stream_chunks[chunk_segment[c]].push_back(packed[c]);
  }
  std::vector<Placed> order;
  for (std::uint32_t s = 0; s <= tail; ++s) {
    for (const auto* group : {&textures[s], &keyframes[s], &stream_chunks[s]})
      order.insert(order.end(), group->begin(), group->end());
  }
  order.insert(order.end(), others.begin(), others.end());
  return order;
}

/// Copies one placed chunk to `out`: a whole chunk byte for byte from `data`, or a stream chunk
/// assembled from its records (adjacent records read at once).
Status ContainerWriter::Impl::emit_placed(const Placed& p, std::vector<std::uint8_t>& buf) {
  if (p.added != f::kNone) {
    const ChunkInfo& c = chunks[p.added];
    const std::uint64_t n = chunk_bytes(c.payload_bytes);
    buf.resize(std::size_t(std::min<std::uint64_t>(n, 1u << 20)));
    for (std::uint64_t done = 0; done < n;) {
      const auto step = std::size_t(std::min<std::uint64_t>(buf.size(), n - done));
      T3DV_RETURN_IF_ERROR(read_data(c.offset + done, step, buf.data()));
      T3DV_RETURN_IF_ERROR(emit(out.fd(), {buf.data(), step}, true));
      done += step;
    }
    out_pos += n;
    return {};
  }
  buf.resize(std::size_t(p.payload_bytes));
  const std::vector<std::uint32_t>& ids = stream_records[p.stream];
  if (p.count == 0) return emit_chunk(out.fd(), out_pos, streams[p.stream].type, buf, true);
  // A chunk's records are in append order, so ascending in `data`, interleaved with the other
  // streams' records: one read of the span when it is not much larger than the payload.
  const Record& first = records[ids[p.first]];
  const Record& last = records[ids[p.first + p.count - 1]];
  const std::uint64_t span = last.data_offset + last.bytes - first.data_offset;
  if (span <= 2 * p.payload_bytes + (64u << 10)) {
    span_buf.resize(std::size_t(span));
    T3DV_RETURN_IF_ERROR(read_data(first.data_offset, span_buf.size(), span_buf.data()));
    for (std::size_t i = p.first; i < p.first + p.count; ++i) {
      const Record& r = records[ids[i]];
      std::memcpy(buf.data() + r.offset, span_buf.data() + (r.data_offset - first.data_offset),
                  r.bytes);
    }
    return emit_chunk(out.fd(), out_pos, streams[p.stream].type, buf, true);
  }
  for (std::size_t i = p.first; i < p.first + p.count;) {
    const Record& r = records[ids[i]];
    std::uint64_t run = r.bytes;
    std::size_t j = i + 1;
    for (; j < p.first + p.count; ++j) {
      const Record& q = records[ids[j]];
      if (q.data_offset != r.data_offset + run || q.offset != r.offset + run) break;
      run += q.bytes;
    }
    T3DV_RETURN_IF_ERROR(read_data(r.data_offset, std::size_t(run), buf.data() + r.offset));
    i = j;
  }
  return emit_chunk(out.fd(), out_pos, streams[p.stream].type, buf, true);
}

/// Faststart: HEAD, INDX, then the data in segment order (plan_faststart), then TRLR.
Status ContainerWriter::Impl::finish_faststart() {
  for (Stream& s : streams) s.open = false;
  T3DV_RETURN_IF_ERROR(flush_data());
  if (frames.size() != opt.frame_count) {
    return invalid_argument(path + ": " + std::to_string(frames.size()) +
                            " frames added, the header announces " +
                            std::to_string(opt.frame_count));
  }
  T3DV_RETURN_IF_ERROR(check_frames());
  FaststartSegmentRequest request{opt.frame_count,
                                  opt.fps_num,
                                  opt.fps_den,
                                  std::uint32_t(streams.size()),
                                  std::uint32_t(chunks.size() + 2),
                                  opt.limits};
  auto segment_frames = faststart_segment_frames(request);
  if (!segment_frames.ok())
    return invalid_argument(path + ": " + segment_frames.status().message());
  std::uint32_t segment = *segment_frames;
  T3DV_ASSIGN_OR_RETURN(std::vector<Placed> order, plan_faststart(segment));
  // The bound counts two chunks per segment and stream; segments holding more than twice the
  // stream chunk size need more: longer segments until the chunks fit, or one segment.
  while (order.size() + 3 > opt.limits.max_chunk_count && segment < frames.size()) {
    segment = std::uint32_t(std::min<std::uint64_t>(2ull * segment, frames.size()));
    T3DV_ASSIGN_OR_RETURN(order, plan_faststart(segment));
  }
  if (order.size() + 3 > opt.limits.max_chunk_count) {
    return invalid_argument(path + ": more than " + std::to_string(opt.limits.max_chunk_count) +
                            " chunks");
  }
  const auto chunk_count = std::uint32_t(order.size() + 3);
  T3DV_ASSIGN_OR_RETURN(const std::uint64_t index_payload_bytes,
                        checked_index_payload_bytes(chunk_count));
  // The final chunk table; `added` keeps the data file's offsets of the chunks added whole.
  std::vector<ChunkInfo> added = std::move(chunks);
  chunks = {added[0], {f::kChunkIndex, 0, out_pos, index_payload_bytes, 0, true}};
  std::uint64_t pos = out_pos + chunk_bytes(index_payload_bytes);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Placed& p = order[i];
    const std::uint32_t type = p.added != f::kNone ? added[p.added].type : streams[p.stream].type;
    chunks.push_back({type, 0, pos, p.payload_bytes, 0, true});
    pos += chunk_bytes(p.payload_bytes);
    for (std::size_t r = p.first; p.added == f::kNone && r < p.first + p.count; ++r)
      records[stream_records[p.stream][r]].chunk = std::uint32_t(i + 2);
  }
  const std::uint64_t index_offset = out_pos, trailer_offset = pos;
  chunks.push_back({f::kChunkTrailer, 0, trailer_offset, f::kTrailerPayloadBytes, 0, true});
  std::vector<std::uint8_t> index = index_payload(chunk_count);
  append_frames(index);
  T3DV_RETURN_IF_ERROR(emit_chunk(out.fd(), out_pos, f::kChunkIndex, index, true));
  index = {};
  chunks = std::move(added);  // emit_placed reads the data file's offsets
  std::vector<std::uint8_t> buf;
  for (const Placed& p : order) T3DV_RETURN_IF_ERROR(emit_placed(p, buf));
  data.discard();
  return write_trailer_and_rename(index_offset, chunk_count, trailer_offset);
}

// --- public API -----------------------------------------------------------------------------

ContainerWriter::ContainerWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ContainerWriter::ContainerWriter(ContainerWriter&&) noexcept = default;
ContainerWriter& ContainerWriter::operator=(ContainerWriter&&) noexcept = default;
ContainerWriter::~ContainerWriter() = default;

Result<ContainerWriter> ContainerWriter::create(const std::string& path,
                                                const WriterOptions& options) {
  if (options.fps_num == 0 || options.fps_den == 0) {
    return invalid_argument(path + ": frame rate terms must be positive");
  }
  if (options.profile != f::kProfileBaseline) {
    return invalid_argument(path + ": unknown profile " + std::to_string(options.profile));
    if (options.version_major != f::kVersionMajor &&
        options.version_major != f::kVersionMajorDerived)
      return invalid_argument(path + ": cannot write format version " +
                              std::to_string(options.version_major) + ".x");
  }
  if (options.frame_count > options.limits.max_frames) {
    return invalid_argument(path + ": " + std::to_string(options.frame_count) +
                            " frames exceed the limit of " +
                            std::to_string(options.limits.max_frames));
  }
  if (options.limits.max_chunk_count < 3)
    return invalid_argument(path + ": chunk count limit below 3");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->opt = options;
  impl->hash = XXH3_createState();
  if (!impl->hash) return internal_error("XXH3_createState failed");
  XXH3_64bits_reset(impl->hash);
  T3DV_ASSIGN_OR_RETURN(impl->out, temp_files::create_temp_file(path, "part"));
  if (options.faststart) {
    T3DV_ASSIGN_OR_RETURN(impl->data, temp_files::create_temp_file(path, "data"));
  }
  // Preamble and HEAD are known now (the frame count is announced up front).
  std::vector<std::uint8_t> pre;
  pre.reserve(f::kPreambleBytes);
  ByteWriter w(pre);
  w.bytes(f::kSignature);
  w.u16(options.version_major);
  w.u16(f::kVersionMinor);
  w.u32(std::uint32_t(XXH3_64bits(pre.data(), pre.size())));
  T3DV_RETURN_IF_ERROR(impl->emit(impl->out.fd(), pre, true));
  impl->out_pos = pre.size();
  const auto head = impl->head_payload();
  T3DV_RETURN_IF_ERROR(impl->write_chunk(f::kChunkHeader, head));
  return ContainerWriter(std::move(impl));
}

Result<std::uint32_t> ContainerWriter::add_chunk(std::uint32_t type,
                                                 std::span<const std::uint8_t> payload) {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  T3DV_RETURN_IF_ERROR(m.check_chunk(type, payload.size()));
  Status s = m.write_chunk(type, payload);
  if (!s.ok()) return m.fail(s);
  if (m.opt.faststart && type == f::kChunkKeyframe) m.note_keyframe_textures(payload);
  // A derived keyframe uses its base's textures, which arrive with the (earlier) base.
  if (m.opt.faststart && type == f::kChunkDerivedKeyframe) m.keyframe_textures.emplace_back();
  return m.type_counts[type]++;
}

Result<StreamHandle> ContainerWriter::begin_stream(std::uint32_t type) {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  T3DV_RETURN_IF_ERROR(m.check_chunk(type, 0));
  m.streams.push_back({type, {}, {}, true});
  return StreamHandle{std::uint32_t(m.streams.size() - 1)};
}

Result<RecordHandle> ContainerWriter::append_record(StreamHandle stream,
                                                    std::span<const std::uint8_t> record) {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  if (stream.id >= m.streams.size() || !m.streams[stream.id].open) {
    return invalid_argument(m.path + ": append to a stream that is not open");
  }
  if (record.size() > m.opt.limits.max_chunk_bytes || record.size() > 0xFFFFFFFFull) {
    return invalid_argument(m.path + ": record of " + std::to_string(record.size()) +
                            " bytes is too large");
  }
  if (m.opt.faststart) return m.append_to_data(stream.id, record);
  Impl::Stream& s = m.streams[stream.id];
  if (!s.buf.empty() && s.buf.size() + record.size() >
                            std::min(m.opt.stream_chunk_bytes, m.opt.limits.max_chunk_bytes)) {
    Status st = m.flush_stream(stream.id);
    if (!st.ok()) return m.fail(st);
  }
  Impl::Record r;
  r.stream = stream.id;
  r.bytes = std::uint32_t(record.size());
  r.offset = s.buf.size();
  r.xxh3 = xxh3_64(record);
  s.buf.insert(s.buf.end(), record.begin(), record.end());
  s.pending.push_back(std::uint32_t(m.records.size()));
  m.records.push_back(r);
  if (m.records.size() >= f::kNone) return invalid_argument(m.path + ": too many records");
  return RecordHandle{std::uint32_t(m.records.size() - 1)};
}

Status ContainerWriter::end_stream(StreamHandle stream) {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  if (stream.id >= m.streams.size() || !m.streams[stream.id].open) {
    return invalid_argument(m.path + ": end of a stream that is not open");
  }
  Status s = m.flush_stream(stream.id);
  if (!s.ok()) return m.fail(s);
  m.streams[stream.id].open = false;
  return {};
}

Status ContainerWriter::add_frame(const FrameRecordSpec& frame) {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  if (m.frames.size() >= m.opt.frame_count) {
    return invalid_argument(m.path + ": more frames than the " + std::to_string(m.opt.frame_count) +
                            " announced");
  }
  m.frames.push_back(frame);
  return {};
}

Status ContainerWriter::finish() {
  Impl& m = *impl_;
  if (m.failed || m.finished) return invalid_argument(m.path + ": writer is closed");
  Status s = m.finish();
  if (!s.ok()) return m.fail(s);
  return {};
}

}  // namespace t3dv
