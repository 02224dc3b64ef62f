// The .t3dv decoder players link (target t3dv::decoder): opens and validates a file, seeks to
// any frame and reconstructs it bit-exactly as spec/t3dv-format.md and spec/reconstruction.md
// state — the frame's keyframe (Draco, cached), skinned by its node transforms (slerp for
// interpolated frames), plus the residual layer.
//
// Untrusted input: open() validates the container (ContainerReader::open); decoding a frame
// validates every chunk and record it touches before use (Draco's header is pre-parsed and its
// output checked against the keyframe table and the skin binding). A frame damaged in its own
// payload fails to decode with an error naming the frame and chunk; other frames still decode.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: one Decoder per thread (calls on one
// decoder must not overlap; it may move between threads between calls); different decoders are
// independent, even on one file.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

namespace internal {
struct DecoderAccess;  // the library's own access to a Decoder's container and a frame's owner
}  // namespace internal

struct DecoderOptions {
  DecoderLimits limits;  ///< defaults: the baseline profile
  /// Decoded keyframes (mesh + skin binding) kept for reuse, in bytes. The keyframe being
  /// decoded is always held, even when it alone exceeds the budget. Capped by
  /// limits.max_keyframe_cache_bytes.
  std::uint64_t cache_bytes = 64ull << 20;
  /// Keyframe prefetch on a worker thread (0, the default: none). After decoding frame i the
  /// decoder looks at frames i+1 .. i+prefetch_frames and decodes, in the background, the first
  /// keyframe among them that is not cached (and, in a push stream, has arrived), so that the
  /// frame that switches to it does not wait for its Draco decode. A prefetched keyframe is
  /// held second in the cache (the one in use first): the cache may exceed cache_bytes by that
  /// one keyframe. Builds without threads (WebAssembly without pthreads) ignore it; prefetch()
  /// works everywhere.
  std::uint32_t prefetch_frames = 0;
};

/// A submesh of a decoded frame: a triangle range with its material.
struct DecodedSubmesh {
  std::uint32_t first_triangle = 0;
  std::uint32_t triangle_count = 0;
  std::uint32_t texture = format::kNone;  ///< TEXR ordinal (Decoder::texture), or kNone
  Vec3f diffuse{1.0f, 1.0f, 1.0f};
};

/// A decoded frame in the canonical layout (spec/t3dv-format.md §7.1 "Decoded layout (canonical)",
/// reconstruction.md §5): the keyframe's vertices (Draco's decoded order, submeshes concatenated in
/// table order) with per-vertex UVs, its triangles and submeshes. Buffers are reused across calls:
/// decoding into the same object allocates nothing in steady state, and connectivity is only copied
/// when the keyframe changes.
struct DecodedFrame {
  FrameIndex frame;
  KeyframeIndex keyframe;
  bool interpolated = false;  ///< transforms interpolated between two stored frames
  bool residual = false;      ///< a residual layer was applied
  /// The residual layer subdivided the keyframe once (spec/reconstruction.md §4.1): the
  /// positions, normals, UVs, triangles and submesh ranges are those of the subdivided mesh
  /// (the keyframe's V vertices first, then one per edge; 4 triangles per keyframe triangle).
  bool subdivided = false;
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;  ///< weld normals of `positions` (spec/reconstruction.md §4)
  std::vector<Vec2f> uvs;      ///< empty when the keyframe has no texture coordinates
  std::vector<Triangle> triangles;
  std::vector<DecodedSubmesh> submeshes;

  /// As a Mesh (uv_triangles = triangles; one material per submesh named "material_<i>",
  /// texture file `texture_name(t)` when it has one). With `with_normals`, the decoded normals
  /// (when the frame was decoded with them) are copied too, indexed like the positions
  /// (normal_triangles = triangles); otherwise the Mesh has none.
  Mesh to_mesh(bool with_normals = false) const;
  /// The SHA-256 input of the canonical layout (spec/reconstruction.md §5): vertex count,
  /// triangle count, has_uvs and a reserved 0 (u32 LE each), positions (f32 LE), UVs (f32 LE,
  /// when present), triangles (u32 LE). Normals and submeshes are not part of it.
  std::vector<std::uint8_t> canonical_bytes() const;

 private:
  friend struct internal::DecoderAccess;
  // Identity of the connectivity currently held (set by the decoder: a frame of the same
  // keyframe decoded into this object again does not copy its triangles).
  const void* topology_owner_ = nullptr;
};

/// The file name decode writes texture t to: "texture_<t>.<png|jpg>".
std::string texture_name(std::uint32_t texture, std::uint32_t format);

/// An embedded texture: the image file's bytes as stored.
struct EmbeddedTexture {
  std::uint32_t format = format::kTextureFormatPng;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> bytes;
};

/// An opened .t3dv. Move-only; not thread-safe (use one Decoder per thread; its optional prefetch
/// worker is internal).
///
/// Performance note for players on glibc: a keyframe load runs Draco, which allocates ~10 MB of
/// tables per decode. With glibc's default dynamic thresholds that memory goes back to the
/// kernel after each keyframe and is page-faulted in again on the next one (measured: 16 ms
/// instead of 7 ms per keyframe). A player that streams keyframes should raise the thresholds,
/// e.g. `mallopt(M_MMAP_THRESHOLD, 64 << 20); mallopt(M_TRIM_THRESHOLD, 256 << 20);`, as the
/// `t3dv` tool does; the library does not change process-wide allocator settings itself.
class Decoder {
 public:
  /// Errors: those of ContainerReader::open; kUnsupported for a profile other than baseline;
  /// kCorrupt when the file has no keyframe or a SKIN count different from KFRM's.
  static Result<Decoder> open(const std::string& path, const DecoderOptions& options = {});
  /// Over bytes the caller keeps alive and unchanged while the decoder exists.
  static Result<Decoder> open(std::span<const std::uint8_t> bytes,
                              const DecoderOptions& options = {},
                              const std::string& name = "<memory>");
  /// Over a caller's random-access input (owned by the decoder from then on).
  static Result<Decoder> open(std::unique_ptr<RandomAccessInput> input,
                              const DecoderOptions& options = {},
                              const std::string& name = "<input>");
  /// A push stream (spec/t3dv-format.md §6.4; ContainerReader::stream): a decoder with no bytes
  /// yet, fed in file order with push(). Frames can be decoded as soon as ready() says so, which
  /// for a faststart file is long before its end. Until the index has arrived the file's
  /// properties read as those of an empty file (opened() is false).
  static Decoder open_stream(const DecoderOptions& options = {},
                             const std::string& name = "<stream>");
  /// Appends the next bytes of a push stream. Errors (sticky): those of ContainerReader::push,
  /// and those of open() once the index has arrived; kInvalidArgument when not a stream.
  Status push(std::span<const std::uint8_t> bytes);
  /// No more bytes will come (see ContainerReader::end_of_input).
  Status end_of_input();
  /// The index has arrived and passed open()'s checks (always true for open()).
  bool opened() const;
  /// Ok when frame i can be decoded now: every chunk its decode reads (its records, its
  /// interpolation anchors' and residual chain's records, its keyframe's KFRM and SKIN) has
  /// arrived and passed its checks. kNeedMoreInput otherwise, never a guess; the error of a
  /// damaged chunk or record it needs; kInvalidArgument (i out of range). Always ok on a
  /// complete file. decode() makes the same check first.
  Status ready(FrameIndex i);
  /// Decodes now, on the caller's thread, the keyframes that frames [first, first + count) use
  /// and that are not cached and have arrived, in timeline order, stopping when the cache is
  /// full. Returns how many were decoded. Errors: those of decoding a keyframe.
  Result<std::uint32_t> prefetch(FrameIndex first, std::uint32_t count);

  Decoder(Decoder&&) noexcept;
  Decoder& operator=(Decoder&&) noexcept;
  ~Decoder();

  /// The file's HEAD (spec/t3dv-format.md §4) and what it and the index say. On a push stream
  /// whose index has not arrived (opened() false) they read as an empty file's (0 frames).
  const FileHeader& header() const;
  std::uint32_t frame_count() const;
  double fps() const;  ///< fps_num / fps_den
  std::uint32_t keyframe_count() const;
  std::uint32_t texture_count() const;

  /// Texture t's bytes (checksum verified). Errors: kInvalidArgument (no such texture),
  /// kCorrupt, kParseError.
  Result<EmbeddedTexture> texture(std::uint32_t t) const;

  /// Decodes frame i into `out`. Reads only frame i's records, its keyframe (unless cached),
  /// the records of its interpolation anchors and its residual chain back to the intra frame.
  /// `normals`: also compute out.normals. Errors: kInvalidArgument (i out of range), and
  /// kCorrupt / kParseError / kLimitExceeded naming the frame and chunk when something it reads
  /// is damaged or inconsistent.
  Status decode(FrameIndex i, DecodedFrame& out, bool normals = true);

  struct Stats {
    std::uint64_t keyframe_loads = 0;     ///< keyframes decoded from their Draco bitstreams
    std::uint64_t keyframe_switches = 0;  ///< decodes whose keyframe differed from the last one
    std::uint64_t cache_bytes = 0;        ///< bytes held now
  };
  /// A snapshot (the prefetch worker updates the counters).
  Stats stats() const;

 private:
  friend struct internal::DecoderAccess;
  struct Impl;
  explicit Decoder(std::unique_ptr<Impl> impl);
  // The validating container reader of the file (the library's; see internal/decoder_access.h).
  const ContainerReader& container() const;
  static Decoder from_reader(ContainerReader r, const DecoderOptions& options);
  std::unique_ptr<Impl> impl_;
};

}  // namespace t3dv
