// The .t3dv container: a validating reader and an atomic, streaming writer for the chunk framing
// of spec/t3dv-format.md (signature, typed checksummed chunks, chunk table and frame index,
// trailer). The payloads the codec defines (keyframes, skin bindings, transforms, residuals) are
// opaque bytes here; this layer guarantees they are framed, in range and intact.
//
// Untrusted input: ContainerReader::open validates the preamble, HEAD, trailer, index, chunk
// table, every chunk header and padding, and every cross-reference in the index before it
// returns, with overflow-checked arithmetic and allocations bounded by DecoderLimits. Payload
// checksums are checked lazily, when a payload or record is read; verify() checks all of them.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). the file layer under Decoder, for tools that
// inspect or rewrite files. Threading: a ContainerReader's const members may be called from several
// threads (push streams: not while push() runs); a ContainerWriter belongs to one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "t3dv/format.h"
#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv {

/// Resource limits of a decoder. The defaults are the baseline profile (format.h), which every
/// conforming decoder supports; a file exceeding a limit is rejected with kLimitExceeded.
struct DecoderLimits {
  std::uint32_t max_frames = format::BaselineProfile::max_frames;
  std::uint32_t max_vertices_per_keyframe = format::BaselineProfile::max_vertices_per_keyframe;
  std::uint32_t max_bones = format::BaselineProfile::max_bones;
  std::uint64_t max_keyframe_cache_bytes = format::BaselineProfile::max_keyframe_cache_bytes;
  std::uint32_t max_texture_width = format::BaselineProfile::max_texture_width;
  std::uint32_t max_texture_height = format::BaselineProfile::max_texture_height;
  std::uint64_t max_chunk_bytes = format::BaselineProfile::max_chunk_bytes;
  std::uint32_t max_chunk_count = format::BaselineProfile::max_chunk_count;
  std::uint32_t max_record_slots = format::BaselineProfile::max_record_slots;
  std::uint32_t max_submeshes = format::BaselineProfile::max_submeshes;
};

/// Bytes a caller supplies at random offsets (an engine's virtual files, an Android asset, a
/// cache): what ContainerReader::open reads instead of a path or a memory span. read() is called
/// only from the thread using the reader, for ranges inside size(); a short or failed read
/// returns a non-ok Status (kIoError), which the reader passes on with the offset it wanted.
class RandomAccessInput {
 public:
  virtual ~RandomAccessInput() = default;
  virtual std::uint64_t size() const = 0;
  /// Copies [offset, offset + bytes) to out.
  virtual Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const = 0;
};

/// The decoded HEAD chunk and preamble.
struct FileHeader {
  std::uint16_t version_major = format::kVersionMajor;
  std::uint16_t version_minor = format::kVersionMinor;
  std::uint32_t flags = 0;  ///< format::kFileFlag*
  std::uint32_t profile = format::kProfileBaseline;
  std::uint32_t fps_num = 25;  ///< frames per second = fps_num / fps_den, both > 0
  std::uint32_t fps_den = 1;
  std::uint32_t frame_count = 0;
  double fps() const { return double(fps_num) / double(fps_den); }
};

/// One chunk of the file, from the chunk table (confirmed against the chunk's own header).
struct ChunkInfo {
  std::uint32_t type = 0;
  std::uint32_t flags = 0;
  std::uint64_t offset = 0;         ///< byte offset of the chunk header in the file
  std::uint64_t payload_bytes = 0;  ///< payload size, padding excluded
  std::uint64_t payload_xxh3 = 0;   ///< from the chunk header
  bool known = true;                ///< false: an ancillary chunk this reader skips
  /// Offset of the payload's first byte.
  std::uint64_t payload_offset() const { return offset + format::kChunkHeaderBytes; }
};

/// Where one record of a frame lies: a byte range of a stream chunk's payload.
struct RecordRef {
  std::uint32_t chunk = format::kNone;  ///< index into the chunk table; kNone: no record
  std::uint32_t bytes = 0;
  std::uint64_t offset = 0;  ///< within the chunk's payload
  std::uint64_t xxh3 = 0;    ///< XXH3-64 of the record's bytes
  bool present() const { return chunk != format::kNone; }
};

/// One frame's index entry. `records` has record_slots() entries (format::kSlot*).
struct FrameEntry {
  KeyframeIndex keyframe;     ///< always valid in an opened file (< keyframe_count())
  FrameIndex residual_intra;  ///< the residual intra frame it depends on, or invalid()
  std::uint32_t flags = 0;    ///< frame flags (codec; none in 1.0)
  std::span<const RecordRef> records;
};

/// An opened .t3dv file. Move-only; const member functions may be called from several threads.
class ContainerReader {
 public:
  /// Opens and validates a file (see the header comment). Errors: kNotFound, kIoError,
  /// kParseError (not a .t3dv, or malformed framing: the message names the chunk type, the byte
  /// offset and what is wrong), kCorrupt (checksum mismatch, broken cross-reference),
  /// kUnsupported (other major version, unknown critical chunk, unknown profile),
  /// kLimitExceeded.
  static Result<ContainerReader> open(const std::string& path, const DecoderLimits& limits = {});
  /// Same, over bytes in memory. The caller keeps `bytes` alive and unchanged while the reader
  /// (or a copy moved from it) exists. `name` is used in messages.
  static Result<ContainerReader> open(std::span<const std::uint8_t> bytes,
                                      const DecoderLimits& limits = {},
                                      const std::string& name = "<memory>");
  /// Same, over a caller's random-access input, which the reader owns from then on.
  static Result<ContainerReader> open(std::unique_ptr<RandomAccessInput> input,
                                      const DecoderLimits& limits = {},
                                      const std::string& name = "<input>");

  /// A push stream (spec/t3dv-format.md §6.4): a reader with no bytes yet, fed in file order by
  /// push(). It opens (opened() becomes true, and header(), chunks() and frame() can be used)
  /// once the preamble, HEAD and INDX have arrived, which for a faststart file is at its start
  /// and for a standard-layout file (index at the end) is at end_of_input(). Until then, and
  /// for any chunk whose bytes have not all arrived, reads fail with kNeedMoreInput: never with
  /// a guess. Each chunk is checked as it completes (its header against its index entry, the
  /// padding before it, its payload checksum); the trailer is checked when it arrives, and a
  /// damaged trailer fails the stream. The bytes are kept in memory while the reader exists.
  /// Threads: push() and end_of_input() must not run concurrently with other calls on the
  /// reader; the const members may be called from several threads between pushes.
  static ContainerReader stream(const DecoderLimits& limits = {},
                                const std::string& name = "<stream>");
  /// Appends the next bytes of the file and checks what they complete. Errors (sticky: every
  /// later push, end_of_input and read returns the same): those of open() for the parts
  /// checked so far, kParseError for bytes after the end of the file, kInvalidArgument when
  /// the reader is not a stream.
  Status push(std::span<const std::uint8_t> bytes);
  /// No more bytes will come: a standard-layout file opens now; a file that has not fully
  /// arrived fails (kParseError, "truncated", naming the bytes received and expected).
  Status end_of_input();
  /// The index has been read (always true for a reader made by open()).
  bool opened() const;
  /// The whole file has arrived and its trailer has been checked (true after open()).
  bool complete() const;
  /// Bytes received (the file size for a reader made by open()).
  std::uint64_t arrived_bytes() const;
  /// Ok when chunk `chunk` has fully arrived and passed its arrival checks (always, for a
  /// reader made by open()); kNeedMoreInput before; its checksum error when it is damaged.
  /// Precondition: opened() and chunk < chunks().size().
  Status chunk_ready(std::uint32_t chunk) const;

  ContainerReader(ContainerReader&&) noexcept;
  ContainerReader& operator=(ContainerReader&&) noexcept;
  ~ContainerReader();

  /// The HEAD fields (validated at open) and the file's size in bytes (on a push stream
  /// provisional until the trailer has arrived).
  const FileHeader& header() const;
  std::uint64_t file_bytes() const;
  /// Every chunk in file order (HEAD first, TRLR last).
  std::span<const ChunkInfo> chunks() const;
  /// Index into chunks() of the n-th chunk of `type`, or kNone.
  std::uint32_t find_chunk(std::uint32_t type, std::uint32_t n = 0) const;
  /// Number of chunks of `type`.
  std::uint32_t count_chunks(std::uint32_t type) const;
  /// Keyframe k is the k-th KFRM chunk (format 2.0: the k-th KFRM or KDRV chunk), texture t
  /// the t-th TEXR chunk.
  std::uint32_t keyframe_count() const;
  /// Index into chunks() of keyframe k's KFRM or KDRV chunk, or kNone when k is out of range.
  std::uint32_t keyframe_chunk(KeyframeIndex k) const;
  /// Index into chunks() of a coded keyframe's SKIN chunk (the j-th KFRM's is the j-th SKIN),
  /// or kNone: k out of range, a derived keyframe (KDRV), or no such SKIN.
  std::uint32_t skin_chunk(KeyframeIndex k) const;
  std::uint32_t texture_count() const;
  /// Record slots per INDX frame entry (format::kRecordSlots for format 1.0).
  std::uint32_t record_slots() const;

  /// Frame i's index entry. Precondition: i < header().frame_count.
  FrameEntry frame(FrameIndex i) const;

  /// Reads chunk `chunk`'s payload and checks its XXH3-64. Errors: kInvalidArgument (no such
  /// chunk), kIoError, kCorrupt ("checksum mismatch" naming type and offset).
  Result<std::vector<std::uint8_t>> read_chunk(std::uint32_t chunk) const;
  /// The payload of keyframe k's KFRM (or KDRV) chunk / texture t's TEXR chunk (checksum
  /// checked).
  Result<std::vector<std::uint8_t>> read_keyframe(KeyframeIndex k) const;
  Result<std::vector<std::uint8_t>> read_texture(std::uint32_t t) const;
  /// The bytes of frame i's record in `slot`, reading only that range; its XXH3-64 from the
  /// index is checked. An absent record gives an empty vector. Errors: kInvalidArgument (frame
  /// or slot out of range), kIoError, kCorrupt.
  Result<std::vector<std::uint8_t>> read_record(FrameIndex i, std::uint32_t slot) const;

  /// Full validation: the file checksum of the trailer, every chunk's payload checksum, every
  /// record checksum, and the payload-level cross-references of the chunks this layer parses
  /// (TEXR headers, KFRM submesh tables and texture references, dict prefix). Returns the first
  /// error, naming chunk type, offset and what is wrong.
  Status verify() const;

 private:
  struct Impl;
  explicit ContainerReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Options of a ContainerWriter.
struct WriterOptions {
  std::uint32_t fps_num = 25;
  std::uint32_t fps_den = 1;
  std::uint32_t frame_count = 0;  ///< the number of add_frame calls finish() expects
  std::uint32_t profile = format::kProfileBaseline;
  bool faststart = false;  ///< put INDX right after HEAD (the data is copied once at finish)
  /// A stream chunk is closed (and a new one begun) before it would exceed this many bytes.
  std::uint64_t stream_chunk_bytes = 4ull << 20;
  /// The limits the written file must respect (default: the baseline profile).
  DecoderLimits limits = {};
  /// format::kVersionMajor (1.0), or format::kVersionMajorDerived (2.0: the file may hold KDRV
  /// chunks, which a 1.0 file may not).
  std::uint16_t version_major = format::kVersionMajor;
};

/// Handle of a record appended to a stream; passed to add_frame.
struct RecordHandle {
  std::uint32_t id = format::kNone;
  bool valid() const { return id != format::kNone; }
};

/// Handle of an open stream of records (an XFRM or RESD stream, or an ancillary type).
struct StreamHandle {
  std::uint32_t id = format::kNone;
};

/// What add_frame records for one frame.
struct FrameRecordSpec {
  KeyframeIndex keyframe;
  FrameIndex residual_intra;  ///< invalid(): none
  std::uint32_t flags = 0;
  std::vector<RecordHandle> records;  ///< per slot (format::kSlot*); missing or invalid: none
};

/// Writes a .t3dv file: chunks are streamed to a temporary file in the target's directory,
/// which finish() renames to the final name. A writer destroyed without a successful finish()
/// (or after any failed call) removes its temporary files; nothing appears under the final
/// name. Not thread-safe.
class ContainerWriter {
 public:
  /// Creates the temporary file. Errors: kInvalidArgument (fps 0, frame_count over the limits,
  /// unknown profile), kNotFound (no such directory), kIoError.
  static Result<ContainerWriter> create(const std::string& path, const WriterOptions& options);

  ContainerWriter(ContainerWriter&&) noexcept;
  ContainerWriter& operator=(ContainerWriter&&) noexcept;
  ~ContainerWriter();

  /// Appends a whole chunk (KFRM, TEXR, SKIN, dict, skim, or any valid type other than HEAD,
  /// INDX, TRLR). Returns its ordinal among the chunks of its type (0 for the first KFRM, ...):
  /// keyframe k is the k-th KFRM added and texture t the t-th TEXR in every layout, while its
  /// index in the chunk table is fixed only at finish() in the faststart layout, which reorders
  /// chunks. Errors: kInvalidArgument (reserved or malformed type, payload over
  /// limits.max_chunk_bytes, too many chunks), kIoError.
  Result<std::uint32_t> add_chunk(std::uint32_t type, std::span<const std::uint8_t> payload);

  /// Opens a record stream of chunks of `type` (XFRM, RESD, ...). Several may be open at once;
  /// each buffers up to stream_chunk_bytes in memory (faststart: records go straight to the
  /// temporary data file and are grouped into per-segment chunks at finish()).
  Result<StreamHandle> begin_stream(std::uint32_t type);
  /// Appends one record (at most limits.max_chunk_bytes and < 4 GiB) to a stream.
  Result<RecordHandle> append_record(StreamHandle stream, std::span<const std::uint8_t> record);
  /// Writes the stream's buffered records as a chunk and closes the stream (finish() closes
  /// open streams too).
  Status end_stream(StreamHandle stream);

  /// Adds the next frame's index entry. References are checked at finish() (keyframes may be
  /// added after frames).
  Status add_frame(const FrameRecordSpec& frame);

  /// Flushes open streams, writes INDX and TRLR, syncs and renames to the final path. Errors:
  /// kInvalidArgument (frame count differs from options.frame_count, a keyframe reference
  /// >= the number of KFRM chunks, a residual intra frame out of range), kIoError.
  Status finish();

 private:
  struct Impl;
  explicit ContainerWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The segments of the faststart layout (spec/t3dv-format.md §11, informative): frames
/// [s·S, (s+1)·S) form segment s, and each record stream is written as per-segment chunks placed
/// with the keyframes and textures first needed in that segment.
struct FaststartSegmentRequest {
  std::uint32_t frame_count = 0;
  std::uint32_t fps_num = 25;
  std::uint32_t fps_den = 1;
  std::uint32_t streams = 0;  ///< record streams (begin_stream calls)
  std::uint32_t other_chunks =
      0;  ///< every chunk that is not a stream chunk, HEAD/INDX/TRLR included
  DecoderLimits limits = {};
};
/// S: about one second of frames (ceil(fps)), grown so that other_chunks plus, per stream, two
/// chunks per segment and one for unreferenced records fit in limits.max_chunk_count (for any
/// frame_count up to limits.max_frames with the baseline profile's chunk limit). When not even one
/// segment fits that bound, S covers all frames (one segment per stream, as the standard layout);
/// the writer then fails if the chunks it actually needs exceed the limit. Pure. Errors:
/// kInvalidArgument (fps 0).
Result<std::uint32_t> faststart_segment_frames(const FaststartSegmentRequest& request);
/// The chunk-count bound faststart_segment_frames keeps: other_chunks + streams·(2·segments + 1).
std::uint64_t faststart_chunk_bound(const FaststartSegmentRequest& request,
                                    std::uint32_t segment_frames);

// --- payload parsers of the chunks this layer defines -----------------------------------------

/// A parsed TEXR payload. `image` views into the payload passed to parse_texture_chunk.
struct TextureChunk {
  std::uint32_t format = format::kTextureFormatPng;  ///< format::kTextureFormat*
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::span<const std::uint8_t> image;  ///< the PNG / JPEG file bytes
};
/// Checks format (known tag and matching image signature), dimensions (non-zero, within
/// limits), reserved zero (unless `reserved` is kIgnore: a newer-minor file). Errors:
/// kParseError, kUnsupported (unknown format), kLimitExceeded.
Result<TextureChunk> parse_texture_chunk(std::span<const std::uint8_t> payload,
                                         const DecoderLimits& limits = {},
                                         format::Reserved reserved = format::Reserved::kReject);
/// Lays out a TEXR payload. Precondition: the fields are what parse_texture_chunk accepts.
std::vector<std::uint8_t> encode_texture_chunk(const TextureChunk& texture);

/// One submesh of a KFRM payload (spec §7.1): its own Draco bitstream and material.
struct SubmeshEntry {
  std::uint32_t texture = format::kNone;  ///< TEXR ordinal or kNone
  std::uint32_t vertex_count = 0;         ///< after decoding (Draco may split seams)
  std::uint32_t triangle_count = 0;
  float diffuse[3] = {1.0f, 1.0f, 1.0f};
  std::span<const std::uint8_t> draco;  ///< views into the payload
};
struct KeyframeChunk {
  std::uint32_t vertex_count = 0;  ///< sum over submeshes
  std::uint32_t triangle_count = 0;
  std::vector<SubmeshEntry> submeshes;
};
/// Checks the layout (spec §7.1): counts within limits and summing to the totals, texture
/// references < texture_count, Draco byte ranges inside the payload, after the table and not
/// overlapping, reserved fields zero (unless `reserved` is kIgnore). Errors: kParseError, kCorrupt
/// (bad reference), kLimitExceeded.
Result<KeyframeChunk> parse_keyframe_chunk(std::span<const std::uint8_t> payload,
                                           std::uint32_t texture_count,
                                           const DecoderLimits& limits = {},
                                           format::Reserved reserved = format::Reserved::kReject);
/// Lays out a KFRM payload (the Draco bitstreams are placed in order after the table).
std::vector<std::uint8_t> encode_keyframe_chunk(const KeyframeChunk& keyframe);

/// The prefix of a dict payload: what `info` reports without the dictionary code.
struct DictionarySummary {
  std::uint32_t class_count = 0;
};
/// Errors: kParseError (shorter than the 8-byte prefix, reserved field not zero).
Result<DictionarySummary> parse_dictionary_summary(std::span<const std::uint8_t> payload);

/// XXH3-64 (libxxhash) of bytes, the checksum of every chunk, record and the file.
std::uint64_t xxh3_64(std::span<const std::uint8_t> bytes);

}  // namespace t3dv
