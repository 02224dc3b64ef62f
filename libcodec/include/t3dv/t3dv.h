/* t3dv.h: the C interface of the .t3dv decoder (C99; the one header a player needs).
 *
 * A .t3dv file holds a 3D video as keyframe meshes (Draco), per-frame node transforms and
 * residuals (spec/t3dv-format.md); decoding a frame reconstructs its mesh bit-exactly
 * (spec/reconstruction.md). This interface wraps the library's C++ decoder (t3dv/decoder.h): it
 * adds no decoding rules of its own, so its output is the C++ decoder's, byte for byte.
 *
 * Usage:
 *   t3dv_decoder* dec;
 *   if (t3dv_decoder_create(NULL, &dec) != T3DV_OK) ...;            (NULL: default settings)
 *   if (t3dv_decoder_open_file(dec, "clip.t3dv") != T3DV_OK)
 *     fprintf(stderr, "%s\n", t3dv_decoder_error(dec));
 *   t3dv_frame_info fi = {sizeof fi};
 *   t3dv_decode_frame(dec, 0, T3DV_DECODE_NORMALS, &fi);
 *   t3dv_copy_attribute(dec, T3DV_ATTRIBUTE_POSITIONS, buf, bytes, 0);  (or t3dv_get_frame_view)
 *   t3dv_decoder_destroy(dec);
 *
 * Conventions (every function):
 * - Errors are values: a t3dv_status, T3DV_OK (0) on success. On failure the handle keeps a
 *   message (t3dv_decoder_error) naming the file and, where they apply, the frame, the chunk and
 *   the byte offset ("corrupt: clip.t3dv: frame 12 (XFRM): byte 40: ..."). No C++ exception
 *   crosses this interface; running out of memory is T3DV_ERROR_OUT_OF_MEMORY.
 * - Input files are untrusted: every byte is validated before use, allocations are bounded by
 *   the profile limits (t3dv_limits), and a damaged frame fails alone (other frames still decode).
 * - Extensible structs start with `struct_size`: the caller sets it to sizeof(the struct) as
 *   its header declares it (t3dv_default_settings does so for t3dv_settings), so a newer library
 *   fills or reads only the fields the caller knows. `reserved` members must be zero.
 * - Pointers returned in views stay valid as documented per function, never beyond
 *   t3dv_decoder_close or t3dv_decoder_destroy.
 *
 * Threads: a handle is used by one thread at a time (one handle per thread; calls on one handle
 * must not overlap, though a handle may move between threads). Different handles are
 * independent and may decode concurrently, even over the same file. The functions without a
 * handle argument (versions, t3dv_status_name, t3dv_default_settings) are thread-safe.
 */
#ifndef T3DV_T3DV_H_
#define T3DV_T3DV_H_

#include <stddef.h>
#include <stdint.h>

#include "t3dv/version.h"

/* T3DV_API marks the exported functions. A shared build defines T3DV_SHARED for its users (the
 * CMake package and pkg-config do), which on Windows selects dllimport. */
#if defined(_WIN32) && defined(T3DV_SHARED)
#if defined(T3DV_BUILDING_LIBRARY)
#define T3DV_API __declspec(dllexport)
#else
#define T3DV_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define T3DV_API __attribute__((visibility("default")))
#else
#define T3DV_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- status ----------------------------------------------------------------------------- */

/* The kinds of failure (the C++ library's StatusCode values, plus two of this interface). */
typedef enum t3dv_status {
  T3DV_OK = 0,
  T3DV_ERROR_INVALID_ARGUMENT = 1, /* a caller-supplied value is out of range, or misuse */
  T3DV_ERROR_NOT_FOUND = 2,        /* a file or item does not exist (e.g. no dictionary) */
  T3DV_ERROR_IO = 3,               /* the operating system or the reader callback failed */
  T3DV_ERROR_PARSE = 4,            /* the bytes do not follow the format */
  T3DV_ERROR_CORRUPT = 5,          /* the bytes follow the format but are damaged/inconsistent */
  T3DV_ERROR_UNSUPPORTED = 6,      /* valid input using something this decoder does not read */
  T3DV_ERROR_LIMIT_EXCEEDED = 7,   /* input exceeds a limit of t3dv_limits */
  T3DV_ERROR_INTERNAL = 8,         /* a bug in t3dv */
  T3DV_ERROR_OUT_OF_MEMORY = 9,    /* an allocation failed */
  /* A push stream (t3dv_decoder_open_stream) has not yet received the bytes a request needs:
   * not an error and never a guess; the same call succeeds once they have arrived. Returned
   * only for push streams. */
  T3DV_NEED_MORE_INPUT = 10,
  /* Not a status: keeps the type 32 bits wide, and every value a C caller passes (0 .. 2^31-1)
   * valid (so in each enum below). */
  T3DV_STATUS_FORCE_32BIT = 0x7FFFFFFF
} t3dv_status;

/* A static English name of `status` ("corrupt", ...); "unknown status" for other values. */
T3DV_API const char* t3dv_status_name(t3dv_status status);

/* ---- versions --------------------------------------------------------------------------- */

/* The SDK version of the library linked, T3DV_VERSION_NUMBER(major, minor, patch) (compare with
 * T3DV_VERSION, the version of the header compiled against), and as text ("0.1.0"). */
T3DV_API uint32_t t3dv_version(void);
T3DV_API const char* t3dv_version_string(void);
/* The newest .t3dv format version this decoder implements, 2.0 (spec/t3dv-format-2.md, derived
 * keyframes): it reads files of every major version from 1 to that one, of any minor version
 * (newer minors under the rules of spec/t3dv-format.md §1). Either pointer may be NULL. */
T3DV_API void t3dv_format_version(uint32_t* major, uint32_t* minor);

/* ---- settings ----------------------------------------------------------------------------- */

/* Resource limits (untrusted input). The defaults are the baseline profile
 * (spec/t3dv-format.md), which every conforming file respects; a file over a limit fails with
 * T3DV_ERROR_LIMIT_EXCEEDED. Values above the baseline profile's are allowed. */
typedef struct t3dv_limits {
  uint32_t max_frames;
  uint32_t max_vertices_per_keyframe;
  uint32_t max_bones;
  uint32_t max_texture_width;
  uint32_t max_texture_height;
  uint32_t max_chunk_count;
  uint32_t max_record_slots;
  uint32_t max_submeshes;
  uint64_t max_keyframe_cache_bytes;
  uint64_t max_chunk_bytes;
} t3dv_limits;

/* An allocator for the memory this interface owns: the handle and T3DV_MEMORY_COPY copies of
 * the input. (The decoder core's working memory, such as the decoded keyframes, textures and
 * tables, comes from the C++ runtime's operator new.) `alloc` returns memory aligned
 * for any type, or NULL on failure; `free` accepts what `alloc` returned. Both NULL: malloc/free.
 */
typedef struct t3dv_allocator {
  void* (*alloc)(void* opaque, size_t bytes);
  void (*free)(void* opaque, void* pointer);
  void* opaque;
} t3dv_allocator;

typedef enum t3dv_log_level {
  T3DV_LOG_ERROR = 0, /* the message of every failing call */
  T3DV_LOG_INFO = 1,  /* a file opened: its frames, keyframes, version */
  T3DV_LOG_DEBUG = 2, /* a keyframe decoded from its Draco bitstream */
  T3DV_LOG_FORCE_32BIT = 0x7FFFFFFF
} t3dv_log_level;

/* Called on the thread making the call, with a NUL-terminated message valid during the call. */
typedef void (*t3dv_log_fn)(void* opaque, t3dv_log_level level, const char* message);

typedef struct t3dv_settings {
  uint32_t struct_size; /* sizeof(t3dv_settings) */
  uint32_t flags;       /* reserved, 0 */
  t3dv_limits limits;   /* default: the baseline profile */
  /* Decoded keyframes (mesh and skin binding) kept for reuse, in bytes (default 64 MiB); capped
   * by limits.max_keyframe_cache_bytes. The keyframe in use is always held. */
  uint64_t keyframe_cache_bytes;
  t3dv_allocator allocator; /* default: all NULL (malloc/free) */
  t3dv_log_fn log;          /* default: NULL (no logging) */
  void* log_opaque;
  t3dv_log_level log_level; /* messages up to this level are passed to `log` (default ERROR) */
  /* Keyframe prefetch on a worker thread owned by the handle (default 0: off). After decoding
   * frame i, the handle decodes in the background the first keyframe used by frames i+1 ..
   * i+prefetch_frames that is not cached (and has arrived), so that the frame switching to it
   * does not wait for its Draco decode; the cache may then exceed keyframe_cache_bytes by that
   * one keyframe. Ignored where threads are unavailable (WebAssembly without pthreads); see
   * t3dv_prefetch for an explicit call. (Was reserved, 0, before push streams.) */
  uint32_t prefetch_frames;
  uint32_t reserved[14]; /* 0: room for later settings */
} t3dv_settings;

/* Fills *settings with the defaults (struct_size included). */
T3DV_API void t3dv_default_settings(t3dv_settings* settings);

/* ---- the decoder handle ------------------------------------------------------------------- */

typedef struct t3dv_decoder t3dv_decoder;

/* Creates a handle with no input. `settings` NULL means the defaults; otherwise it must come
 * from t3dv_default_settings (then edited). On success *out is the handle, else NULL.
 * Errors: INVALID_ARGUMENT (out NULL, struct_size smaller than this library's first version of
 * t3dv_settings, non-zero flags or reserved fields, a zero limit; the message goes to the log
 * callback, as there is no handle to hold it), OUT_OF_MEMORY. */
T3DV_API t3dv_status t3dv_decoder_create(const t3dv_settings* settings, t3dv_decoder** out);
/* Closes the input and frees the handle. NULL is allowed. */
T3DV_API void t3dv_decoder_destroy(t3dv_decoder* decoder);

/* The message of the last failed call on this handle ("" when none), prefixed by the status
 * name. Valid until the next call on the handle. */
T3DV_API const char* t3dv_decoder_error(const t3dv_decoder* decoder);

/* ---- input ---------------------------------------------------------------------------------
 * Each open function validates the container (the trailer, the chunk table, the index: the
 * checks of spec/t3dv-format.md §6.2) and replaces any input the handle had. On failure the
 * handle has no input. A push stream (t3dv_decoder_open_stream, below) is the fourth way in.
 * Errors of all three: NOT_FOUND (path), IO, PARSE, CORRUPT, UNSUPPORTED (another major
 * version, an unknown critical chunk, a profile other than baseline), LIMIT_EXCEEDED,
 * OUT_OF_MEMORY, INVALID_ARGUMENT (NULL arguments). */

/* A file by path (UTF-8 on every platform where the C++ runtime takes narrow paths as such). */
T3DV_API t3dv_status t3dv_decoder_open_file(t3dv_decoder* decoder, const char* path);

/* The flags of t3dv_decoder_open_memory. */
#define T3DV_MEMORY_COPY                                               \
  1u /* copy the bytes (else the caller keeps them alive and unchanged \
        until the input is closed) */

/* `size` bytes at `data`. */
T3DV_API t3dv_status t3dv_decoder_open_memory(t3dv_decoder* decoder, const void* data, size_t size,
                                              uint32_t flags);

/* A caller's random-access input (an engine's virtual file system, an Android asset...). */
typedef struct t3dv_reader {
  uint32_t struct_size; /* sizeof(t3dv_reader) */
  uint32_t reserved;    /* 0 */
  uint64_t size;        /* the input's size in bytes */
  /* Copies `bytes` bytes at `offset` (inside `size`) to `buffer`; returns 0 on success, non-zero
   * on failure (reported as T3DV_ERROR_IO naming the offset). Called only from calls on the
   * handle, on their thread. */
  int (*read)(void* opaque, uint64_t offset, void* buffer, size_t bytes);
  /* Called once when the decoder no longer needs the input (closed, replaced, destroyed, or a
   * failed open), unless t3dv_decoder_open_reader rejected the struct itself (NULL `read`, bad
   * struct_size or reserved field); may be NULL. */
  void (*close)(void* opaque);
  void* opaque;
} t3dv_reader;

/* Reads through `reader` (copied; the callbacks are used until `close` is called). */
T3DV_API t3dv_status t3dv_decoder_open_reader(t3dv_decoder* decoder, const t3dv_reader* reader);

/* ---- push streams (spec/t3dv-format.md §6.4) -----------------------------------------------
 * A player receiving a file over the network appends its bytes, in file order, as they arrive:
 *   t3dv_decoder_open_stream(dec);
 *   on each piece received: t3dv_decoder_push(dec, bytes, n);
 *   when the transfer ends: t3dv_decoder_push_end(dec);
 * A faststart file (`t3dv encode --faststart`) opens as soon as its first chunks (HEAD, INDX)
 * have arrived, and its frames become decodable roughly in timeline order; a standard-layout
 * file (index at the end) opens at push_end. Until then every call that needs the missing bytes
 * returns T3DV_NEED_MORE_INPUT: t3dv_get_file_info until the index has arrived, and
 * t3dv_decode_frame (and t3dv_frame_ready) for a frame until every chunk its decode reads has
 * arrived; t3dv_get_texture, the dictionary and the skims until their chunks have. Each chunk is
 * checked as it completes (header, padding, payload checksum); the trailer when it arrives (a
 * damaged trailer fails the stream). The handle keeps the bytes received in memory. */

/* Opens an empty push stream (replacing any input). Errors: OUT_OF_MEMORY. */
T3DV_API t3dv_status t3dv_decoder_open_stream(t3dv_decoder* decoder);
/* Appends `size` bytes (copied). Errors, after which the stream stays failed (every later call
 * returns the same error): those of the open functions for what the bytes complete, PARSE for
 * bytes after the file's end, INVALID_ARGUMENT (no push stream open, data NULL with size > 0). */
T3DV_API t3dv_status t3dv_decoder_push(t3dv_decoder* decoder, const void* data, size_t size);
/* No more bytes will come: a standard-layout file is opened now; a file not fully received
 * fails (PARSE, "truncated", naming the bytes received and the file's size). */
T3DV_API t3dv_status t3dv_decoder_push_end(t3dv_decoder* decoder);
/* T3DV_OK when frame `frame` can be decoded now (always, once the file has fully arrived, and
 * for any input that is not a push stream); T3DV_NEED_MORE_INPUT before; the error of a damaged
 * chunk the frame needs; INVALID_ARGUMENT (no input, frame out of range). */
T3DV_API t3dv_status t3dv_frame_ready(t3dv_decoder* decoder, uint32_t frame);
/* The bytes received by a push stream so far (the file size for other inputs; 0 without one). */
T3DV_API uint64_t t3dv_stream_bytes(const t3dv_decoder* decoder);

/* Decodes now, on the calling thread, the keyframes frames [first_frame, first_frame + count)
 * use that are not cached and have arrived, in timeline order, stopping when the keyframe cache
 * is full; `decoded` (may be NULL) receives how many. A player without the prefetch thread
 * calls it when it has time to spare (e.g. from its decode worker between frames). Errors:
 * INVALID_ARGUMENT (no input), those of decoding a keyframe. */
T3DV_API t3dv_status t3dv_prefetch(t3dv_decoder* decoder, uint32_t first_frame, uint32_t count,
                                   uint32_t* decoded);

/* Drops the input (and the decoded frame, textures and tables); the handle can open another. */
T3DV_API void t3dv_decoder_close(t3dv_decoder* decoder);

/* ---- the file ------------------------------------------------------------------------------ */

typedef struct t3dv_file_info {
  uint32_t struct_size; /* set by the caller */
  uint32_t version_major, version_minor;
  uint32_t profile;     /* 1: baseline */
  uint32_t frame_count; /* frames of the full timeline */
  uint32_t fps_num, fps_den;
  uint32_t keyframe_count;
  uint32_t texture_count;
  uint32_t has_dictionary; /* 1 when the file has a `dict` chunk */
  uint32_t has_skims;      /* 1 when the file has a `skim` chunk */
  uint32_t reserved0;
  uint64_t file_bytes;
  double fps; /* fps_num / fps_den */
  uint32_t reserved[8];
} t3dv_file_info;

/* Fills *info. Errors: INVALID_ARGUMENT (no input, info NULL or struct_size too small). */
T3DV_API t3dv_status t3dv_get_file_info(t3dv_decoder* decoder, t3dv_file_info* info);
/* Shortcuts: the frame count and fps of the open file (0 when none). */
T3DV_API uint32_t t3dv_frame_count(const t3dv_decoder* decoder);
T3DV_API double t3dv_fps(const t3dv_decoder* decoder);

/* ---- frames -------------------------------------------------------------------------------- */

/* The flags of t3dv_decode_frame. */
#define T3DV_DECODE_NORMALS 1u /* also compute per-vertex normals (spec/reconstruction.md §4) */

/* No texture (t3dv_submesh.texture), no label (t3dv_frame_class). */
#define T3DV_NONE 0xFFFFFFFFu

typedef struct t3dv_frame_info {
  uint32_t struct_size; /* set by the caller */
  uint32_t frame;       /* the frame decoded (of the full timeline) */
  uint32_t keyframe;    /* its keyframe */
  uint32_t vertex_count;
  uint32_t triangle_count;
  uint32_t submesh_count;
  uint32_t has_uvs;      /* 1 when the frame has texture coordinates */
  uint32_t has_normals;  /* 1 when T3DV_DECODE_NORMALS was given */
  uint32_t interpolated; /* 1: transforms interpolated between two stored frames */
  uint32_t residual;     /* 1: a residual layer was applied */
  uint32_t subdivided;   /* 1: the residual layer subdivided the keyframe once */
  uint32_t reserved[9];
} t3dv_frame_info;

/* Decodes frame `frame` (0-based, on the full timeline; a skim timeline lists such frames) into
 * the handle; `info` (may be NULL) receives its counts. The frame's data is then read with
 * t3dv_copy_attribute, t3dv_copy_submeshes or t3dv_get_frame_view. Steady-state decoding
 * allocates nothing: buffers are reused, and connectivity is copied only when the keyframe
 * changes. Decoding frames in timeline order is fastest (keyframes are cached).
 * Errors: INVALID_ARGUMENT (no input, frame out of range, unknown flags), and PARSE / CORRUPT /
 * LIMIT_EXCEEDED / IO naming the frame and chunk when something it reads is damaged. After a
 * failure the handle has no decoded frame. */
T3DV_API t3dv_status t3dv_decode_frame(t3dv_decoder* decoder, uint32_t frame, uint32_t flags,
                                       t3dv_frame_info* info);

typedef enum t3dv_attribute {
  T3DV_ATTRIBUTE_POSITIONS = 0, /* per vertex: float x, y, z (12 bytes) */
  T3DV_ATTRIBUTE_NORMALS = 1,   /* per vertex: float x, y, z (12 bytes); needs DECODE_NORMALS */
  T3DV_ATTRIBUTE_UVS = 2,       /* per vertex: float s, t (8 bytes); when has_uvs */
  T3DV_ATTRIBUTE_INDICES = 3,   /* per triangle: uint32 a, b, c (12 bytes) */
  T3DV_ATTRIBUTE_FORCE_32BIT = 0x7FFFFFFF
} t3dv_attribute;

/* Copies an attribute of the decoded frame to `dst`: element i (vertex or triangle) at byte
 * i * stride (stride 0: the element size, i.e. packed). `dst` needs no alignment; at least
 * (count - 1) * stride + element size bytes must fit in `dst_bytes`. Floats are IEEE-754
 * binary32 and integers unsigned 32-bit, in the host's byte order.
 * Errors: INVALID_ARGUMENT (no decoded frame, unknown attribute, normals not computed, no UVs,
 * stride smaller than the element, dst too small or NULL with a non-empty frame). */
T3DV_API t3dv_status t3dv_copy_attribute(t3dv_decoder* decoder, t3dv_attribute attribute, void* dst,
                                         size_t dst_bytes, size_t stride);

/* A triangle range of the decoded frame with its material. */
typedef struct t3dv_submesh {
  uint32_t first_triangle;
  uint32_t triangle_count;
  uint32_t texture; /* the texture's number (t3dv_get_texture), or T3DV_NONE */
  float diffuse[3]; /* the material's diffuse colour, linear RGB in [0, 1] */
} t3dv_submesh;

/* Copies the decoded frame's submeshes, in triangle order, to dst[0 .. submesh_count).
 * Errors: INVALID_ARGUMENT (no decoded frame, capacity smaller than submesh_count). */
T3DV_API t3dv_status t3dv_copy_submeshes(t3dv_decoder* decoder, t3dv_submesh* dst, size_t capacity);

/* The decoded frame in place: packed arrays owned by the handle, valid until the next
 * t3dv_decode_frame, t3dv_decoder_open_*, t3dv_decoder_close or t3dv_decoder_destroy on it. */
typedef struct t3dv_frame_view {
  uint32_t struct_size; /* set by the caller */
  uint32_t vertex_count;
  uint32_t triangle_count;
  uint32_t submesh_count;
  const float* positions;  /* 3 per vertex */
  const float* normals;    /* 3 per vertex; NULL unless DECODE_NORMALS */
  const float* uvs;        /* 2 per vertex; NULL when the frame has none */
  const uint32_t* indices; /* 3 per triangle */
  const t3dv_submesh* submeshes;
  const void* reserved[4];
} t3dv_frame_view;

/* Errors: INVALID_ARGUMENT (no decoded frame, view NULL or struct_size too small). */
T3DV_API t3dv_status t3dv_get_frame_view(t3dv_decoder* decoder, t3dv_frame_view* view);

/* ---- textures ------------------------------------------------------------------------------ */

#define T3DV_IMAGE_PNG 1u
#define T3DV_IMAGE_JPEG 2u

/* A texture as stored: the image file's bytes, for the player's own image decoder. */
typedef struct t3dv_texture {
  uint32_t struct_size; /* set by the caller */
  uint32_t format;      /* T3DV_IMAGE_PNG or T3DV_IMAGE_JPEG */
  uint32_t width, height;
  const uint8_t* data; /* valid until the next t3dv_get_texture, or close/destroy */
  size_t size;
} t3dv_texture;

/* Reads texture `texture` (0 .. texture_count - 1; checksum verified, header checked against the
 * limits). Errors: INVALID_ARGUMENT (no input, no such texture), IO, PARSE, CORRUPT,
 * LIMIT_EXCEEDED, OUT_OF_MEMORY. */
T3DV_API t3dv_status t3dv_get_texture(t3dv_decoder* decoder, uint32_t texture, t3dv_texture* out);

/* ---- dictionary and skims (spec/dictionary.md) --------------------------------------------
 * Read and validated on first use, then kept until close. Labels are the distinct non-empty
 * class labels, numbered in order of first appearance over the classes. */

typedef struct t3dv_dictionary_info {
  uint32_t struct_size; /* set by the caller */
  uint32_t frame_count;
  uint32_t class_count;
  uint32_t label_count;
  uint32_t reserved[4];
} t3dv_dictionary_info;

/* Errors: NOT_FOUND (the file has no dictionary), INVALID_ARGUMENT (no input), PARSE, CORRUPT,
 * UNSUPPORTED, LIMIT_EXCEEDED, IO. */
T3DV_API t3dv_status t3dv_get_dictionary_info(t3dv_decoder* decoder, t3dv_dictionary_info* info);
/* The class of `frame` and its label (T3DV_NONE when unlabelled); either pointer may be NULL.
 * Errors: those of t3dv_get_dictionary_info; INVALID_ARGUMENT (frame out of range). */
T3DV_API t3dv_status t3dv_get_frame_class(t3dv_decoder* decoder, uint32_t frame, uint32_t* class_id,
                                          uint32_t* label);
/* The label of class `class_id` (T3DV_NONE when unlabelled). Errors: as above. */
T3DV_API t3dv_status t3dv_get_class_label(t3dv_decoder* decoder, uint32_t class_id,
                                          uint32_t* label);
/* Label `label`'s text (UTF-8, NUL-terminated), valid until close; NULL when out of range or
 * the dictionary cannot be read. */
T3DV_API const char* t3dv_label_text(t3dv_decoder* decoder, uint32_t label);

/* The skim levels the file stores (increasing; 0 is the full timeline), as a view valid until
 * close. Errors: NOT_FOUND (no skim chunk), INVALID_ARGUMENT (no input or NULL pointers),
 * PARSE, CORRUPT, UNSUPPORTED, LIMIT_EXCEEDED, IO. */
T3DV_API t3dv_status t3dv_get_skim_levels(t3dv_decoder* decoder, const uint32_t** levels,
                                          size_t* count);
/* Skim level `level`'s timeline: the frames playback outputs, increasing (decode each with
 * t3dv_decode_frame), and the frames stored with their own transforms. Views valid until
 * close; `stored` may be NULL. Errors: those of t3dv_get_skim_levels; NOT_FOUND (no such
 * level). */
T3DV_API t3dv_status t3dv_get_skim_timeline(t3dv_decoder* decoder, uint32_t level,
                                            const uint32_t** timeline, size_t* timeline_count,
                                            const uint32_t** stored, size_t* stored_count);

#ifdef __cplusplus
}
#endif

#endif /* T3DV_T3DV_H_ */
