// ContainerWriter: streams chunks to a temporary file beside the target and renames it on
// finish(). The file checksum is accumulated while writing (XXH3 streaming state), so the data is
// written once; the faststart layout copies the data chunks once, after the index.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <cerrno>
#include <cstring>

#include "../core/temp_files.h"
#include "bytes.h"
#include "t3dv/container.h"

namespace t3dv {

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
  FieldWriter w(h);
  w.u32(type);
  w.u32(flags);
  w.u64(payload.size());
  w.u64(xxh3_64(payload));
  w.u64(XXH3_64bits(h.data(), h.size()));
  return h;
}

bool reserved_type(std::uint32_t t) {
  return t == f::kChunkHeader || t == f::kChunkIndex || t == f::kChunkTrailer;
}

}  // namespace

struct ContainerWriter::Impl {
  std::string path;
  WriterOptions opt;
  temp_files::TempEntry out;      // the file that becomes `path`
  temp_files::TempEntry data;     // faststart only: the data chunks, copied after the index
  XXH3_state_t* hash = nullptr;   // file checksum of `out`, bytes [0, trailer)
  std::uint64_t out_pos = 0;      // bytes written to `out`
  std::uint64_t data_pos = 0;     // bytes written to the data file (faststart)
  std::vector<ChunkInfo> chunks;  // final offsets, except data chunks of faststart (relative)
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
  };
  std::vector<Stream> streams;
  std::vector<Record> records;
  std::vector<FrameRecordSpec> frames;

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

  /// Writes one chunk (header, payload, padding) to `out`, or to `data` when faststart.
  Status write_chunk(std::uint32_t type, std::span<const std::uint8_t> payload) {
    const bool to_data = opt.faststart && !reserved_type(type);
    const int fd = to_data ? data.fd() : out.fd();
    std::uint64_t& pos = to_data ? data_pos : out_pos;
    const auto h = chunk_header(type, 0, payload);
    ChunkInfo c;
    c.type = type;
    c.offset = pos;
    c.payload_bytes = payload.size();
    c.payload_xxh3 = xxh3_64(payload);
    static constexpr std::uint8_t kZeros[8] = {};
    const std::uint64_t pad = padding_after(payload.size());
    T3DV_RETURN_IF_ERROR(emit(fd, h, !to_data));
    T3DV_RETURN_IF_ERROR(emit(fd, payload, !to_data));
    T3DV_RETURN_IF_ERROR(emit(fd, {kZeros, std::size_t(pad)}, !to_data));
    pos += h.size() + payload.size() + pad;
    chunks.push_back(c);
    return {};
  }

  Status check_chunk(std::uint32_t type, std::uint64_t bytes) const {
    if (!f::is_valid_type(type) || reserved_type(type)) {
      return invalid_argument(path + ": cannot add a chunk of type " + f::type_name(type));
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
    for (const ChunkInfo& c : chunks) keyframes += c.type == f::kChunkKeyframe;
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
    FieldWriter w(p);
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
    FieldWriter w(p);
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
    FieldWriter w(p);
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
};

Status ContainerWriter::Impl::finish() {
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
  // Chunk table: everything written so far, then INDX (unless faststart: already placed at 1),
  // then TRLR.
  const auto chunk_count = std::uint32_t(chunks.size() + 2);
  const std::uint64_t index_payload_bytes =
      f::kIndexPrefixBytes + std::uint64_t(chunk_count) * f::kChunkEntryBytes +
      frames.size() * (f::kFrameEntryPrefixBytes + f::kRecordSlots * f::kRecordRefBytes);
  if (index_payload_bytes > opt.limits.max_chunk_bytes) {
    return invalid_argument(path + ": the index of " + std::to_string(index_payload_bytes) +
                            " bytes exceeds the chunk size limit");
  }
  const std::uint64_t index_chunk_bytes =
      f::kChunkHeaderBytes + index_payload_bytes + padding_after(index_payload_bytes);
  std::uint64_t index_offset;
  if (opt.faststart) {
    // Data chunks move down by the index's size; INDX becomes entry 1.
    index_offset = out_pos;
    for (std::size_t i = 1; i < chunks.size(); ++i) chunks[i].offset += out_pos + index_chunk_bytes;
    ChunkInfo idx{f::kChunkIndex, 0, index_offset, index_payload_bytes, 0, true};
    chunks.insert(chunks.begin() + 1, idx);
    // Record references name chunks by index: those after HEAD shift by one.
    for (Record& r : records) ++r.chunk;
  } else {
    index_offset = out_pos;
    chunks.push_back({f::kChunkIndex, 0, index_offset, index_payload_bytes, 0, true});
  }
  const std::uint64_t trailer_offset =
      index_offset + index_chunk_bytes + (opt.faststart ? data_pos : 0);
  chunks.push_back({f::kChunkTrailer, 0, trailer_offset, f::kTrailerPayloadBytes, 0, true});

  std::vector<std::uint8_t> index = index_payload(chunk_count);
  append_frames(index);
  chunks.pop_back();  // write_chunk records INDX and TRLR again; keep the table exact
  if (opt.faststart) {
    chunks.erase(chunks.begin() + 1);
  } else {
    chunks.pop_back();
  }
  T3DV_RETURN_IF_ERROR(write_chunk(f::kChunkIndex, index));
  if (opt.faststart) {
    // Copy the data chunks after the index, hashing them into the file checksum.
    std::vector<std::uint8_t> buf(1u << 20);
    for (std::uint64_t done = 0; done < data_pos;) {
      const std::size_t n = std::size_t(std::min<std::uint64_t>(buf.size(), data_pos - done));
      const ssize_t got = ::pread(data.fd(), buf.data(), n, off_t(done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return io_error(path + ": reading back the temporary data file failed");
      T3DV_RETURN_IF_ERROR(emit(out.fd(), {buf.data(), std::size_t(got)}, true));
      done += std::uint64_t(got);
    }
    out_pos += data_pos;
    data.discard();
  }
  std::vector<std::uint8_t> trailer;
  FieldWriter w(trailer);
  w.u64(index_offset);
  w.u64(chunk_count);
  w.u64(trailer_offset + f::kTrailerChunkBytes);
  w.u64(XXH3_64bits_digest(hash));
  w.bytes(f::kEndMarker);
  T3DV_RETURN_IF_ERROR(write_chunk(f::kChunkTrailer, trailer));
  if (out_pos != trailer_offset + f::kTrailerChunkBytes) {
    return internal_error(path + ": writer layout mismatch");
  }
  if (::fsync(out.fd()) != 0) return io_error(path + ": fsync failed: " + std::strerror(errno));
  T3DV_RETURN_IF_ERROR(out.close_and_rename(path));
  finished = true;
  return {};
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
  FieldWriter w(pre);
  w.bytes(f::kSignature);
  w.u16(f::kVersionMajor);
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
  // Final chunk-table index: faststart inserts INDX at position 1 before the data chunks.
  const auto index = std::uint32_t(m.chunks.size() + (m.opt.faststart ? 1 : 0));
  Status s = m.write_chunk(type, payload);
  if (!s.ok()) return m.fail(s);
  return index;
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
