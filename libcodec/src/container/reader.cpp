// ContainerReader: validates the framing of spec/t3dv-format.md at open (preamble, HEAD, TRLR,
// INDX, every chunk header and padding, every index cross-reference), then serves payloads and
// records with their checksums checked as they are read.
#include <xxhash.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <limits>
#include <optional>

#include "byte_source.h"
#include "bytes.h"
#include "t3dv/container.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {

using namespace byte_codec;
using namespace container_detail;
namespace f = format;

namespace {

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

/// The raw fields of a chunk header.
struct RawChunkHeader {
  std::uint32_t type = 0;
  std::uint32_t flags = 0;
  std::uint64_t payload_bytes = 0;
  std::uint64_t payload_xxh3 = 0;
  std::uint64_t header_xxh3 = 0;
};

RawChunkHeader decode_chunk_header(const std::uint8_t* p) {
  RawChunkHeader h;
  h.type = load_u32(p);
  h.flags = load_u32(p + 4);
  h.payload_bytes = load_u64(p + 8);
  h.payload_xxh3 = load_u64(p + 16);
  h.header_xxh3 = load_u64(p + 24);
  return h;
}

/// Whether a reader of files of major version `major` knows chunk type t (KDRV exists in 2.0
/// files only: in a 1.0 file it is an unknown critical chunk, as a 1.0 reader sees it).
bool is_known_type(std::uint32_t t, std::uint16_t major) {
  if (t == f::kChunkDerivedKeyframe) return major == f::kVersionMajorDerived;
  switch (t) {
    case f::kChunkHeader:
    case f::kChunkKeyframe:
    case f::kChunkTexture:
    case f::kChunkSkin:
    case f::kChunkTransforms:
    case f::kChunkResiduals:
    case f::kChunkDictionary:
    case f::kChunkSkim:
    case f::kChunkIndex:
    case f::kChunkTrailer:
      return true;
    default:
      return false;
  }
}

/// The chunk type a record slot must reference (0 = any stream type).
std::uint32_t slot_type(std::uint32_t slot) {
  if (slot == f::kSlotTransforms) return f::kChunkTransforms;
  if (slot == f::kSlotResiduals) return f::kChunkResiduals;
  return 0;
}

}  // namespace

struct ContainerReader::Impl {
  std::string name;
  DecoderLimits limits;
  std::unique_ptr<ByteSource> src;
  FileHeader header;
  std::uint64_t size = 0;
  std::uint64_t trailer_offset = 0;
  std::uint64_t index_offset = 0;
  std::uint64_t file_xxh3 = 0;
  std::uint32_t record_slots = 0;
  std::vector<ChunkInfo> chunks;
  std::vector<std::uint32_t> keyframe_chunks;  // KFRM and (2.0) KDRV chunks, in file order
  // Per keyframe: the ordinal of its SKIN (the j-th KFRM's is the j-th SKIN), kNone if derived.
  std::vector<std::uint32_t> skin_of_keyframe;
  std::uint32_t coded_keyframes = 0;
  std::vector<std::uint32_t> texture_chunks;
  // Frame table, flat: frame i's slots are refs[i * record_slots ...].
  std::vector<std::uint32_t> frame_keyframe;
  std::vector<std::uint32_t> frame_intra;
  std::vector<std::uint32_t> frame_flags;
  std::vector<RecordRef> refs;

  // Push stream (ContainerReader::stream, spec/t3dv-format.md §6.4). A reader opened any other
  // way has the whole file: opened and complete, every chunk ready.
  GrowingSource* growing = nullptr;
  bool opened = true;                   // the index has been read and checked
  bool complete = true;                 // the trailer has arrived and been checked
  bool header_read = false;             // HEAD has arrived and been checked
  bool standard_layout_stream = false;  // not faststart: opens at end_of_input()
  Status stream_failure;                // sticky: the stream failed and stays failed
  enum class Arrival : std::uint8_t { kPending, kReady, kDamaged };
  std::vector<Arrival> arrival;    // per chunk; empty when the reader has the whole file
  std::vector<Status> damage;      // per chunk: the payload checksum error of a kDamaged chunk
  std::uint32_t next_arrival = 0;  // chunks complete in file order: the next to verify

  bool newer_minor() const { return header.version_minor > f::kVersionMinor; }

  Status err(StatusCode code, std::uint64_t offset, const std::string& what) const {
    return {code, at_byte(name, offset, what)};
  }
  Status chunk_err(StatusCode code, std::uint32_t type, std::uint64_t offset,
                   const std::string& what) const {
    return err(code, offset, f::type_name(type) + " chunk: " + what);
  }

  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const {
    return src->read(offset, bytes, out);
  }

  Status open();
  Status read_preamble();
  /// Reads and checks the chunk header at `offset` (header checksum, type validity); the caller
  /// checks what it expects of the fields.
  Result<RawChunkHeader> read_chunk_header(std::uint64_t offset, const char* what) const;
  Result<std::vector<std::uint8_t>> read_payload(std::uint32_t type, std::uint64_t offset,
                                                 const RawChunkHeader& h) const;
  Status read_head();
  Status read_trailer(std::uint64_t& chunk_count);
  /// `trailer_chunk_count`: the trailer's count, or nullopt in a stream before it arrives.
  Status read_index(std::optional<std::uint64_t> trailer_chunk_count);
  /// `headers`: also confirm each chunk's own header (a stream does it as each chunk arrives).
  Status check_chunk_table(bool headers);
  /// §6.2 item 4 for chunk i: its header at the listed offset and the zero padding before it.
  Status check_listed_header(std::uint32_t i);
  std::uint64_t chunk_end(std::uint32_t i) const {
    const ChunkInfo& c = chunks[i];
    return c.offset + f::kChunkHeaderBytes + c.payload_bytes + padding_after(c.payload_bytes);
  }
  Status chunk_ready(std::uint32_t i) const;
  // Push stream steps (§6.4).
  Status advance_stream();
  Status open_stream_index();
  Status verify_arrived_chunk(std::uint32_t i);
  Status finish_stream();
  Status fail_stream(Status s) {
    stream_failure = s;
    return s;
  }
  Status check_frames(std::span<const std::uint8_t> table);
  Status hash_range(std::uint64_t offset, std::uint64_t bytes, std::uint64_t& out) const;
};

Status ContainerReader::Impl::read_preamble() {
  size = src->size();
  if (size < f::kPreambleBytes) {
    return err(StatusCode::kParseError, 0,
               "not a .t3dv file: " + std::to_string(size) + " bytes, shorter than the preamble");
  }
  std::uint8_t p[f::kPreambleBytes];
  T3DV_RETURN_IF_ERROR(read(0, sizeof p, p));
  if (!std::equal(f::kSignature.begin(), f::kSignature.end(), p)) {
    return err(StatusCode::kParseError, 0, "not a .t3dv file (bad magic)");
  }
  const std::uint32_t check = load_u32(p + 12);
  if (!checksum_ok(check, std::uint32_t(XXH3_64bits(p, 12)))) {
    return err(StatusCode::kCorrupt, 12, "preamble checksum mismatch");
  }
  header.version_major = load_u16(p + 8);
  header.version_minor = load_u16(p + 10);
  if (header.version_major != f::kVersionMajor && header.version_major != f::kVersionMajorDerived) {
    return err(StatusCode::kUnsupported, 8,
               "format version " + std::to_string(header.version_major) + "." +
                   std::to_string(header.version_minor) +
                   " is not supported (this reader reads major versions " +
                   std::to_string(f::kVersionMajor) + " and " +
                   std::to_string(f::kVersionMajorDerived) +
                   (header.version_major == 0 ? "; 0.x drafts must be re-encoded" : "") + ")");
  }
  return {};
}

Result<RawChunkHeader> ContainerReader::Impl::read_chunk_header(std::uint64_t offset,
                                                                const char* what) const {
  if (offset % f::kAlignment != 0) {
    return err(StatusCode::kParseError, offset, std::string(what) + ": misaligned chunk offset");
  }
  if (!range_inside(offset, f::kChunkHeaderBytes, size)) {
    return err(StatusCode::kParseError, offset,
               std::string(what) + ": chunk header extends past the end of the file (" +
                   std::to_string(size) + " bytes)");
  }
  std::uint8_t b[f::kChunkHeaderBytes];
  T3DV_RETURN_IF_ERROR(read(offset, sizeof b, b));
  const RawChunkHeader h = decode_chunk_header(b);
  if (!checksum_ok(h.header_xxh3, XXH3_64bits(b, 24))) {
    return err(StatusCode::kCorrupt, offset,
               std::string(what) + ": chunk header checksum mismatch (type field reads " +
                   f::type_name(h.type) + ")");
  }
  if (!f::is_valid_type(h.type)) {
    return err(StatusCode::kParseError, offset,
               std::string(what) + ": invalid chunk type " + f::type_name(h.type));
  }
  return h;
}

Result<std::vector<std::uint8_t>> ContainerReader::Impl::read_payload(
    std::uint32_t type, std::uint64_t offset, const RawChunkHeader& h) const {
  // Callers have bounded h.payload_bytes by the limits and the file size.
  std::vector<std::uint8_t> p(std::size_t(h.payload_bytes));
  T3DV_RETURN_IF_ERROR(read(offset + f::kChunkHeaderBytes, h.payload_bytes, p.data()));
  const std::uint64_t got = XXH3_64bits(p.data(), p.size());
  if (!checksum_ok(h.payload_xxh3, got)) {
    return chunk_err(StatusCode::kCorrupt, type, offset,
                     "payload checksum mismatch (stored " + hex64(h.payload_xxh3) + ", computed " +
                         hex64(got) + ")");
  }
  return p;
}

Status ContainerReader::Impl::read_head() {
  const std::uint64_t at = f::kPreambleBytes;
  T3DV_ASSIGN_OR_RETURN(RawChunkHeader h, read_chunk_header(at, "file header"));
  if (h.type != f::kChunkHeader) {
    return err(StatusCode::kParseError, at,
               "the first chunk is " + f::type_name(h.type) + ", expected HEAD");
  }
  if (h.payload_bytes < f::kHeadPayloadBytes || h.payload_bytes > f::kHeadPayloadMaxBytes) {
    return chunk_err(StatusCode::kParseError, h.type, at,
                     "payload of " + std::to_string(h.payload_bytes) + " bytes (expected " +
                         std::to_string(f::kHeadPayloadBytes) + " to " +
                         std::to_string(f::kHeadPayloadMaxBytes) + ")");
  }
  if (!range_inside(at + f::kChunkHeaderBytes, h.payload_bytes, size)) {
    return chunk_err(StatusCode::kParseError, h.type, at,
                     "payload extends past the end of the file (truncated)");
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> p, read_payload(h.type, at, h));
  ByteReader r(p);
  header.flags = r.u32();
  header.profile = r.u32();
  header.fps_num = r.u32();
  header.fps_den = r.u32();
  header.frame_count = r.u32();
  const std::uint64_t payload_at = at + f::kChunkHeaderBytes;
  if (!newer_minor()) {
    // Reserved bytes and unknown flags are errors in files this reader fully understands.
    if (h.flags != 0) return chunk_err(StatusCode::kParseError, h.type, at, "unknown chunk flags");
    if (h.payload_bytes != f::kHeadPayloadBytes) {
      return chunk_err(StatusCode::kParseError, h.type, at,
                       "payload of " + std::to_string(h.payload_bytes) + " bytes, version " +
                           std::to_string(header.version_major) + "." +
                           std::to_string(header.version_minor) + " defines " +
                           std::to_string(f::kHeadPayloadBytes));
    }
    if (header.flags & ~f::kKnownFileFlags) {
      return err(StatusCode::kParseError, payload_at, "HEAD chunk: unknown file flags");
    }
    for (std::size_t i = 20; i < f::kHeadPayloadBytes; ++i) {
      if (p[i] != 0)
        return err(StatusCode::kParseError, payload_at + i, "HEAD chunk: reserved byte not zero");
    }
  }
  if (header.profile != f::kProfileBaseline) {
    return err(StatusCode::kUnsupported, payload_at + 4,
               "HEAD chunk: unknown profile " + std::to_string(header.profile));
  }
  if (header.fps_num == 0 || header.fps_den == 0) {
    return err(StatusCode::kParseError, payload_at + 8,
               "HEAD chunk: frame rate " + std::to_string(header.fps_num) + "/" +
                   std::to_string(header.fps_den) + " (both terms must be positive)");
  }
  if (header.frame_count > limits.max_frames) {
    return err(StatusCode::kLimitExceeded, payload_at + 16,
               "HEAD chunk: " + std::to_string(header.frame_count) +
                   " frames, more than the limit of " + std::to_string(limits.max_frames));
  }
  return {};
}

Status ContainerReader::Impl::read_trailer(std::uint64_t& chunk_count) {
  const std::uint64_t min_size =
      f::kPreambleBytes + f::kChunkHeaderBytes + f::kHeadPayloadBytes + f::kTrailerChunkBytes;
  if (size < min_size || (size - f::kTrailerChunkBytes) % f::kAlignment != 0) {
    return err(StatusCode::kParseError, size,
               "no trailer at the end of the file (" + std::to_string(size) +
                   " bytes): truncated or not a complete .t3dv file");
  }
  trailer_offset = size - f::kTrailerChunkBytes;
  const std::uint64_t at = trailer_offset;
  auto trailer_bad = [&](StatusCode code, std::uint64_t where, const std::string& what) {
    return err(code, where, "trailer: " + what + " (file truncated or damaged)");
  };
  std::uint8_t b[f::kTrailerChunkBytes];
  T3DV_RETURN_IF_ERROR(read(at, sizeof b, b));
  const RawChunkHeader h = decode_chunk_header(b);
  if (!checksum_ok(h.header_xxh3, XXH3_64bits(b, 24))) {
    return trailer_bad(StatusCode::kCorrupt, at, "chunk header checksum mismatch");
  }
  if (h.type != f::kChunkTrailer) {
    return trailer_bad(StatusCode::kParseError, at,
                       "the last chunk is " + f::type_name(h.type) + ", expected TRLR");
  }
  if (h.flags != 0 && !newer_minor()) {
    return trailer_bad(StatusCode::kParseError, at, "unknown chunk flags");
  }
  if (h.payload_bytes != f::kTrailerPayloadBytes) {
    return trailer_bad(StatusCode::kParseError, at,
                       "payload of " + std::to_string(h.payload_bytes) + " bytes, expected " +
                           std::to_string(f::kTrailerPayloadBytes));
  }
  const std::uint8_t* p = b + f::kChunkHeaderBytes;
  if (!checksum_ok(h.payload_xxh3, XXH3_64bits(p, f::kTrailerPayloadBytes))) {
    return trailer_bad(StatusCode::kCorrupt, at, "payload checksum mismatch");
  }
  if (!std::equal(f::kEndMarker.begin(), f::kEndMarker.end(), p + 32)) {
    return trailer_bad(StatusCode::kParseError, at + f::kChunkHeaderBytes + 32, "bad end marker");
  }
  index_offset = load_u64(p);
  chunk_count = load_u64(p + 8);
  const std::uint64_t file_bytes = load_u64(p + 16);
  file_xxh3 = load_u64(p + 24);
  if (file_bytes != size) {
    return trailer_bad(StatusCode::kParseError, at + f::kChunkHeaderBytes + 16,
                       "records a file of " + std::to_string(file_bytes) + " bytes, but it has " +
                           std::to_string(size));
  }
  if (chunk_count < 3 || chunk_count > limits.max_chunk_count) {
    return err(chunk_count < 3 ? StatusCode::kParseError : StatusCode::kLimitExceeded,
               at + f::kChunkHeaderBytes + 8,
               "TRLR chunk: chunk count " + std::to_string(chunk_count) +
                   (chunk_count < 3
                        ? " (a file has at least HEAD, INDX and TRLR)"
                        : ", more than the limit of " + std::to_string(limits.max_chunk_count)));
  }
  const std::uint64_t first_after_head =
      f::kPreambleBytes + f::kChunkHeaderBytes + f::kHeadPayloadBytes;
  if (index_offset < first_after_head || index_offset >= trailer_offset ||
      index_offset % f::kAlignment != 0) {
    return err(StatusCode::kParseError, at + f::kChunkHeaderBytes,
               "TRLR chunk: index offset " + std::to_string(index_offset) +
                   " is not an aligned offset between the file header and the trailer (at " +
                   std::to_string(trailer_offset) + ")");
  }
  return {};
}

Status ContainerReader::Impl::read_index(std::optional<std::uint64_t> trailer_chunk_count) {
  const std::uint64_t at = index_offset;
  T3DV_ASSIGN_OR_RETURN(RawChunkHeader h, read_chunk_header(at, "frame index"));
  if (h.type != f::kChunkIndex) {
    return err(
        StatusCode::kParseError, at,
        "the trailer's index offset points at a " + f::type_name(h.type) + " chunk, expected INDX");
  }
  if (h.flags != 0 && !newer_minor()) {
    return chunk_err(StatusCode::kParseError, h.type, at, "unknown chunk flags");
  }
  const std::uint64_t payload_at = at + f::kChunkHeaderBytes;
  // The payload must end before the trailer: it is bounded by the file before it is allocated.
  if (h.payload_bytes < f::kIndexPrefixBytes ||
      !range_inside(payload_at, h.payload_bytes, trailer_offset)) {
    return chunk_err(StatusCode::kParseError, h.type, at,
                     "payload of " + std::to_string(h.payload_bytes) +
                         " bytes extends past the trailer at byte " +
                         std::to_string(trailer_offset));
  }
  std::uint8_t prefix[f::kIndexPrefixBytes];
  T3DV_RETURN_IF_ERROR(read(payload_at, sizeof prefix, prefix));
  const std::uint32_t cc = load_u32(prefix);
  const std::uint32_t fc = load_u32(prefix + 4);
  const std::uint32_t slots = load_u32(prefix + 8);
  const std::uint32_t reserved = load_u32(prefix + 12);
  if (trailer_chunk_count && cc != *trailer_chunk_count) {
    return err(StatusCode::kCorrupt, payload_at,
               "INDX chunk: chunk count " + std::to_string(cc) + " differs from the trailer's " +
                   std::to_string(*trailer_chunk_count));
  }
  if (!trailer_chunk_count && (cc < 3 || cc > limits.max_chunk_count)) {
    return err(cc < 3 ? StatusCode::kParseError : StatusCode::kLimitExceeded, payload_at,
               "INDX chunk: chunk count " + std::to_string(cc) +
                   (cc < 3 ? " (a file has at least HEAD, INDX and TRLR)"
                           : ", more than the limit of " + std::to_string(limits.max_chunk_count)));
  }
  if (fc != header.frame_count) {
    return err(StatusCode::kCorrupt, payload_at + 4,
               "INDX chunk: " + std::to_string(fc) + " frame entries, but HEAD says " +
                   std::to_string(header.frame_count) + " frames");
  }
  if (slots < f::kRecordSlots || slots > limits.max_record_slots) {
    return err(
        slots > limits.max_record_slots ? StatusCode::kLimitExceeded : StatusCode::kParseError,
        payload_at + 8,
        "INDX chunk: " + std::to_string(slots) + " record slots (expected " +
            std::to_string(f::kRecordSlots) + " to " + std::to_string(limits.max_record_slots) +
            ")");
  }
  if (reserved != 0 && !newer_minor()) {
    return err(StatusCode::kParseError, payload_at + 12, "INDX chunk: reserved field not zero");
  }
  // Expected size from the counts, overflow-checked (counts are already bounded by the limits).
  const auto frame_entry = add(f::kFrameEntryPrefixBytes, *mul(slots, f::kRecordRefBytes));
  const auto chunk_table = mul(cc, f::kChunkEntryBytes);
  const auto frame_table = frame_entry ? mul(fc, *frame_entry) : std::nullopt;
  const auto tables = chunk_table && frame_table ? add(*chunk_table, *frame_table) : std::nullopt;
  const auto expected = tables ? add(f::kIndexPrefixBytes, *tables) : std::nullopt;
  if (!expected || *expected != h.payload_bytes) {
    return chunk_err(StatusCode::kParseError, h.type, at,
                     "payload of " + std::to_string(h.payload_bytes) + " bytes, but " +
                         std::to_string(cc) + " chunks and " + std::to_string(fc) +
                         " frames need " +
                         (expected ? std::to_string(*expected) : "an overflowing count of"));
  }
  if (h.payload_bytes > limits.max_chunk_bytes) {
    return chunk_err(StatusCode::kLimitExceeded, h.type, at,
                     "payload of " + std::to_string(h.payload_bytes) +
                         " bytes, more than the limit of " +
                         std::to_string(limits.max_chunk_bytes));
  }
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> p, read_payload(h.type, at, h));
  record_slots = slots;

  // Chunk table.
  chunks.resize(cc);
  for (std::uint32_t i = 0; i < cc; ++i) {
    const std::uint8_t* e = p.data() + f::kIndexPrefixBytes + std::size_t(i) * f::kChunkEntryBytes;
    ChunkInfo& c = chunks[i];
    c.type = load_u32(e);
    c.flags = load_u32(e + 4);
    c.offset = load_u64(e + 8);
    c.payload_bytes = load_u64(e + 16);
  }
  T3DV_RETURN_IF_ERROR(check_chunk_table(trailer_chunk_count.has_value()));
  return check_frames(
      std::span<const std::uint8_t>(p).subspan(std::size_t(f::kIndexPrefixBytes + *chunk_table)));
}

Status ContainerReader::Impl::check_chunk_table(bool headers) {
  // In a stream the file's size is what the table says; the trailer confirms it on arrival.
  if (!headers) size = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t table_at = index_offset + f::kChunkHeaderBytes + f::kIndexPrefixBytes;
  std::uint64_t expected_offset = f::kPreambleBytes;  // chunks are contiguous from the preamble
  std::uint32_t dict_count = 0, skim_count = 0, index_count = 0;
  for (std::uint32_t i = 0; i < chunks.size(); ++i) {
    ChunkInfo& c = chunks[i];
    const std::uint64_t entry_at = table_at + std::uint64_t(i) * f::kChunkEntryBytes;
    const std::string entry = "INDX chunk: chunk table entry " + std::to_string(i) + " (" +
                              f::type_name(c.type) + " at byte " + std::to_string(c.offset) + ")";
    if (c.offset < expected_offset) {
      return err(StatusCode::kCorrupt, entry_at,
                 entry + " overlaps the previous chunk, which ends at byte " +
                     std::to_string(expected_offset));
    }
    if (c.offset > expected_offset) {
      return err(StatusCode::kCorrupt, entry_at,
                 entry + " leaves a gap after the previous chunk, which ends at byte " +
                     std::to_string(expected_offset));
    }
    if (!f::is_valid_type(c.type)) {
      return err(StatusCode::kParseError, entry_at, entry + ": invalid chunk type");
    }
    if (c.payload_bytes > limits.max_chunk_bytes) {
      return err(StatusCode::kLimitExceeded, entry_at,
                 entry + ": payload of " + std::to_string(c.payload_bytes) +
                     " bytes, more than the limit of " + std::to_string(limits.max_chunk_bytes));
    }
    // End of this chunk (header + payload + padding), overflow-checked and inside the file.
    const auto padded = add(c.payload_bytes, f::kChunkHeaderBytes + padding_after(c.payload_bytes));
    const auto end = padded ? add(c.offset, *padded) : std::nullopt;
    if (!end || *end > size) {
      return err(StatusCode::kParseError, entry_at,
                 entry + ": payload of " + std::to_string(c.payload_bytes) +
                     " bytes extends past the end of the file (" + std::to_string(size) +
                     " bytes)");
    }
    // Role and position rules.
    const bool last = i + 1 == chunks.size();
    if ((i == 0) != (c.type == f::kChunkHeader)) {
      return err(StatusCode::kParseError, entry_at,
                 entry + (i == 0 ? ": the first chunk must be HEAD" : ": a second HEAD chunk"));
    }
    if (last != (c.type == f::kChunkTrailer)) {
      return err(StatusCode::kParseError, entry_at,
                 entry + (last ? ": the last chunk must be TRLR" : ": TRLR before the last chunk"));
    }
    if (c.type == f::kChunkIndex) {
      ++index_count;
      if (c.offset != index_offset) {
        return err(StatusCode::kCorrupt, entry_at,
                   entry + ": the trailer's index offset is " + std::to_string(index_offset));
      }
      if ((header.flags & f::kFileFlagFaststart) && i != 1) {
        return err(StatusCode::kParseError, entry_at,
                   entry + ": the file is flagged faststart but INDX does not follow HEAD");
      }
    }
    if (c.type == f::kChunkDictionary && ++dict_count > 1) {
      return err(StatusCode::kParseError, entry_at, entry + ": a second dict chunk");
    }
    if (c.type == f::kChunkSkim && ++skim_count > 1) {
      return err(StatusCode::kParseError, entry_at, entry + ": a second skim chunk");
    }
    // A chunk with flags this reader does not know is a chunk of unknown type.
    const bool known_type = is_known_type(c.type, header.version_major);
    c.known = known_type && (c.flags & ~f::kKnownChunkFlags) == 0;
    if (!c.known && f::is_critical(c.type)) {
      return err(StatusCode::kUnsupported, c.offset,
                 "unknown critical chunk " + f::type_name(c.type) +
                     (known_type ? " (unknown flags)" : "") + " at byte " +
                     std::to_string(c.offset));
    }

    if (headers) T3DV_RETURN_IF_ERROR(check_listed_header(i));
    if (c.type == f::kChunkKeyframe && c.known) {
      skin_of_keyframe.push_back(coded_keyframes++);
      keyframe_chunks.push_back(i);
    }
    if (c.type == f::kChunkDerivedKeyframe && c.known) {
      skin_of_keyframe.push_back(f::kNone);
      keyframe_chunks.push_back(i);
    }
    if (c.type == f::kChunkTexture && c.known) texture_chunks.push_back(i);
    expected_offset = *end;
  }
  if (!headers) size = expected_offset;
  if (expected_offset != size) {
    return err(StatusCode::kCorrupt, expected_offset,
               "INDX chunk: the chunk table ends at byte " + std::to_string(expected_offset) +
                   ", not at the end of the file");
  }
  if (index_count != 1) {
    return err(StatusCode::kParseError, table_at,
               "INDX chunk: the chunk table lists " + std::to_string(index_count) +
                   " INDX chunks (expected 1)");
  }
  // A 2.0 file differs from 1.0 only by derived keyframes; one without is not a 2.0 file
  // (t3dv-format-2.md §1), and 1.0's rule for another major applies to it.
  if (header.version_major == f::kVersionMajorDerived &&
      keyframe_chunks.size() == coded_keyframes) {
    return err(StatusCode::kUnsupported, 8,
               "format version " + std::to_string(header.version_major) + "." +
                   std::to_string(header.version_minor) +
                   " is not supported without a KDRV chunk (a file without derived keyframes "
                   "is a 1.0 file)");
  }
  // The HEAD and TRLR entries were matched against the chunks read earlier by the loop above.
  return {};
}

Status ContainerReader::Impl::check_listed_header(std::uint32_t i) {
  const std::string entry = "INDX chunk: chunk table entry " + std::to_string(i) + " (" +
                            f::type_name(chunks[i].type) + " at byte " +
                            std::to_string(chunks[i].offset) + ")";
  ChunkInfo& c = chunks[i];
  const std::uint64_t pad_at = c.offset;  // the previous chunk's padding ends here
  const std::uint64_t pad = i == 0 ? 0 : padding_after(chunks[i - 1].payload_bytes);
  std::uint8_t b[f::kAlignment + f::kChunkHeaderBytes];
  T3DV_RETURN_IF_ERROR(read(pad_at - pad, pad + f::kChunkHeaderBytes, b));
  for (std::uint64_t k = 0; k < pad; ++k) {
    if (b[k] != 0) {
      return chunk_err(StatusCode::kCorrupt, chunks[i - 1].type, pad_at - pad + k,
                       "padding byte not zero");
    }
  }
  const RawChunkHeader h = decode_chunk_header(b + pad);
  if (!checksum_ok(h.header_xxh3, XXH3_64bits(b + pad, 24))) {
    return chunk_err(StatusCode::kCorrupt, c.type, c.offset, "chunk header checksum mismatch");
  }
  if (h.type != c.type || h.flags != c.flags || h.payload_bytes != c.payload_bytes) {
    return err(StatusCode::kCorrupt, c.offset,
               "chunk header (" + f::type_name(h.type) + ", " + std::to_string(h.payload_bytes) +
                   " bytes) does not match " + entry + " (" + std::to_string(c.payload_bytes) +
                   " bytes)");
  }
  c.payload_xxh3 = h.payload_xxh3;
  return {};
}

Status ContainerReader::Impl::check_frames(std::span<const std::uint8_t> table) {
  const std::uint32_t fc = header.frame_count;
  const std::uint64_t entry_bytes =
      f::kFrameEntryPrefixBytes + std::uint64_t(record_slots) * f::kRecordRefBytes;
  const std::uint64_t table_at = index_offset + f::kChunkHeaderBytes + f::kIndexPrefixBytes +
                                 chunks.size() * f::kChunkEntryBytes;
  frame_keyframe.resize(fc);
  frame_intra.resize(fc);
  frame_flags.resize(fc);
  refs.resize(std::size_t(fc) * record_slots);
  const std::uint32_t kf_count = std::uint32_t(keyframe_chunks.size());
  for (std::uint32_t i = 0; i < fc; ++i) {
    const std::uint8_t* e = table.data() + std::size_t(i) * entry_bytes;
    const std::uint64_t at = table_at + std::uint64_t(i) * entry_bytes;
    const std::string frame = "INDX chunk: frame " + std::to_string(i);
    const std::uint32_t kf = load_u32(e);
    const std::uint32_t intra = load_u32(e + 4);
    const std::uint32_t flags = load_u32(e + 8);
    const std::uint32_t reserved = load_u32(e + 12);
    if (kf >= kf_count) {
      return err(StatusCode::kCorrupt, at,
                 frame + ": keyframe reference " + std::to_string(kf) +
                     " out of range (the file has " + std::to_string(kf_count) + " keyframes)");
    }
    if (!newer_minor() && ((flags & ~f::kKnownFrameFlags) != 0 || reserved != 0)) {
      return err(StatusCode::kParseError, at + 8,
                 frame + ": unknown flags or reserved field not zero");
    }
    if (intra != f::kNone) {
      // The residual intra frame precedes (or is) this frame and is an intra frame itself.
      if (intra > i) {
        return err(StatusCode::kCorrupt, at + 4,
                   frame + ": residual intra frame " + std::to_string(intra) +
                       " is not this or an earlier frame");
      }
      if (intra < i && frame_intra[intra] != intra) {
        return err(StatusCode::kCorrupt, at + 4,
                   frame + ": residual intra frame " + std::to_string(intra) +
                       " is not an intra frame (it depends on " +
                       (frame_intra[intra] == f::kNone ? std::string("nothing")
                                                       : std::to_string(frame_intra[intra])) +
                       ")");
      }
    }
    frame_keyframe[i] = kf;
    frame_intra[i] = intra;
    frame_flags[i] = flags;
    for (std::uint32_t s = 0; s < record_slots; ++s) {
      const std::uint8_t* r = e + f::kFrameEntryPrefixBytes + std::size_t(s) * f::kRecordRefBytes;
      const std::uint64_t rat =
          at + f::kFrameEntryPrefixBytes + std::uint64_t(s) * f::kRecordRefBytes;
      RecordRef ref;
      ref.chunk = load_u32(r);
      ref.bytes = load_u32(r + 4);
      ref.offset = load_u64(r + 8);
      ref.xxh3 = load_u64(r + 16);
      const std::string slot = frame + " record slot " + std::to_string(s);
      if (!ref.present()) {
        if (ref.bytes != 0 || ref.offset != 0 || ref.xxh3 != 0) {
          return err(StatusCode::kParseError, rat, slot + ": an absent record has non-zero fields");
        }
      } else {
        if (ref.chunk >= chunks.size()) {
          return err(StatusCode::kCorrupt, rat,
                     slot + ": chunk reference " + std::to_string(ref.chunk) + " out of range (" +
                         std::to_string(chunks.size()) + " chunks)");
        }
        const ChunkInfo& c = chunks[ref.chunk];
        const std::uint32_t want = slot_type(s);
        const bool structural =
            c.type == f::kChunkHeader || c.type == f::kChunkIndex || c.type == f::kChunkTrailer;
        if ((want != 0 && c.type != want) || structural) {
          return err(StatusCode::kCorrupt, rat,
                     slot + ": references a " + f::type_name(c.type) + " chunk" +
                         (want ? ", expected " + f::type_name(want) : std::string()));
        }
        if (!range_inside(ref.offset, ref.bytes, c.payload_bytes)) {
          return err(StatusCode::kCorrupt, rat,
                     slot + ": record of " + std::to_string(ref.bytes) + " bytes at " +
                         std::to_string(ref.offset) + " lies outside its " + f::type_name(c.type) +
                         " chunk at byte " + std::to_string(c.offset) + " (payload " +
                         std::to_string(c.payload_bytes) + " bytes)");
        }
        if (s == f::kSlotResiduals && intra == f::kNone) {
          return err(StatusCode::kCorrupt, at + 4,
                     frame + ": has a residual record but no residual intra frame");
        }
      }
      refs[std::size_t(i) * record_slots + s] = ref;
    }
  }
  return {};
}

Status ContainerReader::Impl::open() {
  T3DV_RETURN_IF_ERROR(read_preamble());
  T3DV_RETURN_IF_ERROR(read_head());
  std::uint64_t chunk_count = 0;
  T3DV_RETURN_IF_ERROR(read_trailer(chunk_count));
  return read_index(chunk_count);
}

Status ContainerReader::Impl::chunk_ready(std::uint32_t i) const {
  if (arrival.empty() || arrival[i] == Arrival::kReady) return {};
  if (arrival[i] == Arrival::kDamaged) return damage[i];
  if (!stream_failure.ok()) return stream_failure;
  const ChunkInfo& c = chunks[i];
  return err(StatusCode::kNeedMoreInput, c.offset,
             f::type_name(c.type) + " chunk " + std::to_string(i) + " (bytes " +
                 std::to_string(c.offset) + " to " + std::to_string(chunk_end(i)) +
                 ") has not arrived: " + std::to_string(growing->size()) + " bytes so far");
}

// §6.4: a stream opens once the preamble, HEAD and (faststart) INDX have arrived; a file in the
// standard layout has its index at the end and opens at end_of_input().
Status ContainerReader::Impl::open_stream_index() {
  const std::uint64_t arrived = growing->size();
  size = arrived;
  const std::uint64_t head_at = f::kPreambleBytes;
  if (arrived < head_at + f::kChunkHeaderBytes) return {};
  T3DV_RETURN_IF_ERROR(read_preamble());
  size = arrived;
  T3DV_ASSIGN_OR_RETURN(RawChunkHeader hh, read_chunk_header(head_at, "file header"));
  if (hh.type == f::kChunkHeader && hh.payload_bytes <= f::kHeadPayloadMaxBytes &&
      arrived < head_at + f::kChunkHeaderBytes + hh.payload_bytes + padding_after(hh.payload_bytes))
    return {};
  T3DV_RETURN_IF_ERROR(read_head());
  header_read = true;
  if (!(header.flags & f::kFileFlagFaststart)) {
    standard_layout_stream = true;
    return {};
  }
  const std::uint64_t at =
      head_at + f::kChunkHeaderBytes + hh.payload_bytes + padding_after(hh.payload_bytes);
  if (arrived < at + f::kChunkHeaderBytes) return {};
  T3DV_ASSIGN_OR_RETURN(RawChunkHeader h, read_chunk_header(at, "frame index"));
  if (h.type != f::kChunkIndex) {
    return err(StatusCode::kParseError, at,
               "chunk 1 is " + f::type_name(h.type) +
                   ", but the file is flagged faststart (INDX must follow HEAD)");
  }
  if (h.payload_bytes > limits.max_chunk_bytes) {
    return chunk_err(StatusCode::kLimitExceeded, h.type, at,
                     "payload of " + std::to_string(h.payload_bytes) +
                         " bytes, more than the limit of " +
                         std::to_string(limits.max_chunk_bytes));
  }
  if (arrived < at + f::kChunkHeaderBytes + h.payload_bytes + padding_after(h.payload_bytes))
    return {};
  index_offset = at;
  trailer_offset = arrived;  // read_index bounds the payload by what has arrived
  T3DV_RETURN_IF_ERROR(read_index(std::nullopt));
  arrival.assign(chunks.size(), Arrival::kPending);
  damage.assign(chunks.size(), Status());
  opened = true;
  return {};
}

Status ContainerReader::Impl::verify_arrived_chunk(std::uint32_t i) {
  T3DV_RETURN_IF_ERROR(check_listed_header(i));
  const ChunkInfo& c = chunks[i];
  if (c.type == f::kChunkTrailer) return {};  // finish_stream checks the trailer whole
  std::uint64_t got = 0;
  T3DV_RETURN_IF_ERROR(hash_range(c.payload_offset(), c.payload_bytes, got));
  if (!checksum_ok(c.payload_xxh3, got)) {
    // A damaged payload fails the frames that need it, as at random access (§6.2).
    arrival[i] = Arrival::kDamaged;
    damage[i] = chunk_err(StatusCode::kCorrupt, c.type, c.offset,
                          "payload checksum mismatch (stored " + hex64(c.payload_xxh3) +
                              ", computed " + hex64(got) + ")");
    return {};
  }
  arrival[i] = Arrival::kReady;
  return {};
}

Status ContainerReader::Impl::finish_stream() {
  const std::uint64_t listed_index = index_offset;
  const auto listed_count = std::uint64_t(chunks.size());
  size = growing->size();
  std::uint64_t chunk_count = 0;
  T3DV_RETURN_IF_ERROR(read_trailer(chunk_count));
  if (chunk_count != listed_count) {
    return err(StatusCode::kCorrupt, trailer_offset + f::kChunkHeaderBytes + 8,
               "TRLR chunk: chunk count " + std::to_string(chunk_count) +
                   " differs from the index's " + std::to_string(listed_count));
  }
  if (index_offset != listed_index) {
    return err(StatusCode::kCorrupt, trailer_offset + f::kChunkHeaderBytes,
               "TRLR chunk: index offset " + std::to_string(index_offset) +
                   ", but INDX is at byte " + std::to_string(listed_index));
  }
  arrival.back() = Arrival::kReady;
  complete = true;
  return {};
}

Status ContainerReader::Impl::advance_stream() {
  if (!opened && !standard_layout_stream) T3DV_RETURN_IF_ERROR(open_stream_index());
  if (!opened) return {};
  const std::uint64_t arrived = growing->size();
  const std::uint64_t end = chunk_end(std::uint32_t(chunks.size() - 1));
  if (arrived > end) {
    return err(StatusCode::kParseError, end,
               std::to_string(arrived - end) +
                   " bytes after the end of the file (its index says it ends at byte " +
                   std::to_string(end) + ")");
  }
  while (next_arrival < chunks.size() && chunk_end(next_arrival) <= arrived) {
    T3DV_RETURN_IF_ERROR(verify_arrived_chunk(next_arrival));
    ++next_arrival;
  }
  if (next_arrival == chunks.size() && !complete) T3DV_RETURN_IF_ERROR(finish_stream());
  return {};
}

Status ContainerReader::Impl::hash_range(std::uint64_t offset, std::uint64_t bytes,
                                         std::uint64_t& out) const {
  const auto view = src->view(offset, bytes);
  if (bytes == 0 || !view.empty()) {
    out = XXH3_64bits(view.data(), view.size());
    return {};
  }
  XXH3_state_t* st = XXH3_createState();
  if (!st) return internal_error("XXH3_createState failed");
  XXH3_64bits_reset(st);
  std::vector<std::uint8_t> buf(std::size_t(std::min<std::uint64_t>(bytes, 1u << 20)));
  Status s;
  for (std::uint64_t done = 0; done < bytes && s.ok();) {
    const std::uint64_t n = std::min<std::uint64_t>(buf.size(), bytes - done);
    s = read(offset + done, n, buf.data());
    if (s.ok()) XXH3_64bits_update(st, buf.data(), std::size_t(n));
    done += n;
  }
  out = XXH3_64bits_digest(st);
  XXH3_freeState(st);
  return s;
}

// --- public API -----------------------------------------------------------------------------

ContainerReader::ContainerReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ContainerReader::ContainerReader(ContainerReader&&) noexcept = default;
ContainerReader& ContainerReader::operator=(ContainerReader&&) noexcept = default;
ContainerReader::~ContainerReader() = default;

Result<ContainerReader> ContainerReader::open(const std::string& path,
                                              const DecoderLimits& limits) {
  auto impl = std::make_unique<Impl>();
  impl->name = path;
  impl->limits = limits;
  T3DV_ASSIGN_OR_RETURN(impl->src, file_source(path));
  T3DV_RETURN_IF_ERROR(impl->open());
  return ContainerReader(std::move(impl));
}

Result<ContainerReader> ContainerReader::open(std::span<const std::uint8_t> bytes,
                                              const DecoderLimits& limits,
                                              const std::string& name) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  impl->limits = limits;
  impl->src = memory_source(bytes);
  T3DV_RETURN_IF_ERROR(impl->open());
  return ContainerReader(std::move(impl));
}

Result<ContainerReader> ContainerReader::open(std::unique_ptr<RandomAccessInput> input,
                                              const DecoderLimits& limits,
                                              const std::string& name) {
  if (!input) return invalid_argument(name + ": no input");
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  impl->limits = limits;
  impl->src = input_source(std::move(input), name);
  T3DV_RETURN_IF_ERROR(impl->open());
  return ContainerReader(std::move(impl));
}

ContainerReader ContainerReader::stream(const DecoderLimits& limits, const std::string& name) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  impl->limits = limits;
  auto src = std::make_unique<GrowingSource>(name);
  impl->growing = src.get();
  impl->src = std::move(src);
  impl->opened = false;
  impl->complete = false;
  return ContainerReader(std::move(impl));
}

Status ContainerReader::push(std::span<const std::uint8_t> bytes) {
  Impl& m = *impl_;
  if (!m.growing) return invalid_argument(m.name + ": push on a reader that is not a stream");
  if (!m.stream_failure.ok()) return m.stream_failure;
  m.growing->append(bytes);
  if (Status s = m.advance_stream(); !s.ok()) return m.fail_stream(s);
  return {};
}

Status ContainerReader::end_of_input() {
  Impl& m = *impl_;
  if (!m.growing || m.complete) return m.stream_failure;
  if (!m.stream_failure.ok()) return m.stream_failure;
  const std::uint64_t arrived = m.growing->size();
  if (!m.opened && m.header_read && !m.standard_layout_stream) {
    return m.fail_stream(m.err(StatusCode::kParseError, arrived,
                               "truncated: the stream ended after " + std::to_string(arrived) +
                                   " bytes, before the faststart file's index (INDX) arrived"));
  }
  if (!m.opened) {
    // The whole file is here: open it as a file (a standard layout's index is at its end).
    if (Status s = m.open(); !s.ok()) return m.fail_stream(s);
    m.arrival.clear();
    m.opened = m.complete = true;
    return {};
  }
  const std::uint64_t end = m.chunk_end(std::uint32_t(m.chunks.size() - 1));
  return m.fail_stream(m.err(StatusCode::kParseError, arrived,
                             "truncated: the stream ended after " + std::to_string(arrived) +
                                 " bytes, the index says the file has " + std::to_string(end)));
}

bool ContainerReader::opened() const {
  return impl_->opened;
}
bool ContainerReader::complete() const {
  return impl_->complete;
}
std::uint64_t ContainerReader::arrived_bytes() const {
  return impl_->growing ? impl_->growing->size() : impl_->size;
}
Status ContainerReader::chunk_ready(std::uint32_t chunk) const {
  return impl_->chunk_ready(chunk);
}

const FileHeader& ContainerReader::header() const {
  return impl_->header;
}
std::uint64_t ContainerReader::file_bytes() const {
  return impl_->size;
}
std::span<const ChunkInfo> ContainerReader::chunks() const {
  return impl_->chunks;
}
std::uint32_t ContainerReader::keyframe_count() const {
  return std::uint32_t(impl_->keyframe_chunks.size());
}
std::uint32_t ContainerReader::keyframe_chunk(KeyframeIndex k) const {
  if (!k.valid() || k.value() >= impl_->keyframe_chunks.size()) return f::kNone;
  return impl_->keyframe_chunks[k.value()];
}
std::uint32_t ContainerReader::skin_chunk(KeyframeIndex k) const {
  if (!k.valid() || k.value() >= impl_->skin_of_keyframe.size()) return f::kNone;
  const std::uint32_t j = impl_->skin_of_keyframe[k.value()];
  return j == f::kNone ? f::kNone : find_chunk(f::kChunkSkin, j);
}
std::uint32_t ContainerReader::texture_count() const {
  return std::uint32_t(impl_->texture_chunks.size());
}
std::uint32_t ContainerReader::record_slots() const {
  return impl_->record_slots;
}

std::uint32_t ContainerReader::find_chunk(std::uint32_t type, std::uint32_t n) const {
  for (std::uint32_t i = 0; i < impl_->chunks.size(); ++i) {
    if (impl_->chunks[i].type == type && n-- == 0) return i;
  }
  return f::kNone;
}

std::uint32_t ContainerReader::count_chunks(std::uint32_t type) const {
  return std::uint32_t(std::count_if(impl_->chunks.begin(), impl_->chunks.end(),
                                     [&](const ChunkInfo& c) { return c.type == type; }));
}

FrameEntry ContainerReader::frame(FrameIndex i) const {
  const Impl& m = *impl_;
  const std::uint32_t k = i.value();
  FrameEntry e;
  e.keyframe = KeyframeIndex(m.frame_keyframe[k]);
  e.residual_intra =
      m.frame_intra[k] == f::kNone ? FrameIndex::invalid() : FrameIndex(m.frame_intra[k]);
  e.flags = m.frame_flags[k];
  e.records =
      std::span<const RecordRef>(m.refs).subspan(std::size_t(k) * m.record_slots, m.record_slots);
  return e;
}

Result<std::vector<std::uint8_t>> ContainerReader::read_chunk(std::uint32_t chunk) const {
  const Impl& m = *impl_;
  if (chunk >= m.chunks.size()) {
    return invalid_argument(m.name + ": no chunk " + std::to_string(chunk) + " (the file has " +
                            std::to_string(m.chunks.size()) + ")");
  }
  T3DV_RETURN_IF_ERROR(m.chunk_ready(chunk));
  const ChunkInfo& c = m.chunks[chunk];
  RawChunkHeader h;
  h.type = c.type;
  h.payload_bytes = c.payload_bytes;
  h.payload_xxh3 = c.payload_xxh3;
  return m.read_payload(c.type, c.offset, h);
}

Result<std::vector<std::uint8_t>> ContainerReader::read_keyframe(KeyframeIndex k) const {
  if (!k.valid() || k.value() >= impl_->keyframe_chunks.size()) {
    return invalid_argument(impl_->name + ": no keyframe " + std::to_string(k.value()));
  }
  return read_chunk(impl_->keyframe_chunks[k.value()]);
}

Result<std::vector<std::uint8_t>> ContainerReader::read_texture(std::uint32_t t) const {
  if (t >= impl_->texture_chunks.size()) {
    return invalid_argument(impl_->name + ": no texture " + std::to_string(t));
  }
  return read_chunk(impl_->texture_chunks[t]);
}

Result<std::vector<std::uint8_t>> ContainerReader::read_record(FrameIndex i,
                                                               std::uint32_t slot) const {
  const Impl& m = *impl_;
  if (!i.valid() || i.value() >= m.header.frame_count || slot >= m.record_slots) {
    return invalid_argument(m.name + ": no record slot " + std::to_string(slot) + " of frame " +
                            std::to_string(i.value()));
  }
  const RecordRef& r = m.refs[std::size_t(i.value()) * m.record_slots + slot];
  if (!r.present()) return std::vector<std::uint8_t>{};
  T3DV_RETURN_IF_ERROR(m.chunk_ready(r.chunk));
  const ChunkInfo& c = m.chunks[r.chunk];
  const std::uint64_t at = c.payload_offset() + r.offset;
  std::vector<std::uint8_t> out(r.bytes);
  T3DV_RETURN_IF_ERROR(m.read(at, r.bytes, out.data()));
  const std::uint64_t got = XXH3_64bits(out.data(), out.size());
  if (!checksum_ok(r.xxh3, got)) {
    return m.chunk_err(StatusCode::kCorrupt, c.type, at,
                       "record of frame " + std::to_string(i.value()) + " slot " +
                           std::to_string(slot) + ": checksum mismatch");
  }
  return out;
}

Status ContainerReader::verify() const {
  const Impl& m = *impl_;
  if (!m.complete) {
    if (!m.stream_failure.ok()) return m.stream_failure;
    return m.err(StatusCode::kNeedMoreInput, m.growing->size(),
                 "the file has not fully arrived (verify needs every byte)");
  }
  // Payload checksums first (their errors name the damaged chunk), then the records of each
  // stream chunk from the same read: one read per chunk rather than one per record.
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> records(m.chunks.size());
  for (std::uint32_t i = 0; i < m.header.frame_count; ++i) {
    for (std::uint32_t s = 0; s < m.record_slots; ++s) {
      const RecordRef& r = m.refs[std::size_t(i) * m.record_slots + s];
      if (r.present()) records[r.chunk].emplace_back(i, s);
    }
  }
  for (std::uint32_t k = 0; k < m.chunks.size(); ++k) {
    const ChunkInfo& c = m.chunks[k];
    if (records[k].empty()) {
      std::uint64_t got = 0;
      T3DV_RETURN_IF_ERROR(m.hash_range(c.payload_offset(), c.payload_bytes, got));
      if (!checksum_ok(c.payload_xxh3, got)) {
        return m.chunk_err(StatusCode::kCorrupt, c.type, c.offset,
                           "payload checksum mismatch (stored " + hex64(c.payload_xxh3) +
                               ", computed " + hex64(got) + ")");
      }
      continue;
    }
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> payload, read_chunk(k));
    for (const auto& [i, s] : records[k]) {
      const RecordRef& r = m.refs[std::size_t(i) * m.record_slots + s];
      // Ranges were checked at open against the chunk's payload size.
      if (!checksum_ok(r.xxh3, XXH3_64bits(payload.data() + r.offset, r.bytes))) {
        return m.chunk_err(StatusCode::kCorrupt, c.type, c.payload_offset() + r.offset,
                           "record of frame " + std::to_string(i) + " slot " + std::to_string(s) +
                               ": checksum mismatch");
      }
    }
  }
  // Payload-level cross-references of the chunks this layer parses.
  for (const ChunkInfo& c : m.chunks) {
    if (!c.known) continue;
    if (c.type != f::kChunkTexture && c.type != f::kChunkKeyframe &&
        c.type != f::kChunkDictionary) {
      continue;
    }
    const std::uint32_t idx = std::uint32_t(&c - m.chunks.data());
    T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> p, read_chunk(idx));
    Status s;
    const f::Reserved rule = f::reserved_rule(m.header.version_minor);
    if (c.type == f::kChunkTexture) s = parse_texture_chunk(p, m.limits, rule).status();
    if (c.type == f::kChunkKeyframe)
      s = parse_keyframe_chunk(p, texture_count(), m.limits, rule).status();
    if (c.type == f::kChunkDictionary) s = parse_dictionary_summary(p).status();
    if (!s.ok())
      return {s.code(), at_byte(m.name, c.offset, f::type_name(c.type) + " chunk: " + s.message())};
  }
  std::uint64_t got = 0;
  T3DV_RETURN_IF_ERROR(m.hash_range(0, m.trailer_offset, got));
  if (!checksum_ok(m.file_xxh3, got)) {
    return m.err(StatusCode::kCorrupt, m.trailer_offset,
                 "TRLR chunk: file checksum mismatch (stored " + hex64(m.file_xxh3) +
                     ", computed " + hex64(got) + ")");
  }
  return {};
}

}  // namespace t3dv
