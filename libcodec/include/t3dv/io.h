// Reading and writing meshes (OBJ + MTL, PLY), texture images (through OpenImageIO) and
// capture directories. Every reader is strict: malformed input is an error naming the file and
// the line (text) or byte offset (binary), never a silently empty or partial mesh.
//
// Public API (installed with t3dv::codec; stable within a major version, docs/architecture.md
// "Public API and internals"). Threading: the free functions may run concurrently on different
// files (the encoder reads frames in parallel); StagedDirectory has one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv {

/// Limits that bound what a reader allocates from untrusted counts.
struct MeshReadLimits {
  std::uint64_t max_vertices = 50'000'000;
  std::uint64_t max_triangles = 100'000'000;
};

/// Reads an OBJ (with its MTL libraries: `usemtl` ranges become submeshes, `map_Kd` the
/// material texture) or PLY file, chosen by extension (.obj / .ply, case-insensitive).
/// Polygons are triangulated as fans. The result passes validate_mesh.
/// OBJ: positions, UVs and normals are the v / vt / vn arrays exactly as in the file and the
/// corner tables index them as the file does; one submesh per run of consecutive faces with the
/// same `usemtl` (faces are not reordered; faces before the first usemtl form a submesh
/// without material; no usemtl at all means no submeshes); materials are every material of
/// the `mtllib` files in definition order. A missing MTL or map_Kd texture is kNotFound.
/// PLY: vertex x y z [nx ny nz] [s t | u v | texture_u texture_v], face vertex_indices (or
/// vertex_index) [texcoord: 2 floats per corner, which then give one UV per corner]; a
/// `comment TextureFile` becomes one material covering all triangles.
/// Errors: kNotFound (missing file), kParseError with "path:line:" or "path: byte N:",
/// kCorrupt (out-of-range indices, non-finite coordinates), kLimitExceeded, and a file with no
/// faces is a kParseError.
Result<Mesh> read_mesh(const std::string& path, const MeshReadLimits& limits = {});
Result<Mesh> read_obj(const std::string& path, const MeshReadLimits& limits = {});
Result<Mesh> read_ply(const std::string& path, const MeshReadLimits& limits = {});

/// Writes an OBJ. When the mesh has materials, also writes `mtl_path` (default: the OBJ's
/// path with extension .mtl) and references it with `mtllib`, by file name when it lies in the
/// OBJ's directory. Texture paths are written as stored in Material::texture.
/// Writes to a temporary file and renames, so a failure leaves no partial file.
/// read_obj(write_obj(m)) == m exactly, except that consecutive submeshes with the same
/// material merge and a material-less submesh after a material one joins the material before.
/// Errors: kCorrupt (mesh fails validate_mesh), kInvalidArgument (empty or duplicate material
/// names, names with surrounding blanks or control bytes), kIoError.
Status write_obj(const Mesh& mesh, const std::string& path, const std::string& mtl_path = "");

/// Writes only an MTL file with the given materials.
Status write_mtl(const std::vector<Material>& materials, const std::string& path);

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

/// Writes a PLY: vertex x y z (float) [nx ny nz], face vertex_indices (uchar count, uint
/// indices) and, with UVs, a per-face `texcoord` list of 6 floats (u0 v0 u1 v1 u2 v2); the
/// texture of the first textured material is named in a `comment TextureFile` line.
/// UVs indexed exactly like the positions are written as vertex properties `s t` instead
/// (reading back gives the same tables); normals are written only when indexed like the
/// positions (PLY has no separate normal indexing) and are dropped otherwise. Submeshes are
/// not representable. Values read back bit-exactly in all three encodings (ascii uses
/// shortest round-trip formatting).
/// Atomic like write_obj.
Status write_ply(const Mesh& mesh, const std::string& path,
                 PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

/// Writes by extension (.obj or .ply binary little-endian).
Status write_mesh(const Mesh& mesh, const std::string& path);

/// An 8-bit image, rows top to bottom, channels interleaved.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> pixels;
};

/// Limits on images read from untrusted files.
struct ImageReadLimits {
  int max_dimension = 16384;
};

/// Header facts of an image file, read without decoding pixels.
struct ImageInfo {
  int width = 0;
  int height = 0;
  int channels = 0;
};
/// Errors: kNotFound, kParseError (not an image OpenImageIO can open).
Result<ImageInfo> read_image_info(const std::string& path);

/// Reads a PNG / JPEG (anything OpenImageIO reads), converted to 8 bits per channel; at most
/// the first 4 channels are kept. Errors: kNotFound, kParseError (unreadable or truncated),
/// kLimitExceeded (checked from the header, before pixels are decoded).
Result<Image> read_image(const std::string& path, const ImageReadLimits& limits = {});
/// Decodes an image held in memory (e.g. embedded texture bytes): PNG, JPEG, TIFF or BMP,
/// recognised by its signature.
Result<Image> decode_image(const std::vector<std::uint8_t>& bytes,
                           const ImageReadLimits& limits = {});
/// Decodes an image file completely (the header, then every row) so that it can be trusted as a
/// texture: a truncated PNG or a file of random bytes fails here, not later in a player.
/// Returns the header facts. Errors: kNotFound, kParseError naming the file, kLimitExceeded.
Result<ImageInfo> check_texture_file(const std::string& path, const ImageReadLimits& limits = {});
/// Writes by extension (.png, .jpg). Atomic.
Status write_image(const Image& image, const std::string& path);
/// Encodes to PNG or JPEG bytes (`format` "png" or "jpg"/"jpeg"; JPEG quality 95, alpha dropped).
/// Errors: kInvalidArgument (unknown format, pixel count not width*height*channels,
/// channels outside 1..4).
Result<std::vector<std::uint8_t>> encode_image(const Image& image, const std::string& format);

/// The frame rates a capture may have, in frames per second: one rule for options, labels.json
/// and list files. The lower bound is the finest rate the container's fps_num/fps_den holds.
inline constexpr double kMinFps = 0.001;
inline constexpr double kMaxFps = 1000.0;
/// Errors: kInvalidArgument "fps X outside [0.001, 1000]" (NaN and infinities included).
Status validate_fps(double fps);

/// The frames of a capture, in order.
struct Capture {
  std::string source;                    ///< the directory or list file given
  std::vector<std::string> frame_paths;  ///< absolute or as given, sorted by frame number
  double fps = 25.0;
  std::string labels_path;  ///< `labels.json` beside the frames, empty if none
};

/// Opens a capture: a directory of `frame_<digits>.obj|ply` (any zero padding, sorted
/// numerically; other files ignored), or a text file listing one frame path per line (relative
/// paths are relative to the list's directory; blank lines and `#` comments skipped). A single
/// mesh file is a one-frame capture. fps: `fps` if given, else labels.json's "fps", else 25.
/// Errors: kNotFound, kParseError (bad list or labels.json), kInvalidArgument (no frames,
/// fps outside [kMinFps, kMaxFps], mixed numbering such as duplicate frame numbers, a gap in the
/// numbering of a directory: frame 3 missing between 2 and 4).
Result<Capture> open_capture(const std::string& path, std::optional<double> fps = std::nullopt);

/// A material texture path resolved against the mesh file it came from (Material::texture
/// paths are relative to the mesh file's directory).
std::string resolve_texture_path(const std::string& mesh_path, const std::string& texture);

/// Reads the whole file into memory, refusing files larger than `max_bytes`.
Result<std::vector<std::uint8_t>> read_file_bytes(const std::string& path,
                                                  std::uint64_t max_bytes = 1ull << 32);
/// Writes bytes to `path` through a temporary file in the same directory and a rename.
/// Temporary files are named ".<name>.<tag>.<pid>.<n>.t3dv-tmp" and locked while written; each
/// write first removes the stale ones of its target (writer gone, lock free), never a live one.
Status write_file_atomic(const std::string& path, const void* data, std::size_t size);

/// Checks that a file can be created in directory `dir` now, by making and removing a
/// temporary file there. Errors: kNotFound (no such directory), kIoError (not writable).
Status check_directory_writable(const std::string& dir);

/// Makes SIGINT, SIGTERM and SIGHUP remove the temporary files and directories of writes in
/// progress (write_file_atomic, ContainerWriter, StagedDirectory) before the process ends by
/// that signal. For programs: call once at the start of main(); idempotent.
void remove_temporaries_on_signals();

/// The files a command writes into one directory, which appear there together or not at all.
/// A directory that does not exist yet is built as a temporary directory beside it (missing
/// parents are created) and renamed into place by commit(); in an existing directory the files
/// are staged in a temporary directory inside it and moved in by commit(), so the files that
/// were there before stay as they were until then. Destroying an uncommitted StagedDirectory
/// removes everything it created, the parents included. Not thread-safe: one owner.
class StagedDirectory {
 public:
  /// Errors: kInvalidArgument (`dir` exists and is not a directory), kIoError (cannot create or
  /// write there).
  static Result<StagedDirectory> begin(const std::string& dir);
  StagedDirectory(StagedDirectory&&) noexcept;
  StagedDirectory& operator=(StagedDirectory&&) noexcept;
  ~StagedDirectory();

  /// Where to write the file `name` (a plain file name, no directory part) before commit().
  std::string path_for(const std::string& name);
  /// The paths the files given to path_for() have once committed.
  std::vector<std::string> final_paths() const;
  /// Moves the files that were written into place. Errors: kIoError (then nothing created
  /// remains).
  Status commit();

 private:
  struct Impl;
  explicit StagedDirectory(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace t3dv

namespace t3dv {

/// The labels of a capture's labels.json ({"fps": F, "frames": [{"label": ...}, ...]}, see
/// docs/architecture.md "Captures and labels.json"): one label per frame in frame order (other
/// keys ignored) and the fps when present.
struct CaptureLabels {
  std::vector<std::string> labels;
  std::optional<double> fps;
};
/// Errors: kNotFound, kParseError naming the file and the offending frame entry.
Result<CaptureLabels> read_capture_labels(const std::string& path);

}  // namespace t3dv
