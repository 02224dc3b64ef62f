// The C interface (t3dv/t3dv.h) over the C++ Decoder: argument checks, conversions, errors as
// codes and messages, no exception across the boundary. No decoding rule lives here.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/decoder.h"
#include "t3dv/internal/decoder_access.h"
#include "t3dv/stored_dictionary.h"
#define T3DV_BUILDING_LIBRARY 1
#include "t3dv/t3dv.h"

namespace {

using t3dv::Status;
using t3dv::StatusCode;

static_assert(T3DV_FORMAT_VERSION_MAJOR == t3dv::format::kVersionMajorDerived &&
                  T3DV_FORMAT_VERSION_MINOR == t3dv::format::kVersionMinor,
              "version.h and format.h disagree on the format version");
static_assert(sizeof(t3dv::Vec3f) == 3 * sizeof(float) && sizeof(t3dv::Vec2f) == 2 * sizeof(float),
              "frame views need packed Eigen vectors");
static_assert(sizeof(t3dv::Triangle) == 3 * sizeof(std::uint32_t));
static_assert(T3DV_IMAGE_PNG == t3dv::format::kTextureFormatPng &&
              T3DV_IMAGE_JPEG == t3dv::format::kTextureFormatJpeg &&
              T3DV_NONE == t3dv::format::kNone);
static_assert(int(T3DV_ERROR_INTERNAL) == int(StatusCode::kInternal) &&
              int(T3DV_ERROR_CORRUPT) == int(StatusCode::kCorrupt) &&
              int(T3DV_NEED_MORE_INPUT) == int(StatusCode::kNeedMoreInput));

t3dv_status to_c(StatusCode c) {
  return t3dv_status(int(c));  // the values coincide (asserted above); 9 is C-only
}

void* default_alloc(void*, size_t bytes) {
  return std::malloc(bytes);
}
void default_free(void*, void* p) {
  std::free(p);
}

// A caller's t3dv_reader as the container's RandomAccessInput.
class CallbackInput final : public t3dv::RandomAccessInput {
 public:
  explicit CallbackInput(const t3dv_reader& r) : r_(r) {}
  ~CallbackInput() override {
    if (r_.close) r_.close(r_.opaque);
  }
  std::uint64_t size() const override { return r_.size; }
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override {
    if (bytes > SIZE_MAX) return t3dv::io_error("read too large for this platform");
    if (r_.read(r_.opaque, offset, out, std::size_t(bytes)) != 0)
      return t3dv::io_error("the reader callback failed");
    return {};
  }

 private:
  t3dv_reader r_;
};

}  // namespace

struct t3dv_decoder {
  t3dv_settings settings{};
  t3dv::DecoderOptions options;
  std::optional<t3dv::Decoder> dec;
  bool streaming = false;  // dec is a push stream (t3dv_decoder_open_stream)
  std::string name;
  std::string error;
  void* copy = nullptr;  // T3DV_MEMORY_COPY bytes (settings.allocator)

  bool has_frame = false;
  bool normals = false;
  t3dv::DecodedFrame frame;
  std::vector<t3dv_submesh> submeshes;

  t3dv::EmbeddedTexture texture;

  bool dict_loaded = false;
  Status dict_status;
  std::vector<std::uint32_t> frame_class, class_label;
  std::vector<std::string> labels;

  bool skims_loaded = false;
  Status skims_status;
  std::vector<std::uint32_t> levels;
  std::vector<std::vector<std::uint32_t>> timelines, stored;

  void log(t3dv_log_level level, const std::string& message) const {
    if (settings.log && level <= settings.log_level)
      settings.log(settings.log_opaque, level, message.c_str());
  }
  t3dv_status fail(const Status& s) {
    error = s.to_string();
    log(T3DV_LOG_ERROR, error);
    return to_c(s.code());
  }
  t3dv_status fail(StatusCode c, const std::string& m) { return fail(Status(c, m)); }
  t3dv_status out_of_memory(const char* what) noexcept {
    try {
      error = std::string("out of memory: ") + what;
      log(T3DV_LOG_ERROR, error);
    } catch (...) {
      error.clear();
    }
    return T3DV_ERROR_OUT_OF_MEMORY;
  }
  /// `s` with the input's name in front, unless its message already starts with it.
  Status in_file(const Status& s) const {
    return s.message().compare(0, name.size(), name) == 0 ? s : s.with_context(name);
  }
  t3dv_status ok() {
    error.clear();
    return T3DV_OK;
  }
  void close() {
    dec.reset();
    streaming = false;
    if (copy) settings.allocator.free(settings.allocator.opaque, copy);
    copy = nullptr;
    has_frame = false;
    texture = {};
    dict_loaded = skims_loaded = false;
    dict_status = skims_status = Status();
    frame_class.clear();
    class_label.clear();
    labels.clear();
    levels.clear();
    timelines.clear();
    stored.clear();
  }
  t3dv_status opened(t3dv::Result<t3dv::Decoder> r, std::string n) {
    if (!r.ok()) {
      close();
      return fail(r.status());
    }
    dec.emplace(std::move(r).value());
    name = std::move(n);
    log_opened();
    return ok();
  }
  void log_opened() const {
    const t3dv::FileHeader& h = dec->header();
    log(T3DV_LOG_INFO, name + ": format " + std::to_string(h.version_major) + "." +
                           std::to_string(h.version_minor) + ", " + std::to_string(h.frame_count) +
                           " frames at " + std::to_string(h.fps_num) + "/" +
                           std::to_string(h.fps_den) + " fps, " +
                           std::to_string(dec->keyframe_count()) + " keyframes");
  }
  t3dv_status need_input() {
    return fail(StatusCode::kInvalidArgument, "no input is open (t3dv_decoder_open_*)");
  }
  /// A push stream whose index has not arrived yet has no file properties to report.
  bool waiting_for_index() const { return dec && !dec->opened(); }
  t3dv_status need_index() {
    return fail(StatusCode::kNeedMoreInput, name + ": the file's index has not arrived yet");
  }
  t3dv_status need_frame() {
    return fail(StatusCode::kInvalidArgument, "no decoded frame (t3dv_decode_frame)");
  }
  Status load_dictionary();
  Status load_skims();
};

Status t3dv_decoder::load_dictionary() {
  if (dict_loaded) return dict_status;
  dict_loaded = true;
  auto d = t3dv::read_stored_dictionary(*dec);
  if (!d.ok()) {
    dict_loaded = d.status().code() != StatusCode::kNeedMoreInput;  // retried once it arrives
    dict_status = in_file(d.status());
    return dict_status;
  }
  const t3dv::Dictionary& dict = d->dict;
  for (const t3dv::DictionaryClass& c : dict.classes) {
    std::uint32_t label = T3DV_NONE;
    if (!c.label.empty()) {
      const auto it = std::find(labels.begin(), labels.end(), c.label);
      label = std::uint32_t(it - labels.begin());
      if (it == labels.end()) labels.push_back(c.label);
    }
    class_label.push_back(label);
  }
  frame_class.reserve(dict.frame_class.size());
  for (t3dv::ClusterIndex c : dict.frame_class) frame_class.push_back(c.value());
  return dict_status;
}

Status t3dv_decoder::load_skims() {
  if (skims_loaded) return skims_status;
  skims_loaded = true;
  auto s = t3dv::read_stored_skims(*dec);
  if (!s.ok()) {
    skims_loaded = s.status().code() != StatusCode::kNeedMoreInput;
    skims_status = in_file(s.status());
    return skims_status;
  }
  for (const t3dv::SkimLevel& l : *s) {
    levels.push_back(l.level);
    std::vector<std::uint32_t> t, st;
    t.reserve(l.timeline.size());
    st.reserve(l.stored.size());
    for (t3dv::FrameIndex f : l.timeline) t.push_back(f.value());
    for (t3dv::FrameIndex f : l.stored) st.push_back(f.value());
    timelines.push_back(std::move(t));
    stored.push_back(std::move(st));
  }
  return skims_status;
}

namespace {

// Runs `body` (returning t3dv_status) with the exceptions of the C++ runtime mapped to codes.
template <typename F>
t3dv_status guarded(t3dv_decoder* d, F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    if (d) {
      d->error.clear();  // std::string's own allocation may fail: keep it short
      return d->out_of_memory("an allocation failed");
    }
    return T3DV_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    if (d) {
      d->error = std::string("internal error: ") + e.what();
      d->log(T3DV_LOG_ERROR, d->error);
    }
    return T3DV_ERROR_INTERNAL;
  } catch (...) {
    if (d) d->error = "internal error: unknown exception";
    return T3DV_ERROR_INTERNAL;
  }
}

// What an entry point needs of the decoder before its own argument checks.
enum class Needs {
  kInput,       // an open input (else need_input)
  kIndex,       // an open input whose index has arrived (else need_index)
  kDictionary,  // that, and the stored dictionary loaded (else the load's status)
  kFrame,       // a decoded frame (else need_frame)
};

// The preamble of the entry points on an open decoder: a null handle is
// T3DV_ERROR_INVALID_ARGUMENT (there is nowhere to keep a message), then what `needs` asks for,
// in the order above, then `body` (returning t3dv_status); all of it guarded.
template <typename F>
t3dv_status entry(t3dv_decoder* d, Needs needs, F&& body) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    if (needs == Needs::kFrame) {
      if (!d->has_frame) return d->need_frame();
      return body();
    }
    if (!d->dec) return d->need_input();
    if (needs != Needs::kInput && d->waiting_for_index()) return d->need_index();
    if (needs == Needs::kDictionary) {
      const Status s = d->load_dictionary();
      if (!s.ok()) return d->fail(s);
    }
    return body();
  });
}

bool has_nonzero(const void* p, std::size_t from, std::size_t to) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = from; i < to; ++i)
    if (b[i]) return true;
  return false;
}

// Validates a caller's extensible struct size: at least ours, and any newer tail all zero.
bool struct_fits(const void* p, std::uint32_t size, std::size_t ours) {
  return size >= ours && !has_nonzero(p, ours, size);
}

t3dv_limits c_limits(const t3dv::DecoderLimits& l) {
  t3dv_limits c{};
  c.max_frames = l.max_frames;
  c.max_vertices_per_keyframe = l.max_vertices_per_keyframe;
  c.max_bones = l.max_bones;
  c.max_texture_width = l.max_texture_width;
  c.max_texture_height = l.max_texture_height;
  c.max_chunk_count = l.max_chunk_count;
  c.max_record_slots = l.max_record_slots;
  c.max_submeshes = l.max_submeshes;
  c.max_keyframe_cache_bytes = l.max_keyframe_cache_bytes;
  c.max_chunk_bytes = l.max_chunk_bytes;
  return c;
}

t3dv::DecoderLimits cpp_limits(const t3dv_limits& c) {
  t3dv::DecoderLimits l;
  l.max_frames = c.max_frames;
  l.max_vertices_per_keyframe = c.max_vertices_per_keyframe;
  l.max_bones = c.max_bones;
  l.max_texture_width = c.max_texture_width;
  l.max_texture_height = c.max_texture_height;
  l.max_chunk_count = c.max_chunk_count;
  l.max_record_slots = c.max_record_slots;
  l.max_submeshes = c.max_submeshes;
  l.max_keyframe_cache_bytes = c.max_keyframe_cache_bytes;
  l.max_chunk_bytes = c.max_chunk_bytes;
  return l;
}

const char* settings_error(const t3dv_settings& s) {
  if (!struct_fits(&s, s.struct_size, sizeof(t3dv_settings)))
    return "settings: struct_size too small, or non-zero fields this version does not know "
           "(start from t3dv_default_settings)";
  if (s.flags != 0 || has_nonzero(s.reserved, 0, sizeof s.reserved))
    return "settings: flags and reserved fields must be 0";
  const t3dv_limits& l = s.limits;
  if (!l.max_frames || !l.max_vertices_per_keyframe || !l.max_bones || !l.max_texture_width ||
      !l.max_texture_height || !l.max_chunk_count || !l.max_record_slots || !l.max_submeshes ||
      !l.max_keyframe_cache_bytes || !l.max_chunk_bytes)
    return "settings: a limit is 0";
  if (!s.allocator.alloc != !s.allocator.free)
    return "settings: allocator needs both alloc and free (or neither)";
  if (s.log_level < T3DV_LOG_ERROR || s.log_level > T3DV_LOG_DEBUG)
    return "settings: log_level out of range";
  return nullptr;
}

// Copies `count` elements of `elem` bytes from `src` (packed) to `dst` at `stride`.
t3dv_status copy_strided(t3dv_decoder* d, const void* src, std::size_t count, std::size_t elem,
                         void* dst, std::size_t dst_bytes, std::size_t stride, const char* what) {
  if (stride == 0) stride = elem;
  if (stride < elem)
    return d->fail(StatusCode::kInvalidArgument,
                   std::string(what) + ": stride " + std::to_string(stride) +
                       " is smaller than the element (" + std::to_string(elem) + " bytes)");
  if (count == 0) return d->ok();
  if (!dst || (count - 1) > (SIZE_MAX - elem) / stride || (count - 1) * stride + elem > dst_bytes)
    return d->fail(StatusCode::kInvalidArgument,
                   std::string(what) + ": " + std::to_string(count) + " elements need " +
                       std::to_string((count - 1) * stride + elem) + " bytes, the buffer has " +
                       std::to_string(dst_bytes));
  const auto* s = static_cast<const unsigned char*>(src);
  auto* o = static_cast<unsigned char*>(dst);
  if (stride == elem) {
    std::memcpy(o, s, count * elem);
  } else {
    for (std::size_t i = 0; i < count; ++i) std::memcpy(o + i * stride, s + i * elem, elem);
  }
  return d->ok();
}

}  // namespace

extern "C" {

const char* t3dv_status_name(t3dv_status status) {
  switch (status) {
    case T3DV_OK:
      return "ok";
    case T3DV_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case T3DV_NEED_MORE_INPUT:
      return "need more input";
    default:
      break;
  }
  if (int(status) > 0 && int(status) <= int(StatusCode::kInternal))
    return t3dv::status_code_name(StatusCode(int(status)));
  return "unknown status";
}

uint32_t t3dv_version(void) {
  return T3DV_VERSION;
}
const char* t3dv_version_string(void) {
  return T3DV_VERSION_STRING;
}
void t3dv_format_version(uint32_t* major, uint32_t* minor) {
  if (major) *major = T3DV_FORMAT_VERSION_MAJOR;
  if (minor) *minor = T3DV_FORMAT_VERSION_MINOR;
}

void t3dv_default_settings(t3dv_settings* s) {
  if (!s) return;
  std::memset(s, 0, sizeof *s);
  s->struct_size = sizeof *s;
  s->limits = c_limits(t3dv::DecoderLimits{});
  s->keyframe_cache_bytes = t3dv::DecoderOptions{}.cache_bytes;
  s->log_level = T3DV_LOG_ERROR;
}

t3dv_status t3dv_decoder_create(const t3dv_settings* settings, t3dv_decoder** out) {
  if (!out) return T3DV_ERROR_INVALID_ARGUMENT;
  *out = nullptr;
  t3dv_settings s;
  t3dv_default_settings(&s);
  if (settings) {
    if (settings->struct_size < sizeof(t3dv_settings)) {
      if (settings->struct_size >= offsetof(t3dv_settings, log_level) + sizeof(t3dv_log_level) &&
          settings->log)
        settings->log(settings->log_opaque, T3DV_LOG_ERROR,
                      "invalid argument: settings: struct_size too small");
      return T3DV_ERROR_INVALID_ARGUMENT;
    }
    std::memcpy(&s, settings, sizeof s);
    if (const char* e = settings_error(*settings)) {
      if (s.log)
        s.log(s.log_opaque, T3DV_LOG_ERROR, (std::string("invalid argument: ") + e).c_str());
      return T3DV_ERROR_INVALID_ARGUMENT;
    }
    s.struct_size = sizeof s;
  }
  if (!s.allocator.alloc) {
    s.allocator.alloc = default_alloc;
    s.allocator.free = default_free;
    s.allocator.opaque = nullptr;
  }
  return guarded(nullptr, [&]() -> t3dv_status {
    void* mem = s.allocator.alloc(s.allocator.opaque, sizeof(t3dv_decoder));
    if (!mem) return T3DV_ERROR_OUT_OF_MEMORY;
    t3dv_decoder* d;
    try {
      d = new (mem) t3dv_decoder();
    } catch (...) {
      s.allocator.free(s.allocator.opaque, mem);
      throw;
    }
    d->settings = s;
    d->options.limits = cpp_limits(s.limits);
    d->options.cache_bytes = s.keyframe_cache_bytes;
    d->options.prefetch_frames = s.prefetch_frames;
    *out = d;
    return T3DV_OK;
  });
}

void t3dv_decoder_destroy(t3dv_decoder* d) {
  if (!d) return;
  const t3dv_allocator a = d->settings.allocator;
  d->close();
  d->~t3dv_decoder();
  a.free(a.opaque, d);
}

const char* t3dv_decoder_error(const t3dv_decoder* d) {
  return d ? d->error.c_str() : "invalid argument: no decoder";
}

t3dv_status t3dv_decoder_open_file(t3dv_decoder* d, const char* path) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    d->close();
    if (!path) return d->fail(StatusCode::kInvalidArgument, "open_file: path is NULL");
    return d->opened(t3dv::Decoder::open(std::string(path), d->options), path);
  });
}

t3dv_status t3dv_decoder_open_memory(t3dv_decoder* d, const void* data, size_t size,
                                     uint32_t flags) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    d->close();
    if (!data && size) return d->fail(StatusCode::kInvalidArgument, "open_memory: data is NULL");
    if (flags & ~T3DV_MEMORY_COPY)
      return d->fail(StatusCode::kInvalidArgument, "open_memory: unknown flags");
    const void* bytes = data;
    if ((flags & T3DV_MEMORY_COPY) && size) {
      d->copy = d->settings.allocator.alloc(d->settings.allocator.opaque, size);
      if (!d->copy) return d->out_of_memory("open_memory: the copy of the input");
      std::memcpy(d->copy, data, size);
      bytes = d->copy;
    }
    const std::span<const std::uint8_t> span(static_cast<const std::uint8_t*>(bytes), size);
    return d->opened(t3dv::Decoder::open(span, d->options, "<memory>"), "<memory>");
  });
}

t3dv_status t3dv_decoder_open_reader(t3dv_decoder* d, const t3dv_reader* reader) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    d->close();
    if (!reader || !reader->read)
      return d->fail(StatusCode::kInvalidArgument, "open_reader: no reader or no read function");
    if (!struct_fits(reader, reader->struct_size, sizeof(t3dv_reader)) || reader->reserved)
      return d->fail(StatusCode::kInvalidArgument,
                     "open_reader: struct_size too small or reserved fields not 0");
    auto input = std::make_unique<CallbackInput>(*reader);
    return d->opened(t3dv::Decoder::open(std::move(input), d->options, "<reader>"), "<reader>");
  });
}

t3dv_status t3dv_decoder_open_stream(t3dv_decoder* d) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    d->close();
    d->dec.emplace(t3dv::Decoder::open_stream(d->options, "<stream>"));
    d->name = "<stream>";
    d->streaming = true;
    return d->ok();
  });
}

t3dv_status t3dv_decoder_push(t3dv_decoder* d, const void* data, size_t size) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    if (!d->dec || !d->streaming)
      return d->fail(StatusCode::kInvalidArgument,
                     "push: no push stream is open "
                     "(t3dv_decoder_open_stream)");
    if (!data && size) return d->fail(StatusCode::kInvalidArgument, "push: data is NULL");
    const bool was_opened = d->dec->opened();
    const Status s =
        d->dec->push(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data), size));
    if (!s.ok()) return d->fail(d->in_file(s));
    if (!was_opened && d->dec->opened()) d->log_opened();
    return d->ok();
  });
}

t3dv_status t3dv_decoder_push_end(t3dv_decoder* d) {
  if (!d) return T3DV_ERROR_INVALID_ARGUMENT;
  return guarded(d, [&]() -> t3dv_status {
    if (!d->dec || !d->streaming)
      return d->fail(StatusCode::kInvalidArgument, "push_end: no push stream is open");
    const bool was_opened = d->dec->opened();
    const Status s = d->dec->end_of_input();
    if (!s.ok()) return d->fail(d->in_file(s));
    if (!was_opened && d->dec->opened()) d->log_opened();
    return d->ok();
  });
}

t3dv_status t3dv_frame_ready(t3dv_decoder* d, uint32_t frame) {
  return entry(d, Needs::kInput, [&]() -> t3dv_status {
    const Status s = d->dec->ready(t3dv::FrameIndex(frame));
    if (!s.ok()) return d->fail(d->in_file(s));
    return d->ok();
  });
}

t3dv_status t3dv_prefetch(t3dv_decoder* d, uint32_t first_frame, uint32_t count,
                          uint32_t* decoded) {
  if (d && decoded) *decoded = 0;
  return entry(d, Needs::kInput, [&]() -> t3dv_status {
    auto r = d->dec->prefetch(t3dv::FrameIndex(first_frame), count);
    if (!r.ok()) return d->fail(d->in_file(r.status()));
    if (decoded) *decoded = *r;
    return d->ok();
  });
}

uint64_t t3dv_stream_bytes(const t3dv_decoder* d) {
  return d && d->dec ? t3dv::internal::decoder_container(*d->dec).arrived_bytes() : 0;
}

void t3dv_decoder_close(t3dv_decoder* d) {
  if (d) d->close();
}

t3dv_status t3dv_get_file_info(t3dv_decoder* d, t3dv_file_info* info) {
  return entry(d, Needs::kIndex, [&]() -> t3dv_status {
    if (!info || info->struct_size < sizeof(t3dv_file_info))
      return d->fail(StatusCode::kInvalidArgument, "file_info: NULL or struct_size too small");
    const std::uint32_t size = info->struct_size;
    std::memset(info, 0, size);
    info->struct_size = sizeof(t3dv_file_info);
    const t3dv::FileHeader& h = d->dec->header();
    const t3dv::ContainerReader& c = t3dv::internal::decoder_container(*d->dec);
    info->version_major = h.version_major;
    info->version_minor = h.version_minor;
    info->profile = h.profile;
    info->frame_count = h.frame_count;
    info->fps_num = h.fps_num;
    info->fps_den = h.fps_den;
    info->keyframe_count = d->dec->keyframe_count();
    info->texture_count = d->dec->texture_count();
    info->has_dictionary = c.find_chunk(t3dv::format::kChunkDictionary) != t3dv::format::kNone;
    info->has_skims = c.find_chunk(t3dv::format::kChunkSkim) != t3dv::format::kNone;
    info->file_bytes = c.file_bytes();
    info->fps = h.fps();
    return d->ok();
  });
}

uint32_t t3dv_frame_count(const t3dv_decoder* d) {
  return d && d->dec ? d->dec->frame_count() : 0;
}
double t3dv_fps(const t3dv_decoder* d) {
  return d && d->dec ? d->dec->fps() : 0.0;
}

t3dv_status t3dv_decode_frame(t3dv_decoder* d, uint32_t frame, uint32_t flags,
                              t3dv_frame_info* info) {
  if (d) d->has_frame = false;
  return entry(d, Needs::kInput, [&]() -> t3dv_status {
    if (flags & ~T3DV_DECODE_NORMALS)
      return d->fail(StatusCode::kInvalidArgument, "decode_frame: unknown flags");
    if (info && info->struct_size < sizeof(t3dv_frame_info))
      return d->fail(StatusCode::kInvalidArgument, "decode_frame: info struct_size too small");
    const bool normals = flags & T3DV_DECODE_NORMALS;
    const std::uint64_t loads = d->dec->stats().keyframe_loads;
    const Status s = d->dec->decode(t3dv::FrameIndex(frame), d->frame, normals);
    if (!s.ok()) return d->fail(d->in_file(s));
    if (d->dec->stats().keyframe_loads != loads)
      d->log(T3DV_LOG_DEBUG, d->name + ": frame " + std::to_string(frame) + ": keyframe " +
                                 std::to_string(d->frame.keyframe.value()) + " decoded");
    const t3dv::DecodedFrame& f = d->frame;
    d->submeshes.resize(f.submeshes.size());
    for (std::size_t i = 0; i < f.submeshes.size(); ++i) {
      const t3dv::DecodedSubmesh& s2 = f.submeshes[i];
      d->submeshes[i] = {s2.first_triangle,
                         s2.triangle_count,
                         s2.texture,
                         {s2.diffuse.x(), s2.diffuse.y(), s2.diffuse.z()}};
    }
    d->has_frame = true;
    d->normals = normals;
    if (info) {
      const std::uint32_t size = info->struct_size;
      std::memset(info, 0, size);
      info->struct_size = sizeof(t3dv_frame_info);
      info->frame = frame;
      info->keyframe = f.keyframe.value();
      info->vertex_count = std::uint32_t(f.positions.size());
      info->triangle_count = std::uint32_t(f.triangles.size());
      info->submesh_count = std::uint32_t(f.submeshes.size());
      info->has_uvs = !f.uvs.empty();
      info->has_normals = normals;
      info->interpolated = f.interpolated;
      info->residual = f.residual;
      info->subdivided = f.subdivided;
    }
    return d->ok();
  });
}

t3dv_status t3dv_copy_attribute(t3dv_decoder* d, t3dv_attribute attribute, void* dst,
                                size_t dst_bytes, size_t stride) {
  return entry(d, Needs::kFrame, [&]() -> t3dv_status {
    const t3dv::DecodedFrame& f = d->frame;
    switch (attribute) {
      case T3DV_ATTRIBUTE_POSITIONS:
        return copy_strided(d, f.positions.data(), f.positions.size(), 12, dst, dst_bytes, stride,
                            "positions");
      case T3DV_ATTRIBUTE_NORMALS:
        if (!d->normals)
          return d->fail(StatusCode::kInvalidArgument,
                         "normals: the frame was decoded without T3DV_DECODE_NORMALS");
        return copy_strided(d, f.normals.data(), f.normals.size(), 12, dst, dst_bytes, stride,
                            "normals");
      case T3DV_ATTRIBUTE_UVS:
        if (f.uvs.empty())
          return d->fail(StatusCode::kInvalidArgument, "uvs: the frame has no texture coordinates");
        return copy_strided(d, f.uvs.data(), f.uvs.size(), 8, dst, dst_bytes, stride, "uvs");
      case T3DV_ATTRIBUTE_INDICES:
        return copy_strided(d, f.triangles.data(), f.triangles.size(), 12, dst, dst_bytes, stride,
                            "indices");
      default:
        break;
    }
    return d->fail(StatusCode::kInvalidArgument,
                   "copy_attribute: unknown attribute " + std::to_string(int(attribute)));
  });
}

t3dv_status t3dv_copy_submeshes(t3dv_decoder* d, t3dv_submesh* dst, size_t capacity) {
  return entry(d, Needs::kFrame, [&]() -> t3dv_status {
    if (capacity < d->submeshes.size() || (!dst && !d->submeshes.empty()))
      return d->fail(StatusCode::kInvalidArgument,
                     "copy_submeshes: " + std::to_string(d->submeshes.size()) +
                         " submeshes, capacity " + std::to_string(capacity));
    if (!d->submeshes.empty())
      std::memcpy(dst, d->submeshes.data(), d->submeshes.size() * sizeof(t3dv_submesh));
    return d->ok();
  });
}

t3dv_status t3dv_get_frame_view(t3dv_decoder* d, t3dv_frame_view* view) {
  return entry(d, Needs::kFrame, [&]() -> t3dv_status {
    if (!view || view->struct_size < sizeof(t3dv_frame_view))
      return d->fail(StatusCode::kInvalidArgument, "frame_view: NULL or struct_size too small");
    const t3dv::DecodedFrame& f = d->frame;
    const std::uint32_t size = view->struct_size;
    std::memset(view, 0, size);
    view->struct_size = sizeof(t3dv_frame_view);
    view->vertex_count = std::uint32_t(f.positions.size());
    view->triangle_count = std::uint32_t(f.triangles.size());
    view->submesh_count = std::uint32_t(f.submeshes.size());
    view->positions = f.positions.empty() ? nullptr : f.positions.data()->data();
    view->normals = d->normals && !f.normals.empty() ? f.normals.data()->data() : nullptr;
    view->uvs = f.uvs.empty() ? nullptr : f.uvs.data()->data();
    view->indices = f.triangles.empty() ? nullptr : f.triangles.data()->data();
    view->submeshes = d->submeshes.empty() ? nullptr : d->submeshes.data();
    return d->ok();
  });
}

t3dv_status t3dv_get_texture(t3dv_decoder* d, uint32_t texture, t3dv_texture* out) {
  return entry(d, Needs::kIndex, [&]() -> t3dv_status {
    if (!out || out->struct_size < sizeof(t3dv_texture))
      return d->fail(StatusCode::kInvalidArgument, "get_texture: NULL or struct_size too small");
    auto t = d->dec->texture(texture);
    if (!t.ok()) return d->fail(d->in_file(t.status()));
    d->texture = std::move(t).value();
    const std::uint32_t size = out->struct_size;
    std::memset(out, 0, size);
    out->struct_size = sizeof(t3dv_texture);
    out->format = d->texture.format;
    out->width = d->texture.width;
    out->height = d->texture.height;
    out->data = d->texture.bytes.data();
    out->size = d->texture.bytes.size();
    return d->ok();
  });
}

t3dv_status t3dv_get_dictionary_info(t3dv_decoder* d, t3dv_dictionary_info* info) {
  return entry(d, Needs::kIndex, [&]() -> t3dv_status {
    if (!info || info->struct_size < sizeof(t3dv_dictionary_info))
      return d->fail(StatusCode::kInvalidArgument,
                     "dictionary_info: NULL or struct_size too small");
    const Status s = d->load_dictionary();
    if (!s.ok()) return d->fail(s);
    const std::uint32_t size = info->struct_size;
    std::memset(info, 0, size);
    info->struct_size = sizeof(t3dv_dictionary_info);
    info->frame_count = std::uint32_t(d->frame_class.size());
    info->class_count = std::uint32_t(d->class_label.size());
    info->label_count = std::uint32_t(d->labels.size());
    return d->ok();
  });
}

t3dv_status t3dv_get_frame_class(t3dv_decoder* d, uint32_t frame, uint32_t* class_id,
                                 uint32_t* label) {
  return entry(d, Needs::kDictionary, [&]() -> t3dv_status {
    if (frame >= d->frame_class.size())
      return d->fail(StatusCode::kInvalidArgument, "frame_class: frame " + std::to_string(frame) +
                                                       " of " +
                                                       std::to_string(d->frame_class.size()));
    const std::uint32_t c = d->frame_class[frame];
    if (class_id) *class_id = c;
    if (label) *label = d->class_label[c];
    return d->ok();
  });
}

t3dv_status t3dv_get_class_label(t3dv_decoder* d, uint32_t class_id, uint32_t* label) {
  return entry(d, Needs::kDictionary, [&]() -> t3dv_status {
    if (class_id >= d->class_label.size())
      return d->fail(StatusCode::kInvalidArgument, "class_label: class " +
                                                       std::to_string(class_id) + " of " +
                                                       std::to_string(d->class_label.size()));
    if (label) *label = d->class_label[class_id];
    return d->ok();
  });
}

const char* t3dv_label_text(t3dv_decoder* d, uint32_t label) {
  if (!d || !d->dec || d->waiting_for_index()) return nullptr;
  try {
    if (!d->load_dictionary().ok() || label >= d->labels.size()) return nullptr;
    return d->labels[label].c_str();
  } catch (...) {
    return nullptr;
  }
}

t3dv_status t3dv_get_skim_levels(t3dv_decoder* d, const uint32_t** levels, size_t* count) {
  return entry(d, Needs::kIndex, [&]() -> t3dv_status {
    if (!levels || !count) return d->fail(StatusCode::kInvalidArgument, "skim_levels: NULL");
    const Status s = d->load_skims();
    if (!s.ok()) return d->fail(s);
    *levels = d->levels.data();
    *count = d->levels.size();
    return d->ok();
  });
}

t3dv_status t3dv_get_skim_timeline(t3dv_decoder* d, uint32_t level, const uint32_t** timeline,
                                   size_t* timeline_count, const uint32_t** stored,
                                   size_t* stored_count) {
  return entry(d, Needs::kIndex, [&]() -> t3dv_status {
    if (!timeline || !timeline_count)
      return d->fail(StatusCode::kInvalidArgument, "skim_timeline: NULL");
    const Status s = d->load_skims();
    if (!s.ok()) return d->fail(s);
    const auto it = std::find(d->levels.begin(), d->levels.end(), level);
    if (it == d->levels.end())
      return d->fail(StatusCode::kNotFound, d->name + ": no skim level " + std::to_string(level));
    const std::size_t i = std::size_t(it - d->levels.begin());
    *timeline = d->timelines[i].data();
    *timeline_count = d->timelines[i].size();
    if (stored) *stored = d->stored[i].data();
    if (stored_count) *stored_count = d->stored[i].size();
    return d->ok();
  });
}

}  // extern "C"
