// PLY reader: ascii, binary_little_endian and binary_big_endian.
//
// The header is validated strictly and every declared count is checked against the limits and
// against the bytes left in the file before anything is allocated, so a tiny file declaring
// billions of vertices fails fast. Unknown elements and properties are read and discarded
// (lists too, in every encoding). Errors name the header line, the data line (ascii) or the
// byte offset (binary).
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ply_format.h"
#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace io_detail;

enum class Encoding { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  PlyType type = PlyType::kFloat32;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::uint64_t line = 0;
};

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::string texture_file;
  std::uint64_t texture_line = 0;
  std::size_t data_offset = 0;
  std::uint64_t lines = 0;  ///< header lines (the data's first line is lines + 1)
};

Result<Header> parse_header(const std::string& path, const char* data, std::size_t size) {
  Header h;
  std::size_t pos = 0;
  bool seen_format = false;
  bool ended = false;
  std::vector<std::string_view> tok;
  while (pos < size && !ended) {
    const void* nl = std::memchr(data + pos, '\n', size - pos);
    if (!nl) break;  // the header must end with a newline after end_header
    const char* b = data + pos;
    const char* e = static_cast<const char*>(nl);
    pos = std::size_t(e - data) + 1;
    const auto line = ++h.lines;
    if (find_binary_byte(b, e) >= 0) {
      return parse_error(at_line(path, line, "binary data in the PLY header"));
    }
    tok.clear();
    for (const char* t = skip_blanks(b, e); t < e;) {
      const char* te = token_end(t, e);
      tok.emplace_back(t, std::size_t(te - t));
      t = skip_blanks(te, e);
    }
    auto err = [&](const std::string& what) { return parse_error(at_line(path, line, what)); };
    if (line == 1) {
      if (tok.size() != 1 || tok[0] != "ply")
        return err("not a PLY file (first line is not 'ply')");
      continue;
    }
    if (tok.empty()) return err("empty header line");
    const std::string_view kw = tok[0];
    if (kw == "comment" || kw == "obj_info") {
      // "comment TextureFile NAME" names the texture (the rest of the line, blanks allowed).
      if (kw == "comment" && tok.size() >= 3 && tok[1] == "TextureFile" && h.texture_file.empty()) {
        const char* start = tok[2].data();
        h.texture_file = std::string(trim(std::string_view(start, std::size_t(e - start))));
        h.texture_line = line;
      }
      continue;
    }
    if (kw == "format") {
      if (seen_format) return err("second format line");
      if (line != 2) return err("format must be the second header line");
      if (tok.size() != 3 || tok[2] != "1.0") return err("expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii") {
        h.encoding = Encoding::kAscii;
      } else if (tok[1] == "binary_little_endian") {
        h.encoding = Encoding::kLittle;
      } else if (tok[1] == "binary_big_endian") {
        h.encoding = Encoding::kBig;
      } else {
        return err("unknown PLY encoding " + quote(tok[1]));
      }
      seen_format = true;
      continue;
    }
    if (!seen_format) return err("missing format line");
    if (kw == "element") {
      if (tok.size() != 3) return err("expected 'element <name> <count>'");
      Element el;
      el.name = std::string(tok[1]);
      el.line = line;
      if (!parse_number(tok[2].data(), tok[2].data() + tok[2].size(), el.count)) {
        return err("malformed element count " + quote(tok[2]));
      }
      for (const Element& o : h.elements) {
        if (o.name == el.name) return err("element " + quote(el.name) + " declared twice");
      }
      h.elements.push_back(std::move(el));
      continue;
    }
    if (kw == "property") {
      if (h.elements.empty()) return err("property before any element");
      Property p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5) return err("expected 'property list <count type> <type> <name>'");
        p.is_list = true;
        if (!parse_ply_type(tok[2], p.count_type)) return err("unknown type " + quote(tok[2]));
        if (!ply_type_is_integer(p.count_type)) return err("list count type must be an integer");
        if (!parse_ply_type(tok[3], p.type)) return err("unknown type " + quote(tok[3]));
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3) return err("expected 'property <type> <name>'");
        if (!parse_ply_type(tok[1], p.type)) return err("unknown type " + quote(tok[1]));
        p.name = std::string(tok[2]);
      }
      Element& el = h.elements.back();
      for (const Property& o : el.props) {
        if (o.name == p.name) return err("property " + quote(p.name) + " declared twice");
      }
      el.props.push_back(std::move(p));
      continue;
    }
    if (kw == "end_header") {
      if (tok.size() != 1) return err("junk after end_header");
      ended = true;
      continue;
    }
    return err("unknown header keyword " + quote(kw));
  }
  if (!ended) return parse_error(path + ": PLY header has no end_header line");
  for (const Element& el : h.elements) {
    if (el.props.empty() && el.count > 0) {
      return parse_error(
          at_line(path, el.line, "element " + quote(el.name) + " has no properties"));
    }
  }
  h.data_offset = pos;
  return h;
}

/// Reads scalars from the data section; every failure names the position.
class Source {
 public:
  Source(const std::string& path, const char* data, std::size_t size, std::size_t offset,
         Encoding enc, std::uint64_t first_line)
      : path_(path), data_(data), size_(size), pos_(offset), enc_(enc), line_(first_line) {}

  bool binary() const { return enc_ != Encoding::kAscii; }
  std::size_t remaining() const { return size_ - pos_; }

  /// Minimum bytes one value of type t takes (ascii: a digit and a separator).
  std::size_t min_bytes(PlyType t) const { return binary() ? ply_type_size(t) : 2; }

  /// The position prefix for errors at the current value.
  Status error(StatusCode code, const std::string& what) const {
    return error_at(mark(), code, what);
  }
  /// A remembered position (byte offset and line), for errors about a whole list.
  struct Mark {
    std::size_t pos;
    std::uint64_t line;
  };
  Mark mark() const { return {pos_, line_}; }
  Status error_at(Mark m, StatusCode code, const std::string& what) const {
    return Status(code, binary() ? at_byte(path_, m.pos, what) : at_line(path_, m.line, what));
  }

  /// Reads one value; integer types are exact, float32 is parsed as float (exact round trip).
  Status read(PlyType t, double& out, const char* what) {
    return binary() ? read_binary(t, out, what) : read_ascii(t, out, what);
  }

  /// Moves to the next value (ascii: past whitespace and newlines).
  void skip_to_value() {
    if (!binary()) skip_space();
  }

  /// After the last element: nothing but whitespace (ascii) or nothing at all (binary) may follow.
  Status finish() {
    if (binary()) {
      if (pos_ != size_) {
        return error(StatusCode::kParseError,
                     std::to_string(size_ - pos_) + " unexpected bytes after the last element");
      }
      return {};
    }
    skip_space();
    if (pos_ != size_)
      return error(StatusCode::kParseError, "unexpected data after the last element");
    return {};
  }

 private:
  Status truncated(const char* what) const {
    return error(StatusCode::kParseError, std::string("file ends inside ") + what);
  }

  Status read_binary(PlyType t, double& out, const char* what) {
    const std::size_t n = ply_type_size(t);
    if (size_ - pos_ < n) return truncated(what);
    unsigned char b[8];
    std::memcpy(b, data_ + pos_, n);
    const bool file_big = enc_ == Encoding::kBig;
    if (file_big != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    }
    pos_ += n;
    switch (t) {
      case PlyType::kInt8: {
        std::int8_t v;
        std::memcpy(&v, b, 1);
        out = v;
        break;
      }
      case PlyType::kUint8: {
        std::uint8_t v;
        std::memcpy(&v, b, 1);
        out = v;
        break;
      }
      case PlyType::kInt16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        out = v;
        break;
      }
      case PlyType::kUint16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        out = v;
        break;
      }
      case PlyType::kInt32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        out = v;
        break;
      }
      case PlyType::kUint32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        out = v;
        break;
      }
      case PlyType::kFloat32: {
        float v;
        std::memcpy(&v, b, 4);
        out = v;
        break;
      }
      case PlyType::kFloat64: {
        std::memcpy(&out, b, 8);
        break;
      }
    }
    return {};
  }

  void skip_space() {
    while (pos_ < size_) {
      const char c = data_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (!is_blank(c)) {
        break;
      }
      ++pos_;
    }
  }

  Status read_ascii(PlyType t, double& out, const char* what) {
    skip_space();
    if (pos_ >= size_) return truncated(what);
    const char* b = data_ + pos_;
    std::size_t e = pos_;
    while (e < size_ && !is_blank(data_[e]) && data_[e] != '\n') ++e;
    const char* te = data_ + e;
    const std::string_view token(b, std::size_t(te - b));
    if (find_binary_byte(b, te) >= 0) {
      return error(StatusCode::kParseError, "binary data in an ascii PLY");
    }
    bool ok = false;
    if (t == PlyType::kFloat32) {
      float f = 0;
      ok = parse_number(b, te, f);
      out = f;
    } else if (t == PlyType::kFloat64) {
      ok = parse_number(b, te, out);
    } else {
      long long v = 0;
      ok = parse_number(b, te, v);
      long long lo = 0, hi = 0;
      switch (t) {
        case PlyType::kInt8:
          lo = -128;
          hi = 127;
          break;
        case PlyType::kUint8:
          hi = 255;
          break;
        case PlyType::kInt16:
          lo = -32768;
          hi = 32767;
          break;
        case PlyType::kUint16:
          hi = 65535;
          break;
        case PlyType::kInt32:
          lo = -2147483648LL;
          hi = 2147483647LL;
          break;
        default:
          hi = 4294967295LL;
          break;
      }
      if (ok && (v < lo || v > hi)) {
        return error(StatusCode::kParseError, std::string("value ") + quote(token) +
                                                  " out of range for its type in " + what);
      }
      out = double(v);
    }
    if (!ok) {
      return error(StatusCode::kParseError,
                   std::string("malformed number ") + quote(token) + " in " + what);
    }
    pos_ = e;
    return {};
  }

  const std::string& path_;
  const char* data_;
  std::size_t size_;
  std::size_t pos_;
  Encoding enc_;
  std::uint64_t line_;
};

int find_prop(const Element& el, std::string_view name) {
  for (std::size_t i = 0; i < el.props.size(); ++i) {
    if (el.props[i].name == name) return int(i);
  }
  return -1;
}

// Vertex property slots: x y z, nx ny nz, u v.
enum Slot { kX, kY, kZ, kNX, kNY, kNZ, kU, kV, kSlots };

/// The roles the header gives: the vertex and face elements and where their properties go.
struct Layout {
  const Element* vertex = nullptr;
  const Element* face = nullptr;
  std::vector<int> vertex_slot;  ///< per vertex property: its Slot, or -1 (read and dropped)
  bool normals = false;          ///< vertices carry nx ny nz
  bool vertex_uvs = false;       ///< vertices carry a UV pair
  int index_prop = -1;           ///< the face's vertex index list
  int texcoord_prop = -1;        ///< the face's texcoord list, or -1
};

/// Finds the vertex and face elements and checks every declared count against the bytes that
/// follow and the limits, before anything is allocated.
Status check_elements(const std::string& path, const Header& h, const Source& src,
                      const MeshReadLimits& limits, Layout& layout) {
  std::size_t min_total = 0;  // saturating sum of the minimum sizes of all elements
  for (const Element& el : h.elements) {
    std::size_t record = 0;
    for (const Property& p : el.props) record += src.min_bytes(p.is_list ? p.count_type : p.type);
    if (el.count > 0 && el.count > src.remaining() / record + 1) {
      return parse_error(at_line(path, el.line,
                                 "element " + quote(el.name) + " declares " +
                                     std::to_string(el.count) + " records but only " +
                                     std::to_string(src.remaining()) + " bytes of data follow"));
    }
    min_total += std::size_t(el.count) * record;
    if (el.name == "vertex") layout.vertex = &el;
    if (el.name == "face") layout.face = &el;
  }
  // One ascii separator may be missing at the very end of the file.
  if (min_total > src.remaining() + (src.binary() ? 0 : 1)) {
    return parse_error(path + ": the declared elements need at least " + std::to_string(min_total) +
                       " bytes of data, the file has " + std::to_string(src.remaining()));
  }
  const Element* vertex_el = layout.vertex;
  const Element* face_el = layout.face;
  if (!vertex_el) return parse_error(path + ": PLY has no vertex element");
  if (!face_el || face_el->count == 0) {
    return parse_error(at_line(path, face_el ? face_el->line : h.lines, "PLY has no faces"));
  }
  if (vertex_el->count > limits.max_vertices) {
    return limit_exceeded(at_line(path, vertex_el->line,
                                  std::to_string(vertex_el->count) +
                                      " vertices, more than the limit of " +
                                      std::to_string(limits.max_vertices)));
  }
  if (face_el->count > limits.max_triangles) {
    return limit_exceeded(at_line(path, face_el->line,
                                  std::to_string(face_el->count) +
                                      " faces, more than the limit of " +
                                      std::to_string(limits.max_triangles)));
  }
  return {};
}

/// The vertex properties kept: x y z (required), a normal and a UV pair when all are scalars.
Status find_vertex_slots(const std::string& path, Layout& layout) {
  const Element& vertex = *layout.vertex;
  auto scalar = [&](int i) { return i >= 0 && !vertex.props[std::size_t(i)].is_list; };
  layout.vertex_slot.assign(vertex.props.size(), -1);
  for (int s = kX; s <= kZ; ++s) {
    const int i = find_prop(vertex, std::string_view("xyz" + (s - kX), 1));
    if (!scalar(i)) {
      return parse_error(at_line(path, vertex.line, "vertex element needs scalar x, y and z"));
    }
    layout.vertex_slot[std::size_t(i)] = s;
  }
  const int a = find_prop(vertex, "nx"), b = find_prop(vertex, "ny"), c = find_prop(vertex, "nz");
  if (scalar(a) && scalar(b) && scalar(c)) {
    layout.vertex_slot[std::size_t(a)] = kNX;
    layout.vertex_slot[std::size_t(b)] = kNY;
    layout.vertex_slot[std::size_t(c)] = kNZ;
    layout.normals = true;
  }
  static constexpr std::string_view pairs[][2] = {
      {"s", "t"}, {"u", "v"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
  for (const auto& pr : pairs) {
    const int u = find_prop(vertex, pr[0]), v = find_prop(vertex, pr[1]);
    if (scalar(u) && scalar(v)) {
      layout.vertex_slot[std::size_t(u)] = kU;
      layout.vertex_slot[std::size_t(v)] = kV;
      layout.vertex_uvs = true;
      break;
    }
  }
  return {};
}

/// The face lists kept: the vertex indices (required, integers) and the texcoords.
Status find_face_lists(const std::string& path, Layout& layout) {
  const Element& face = *layout.face;
  int idx_prop = find_prop(face, "vertex_indices");
  if (idx_prop < 0) idx_prop = find_prop(face, "vertex_index");
  if (idx_prop < 0) {
    return parse_error(at_line(path, face.line, "face element has no vertex_indices list"));
  }
  if (!face.props[std::size_t(idx_prop)].is_list ||
      !ply_type_is_integer(face.props[std::size_t(idx_prop)].type)) {
    return parse_error(at_line(path, face.line, "vertex_indices must be a list of integers"));
  }
  const int tc_prop = find_prop(face, "texcoord");
  if (tc_prop >= 0 && !face.props[std::size_t(tc_prop)].is_list) {
    return parse_error(at_line(path, face.line, "texcoord must be a list"));
  }
  layout.index_prop = idx_prop;
  layout.texcoord_prop = tc_prop;
  return {};
}

/// Reads the data section element by element into a mesh (faces fanned into triangles).
class MeshBuilder {
 public:
  MeshBuilder(const Layout& layout, const MeshReadLimits& limits)
      : layout_(layout), limits_(limits) {
    mesh_.positions.reserve(std::size_t(layout.vertex->count));
    mesh_.triangles.reserve(std::size_t(layout.face->count));
  }

  Status read_element(Source& src, const Element& el) {
    const bool is_vertex = &el == layout_.vertex;
    const bool is_face = &el == layout_.face;
    const char* what = is_vertex ? "a vertex" : is_face ? "a face" : "an element";
    for (std::uint64_t r = 0; r < el.count; ++r) {
      double slots[kSlots] = {};
      for (std::size_t pi = 0; pi < el.props.size(); ++pi) {
        const Property& p = el.props[pi];
        if (!p.is_list) {
          double v;
          T3DV_RETURN_IF_ERROR(src.read(p.type, v, what));
          if (is_vertex && layout_.vertex_slot[pi] >= 0) slots[layout_.vertex_slot[pi]] = v;
          continue;
        }
        const bool keep_idx = is_face && int(pi) == layout_.index_prop;
        const bool keep_tc = is_face && int(pi) == layout_.texcoord_prop;
        T3DV_RETURN_IF_ERROR(read_list(src, p, r, what,
                                       keep_idx  ? &poly_
                                       : keep_tc ? &tcs_
                                                 : nullptr,
                                       keep_idx));
      }
      if (is_vertex) T3DV_RETURN_IF_ERROR(add_vertex(src, r, slots));
      if (is_face) T3DV_RETURN_IF_ERROR(add_face(src, r));
    }
    return {};
  }

  /// After the data: per-vertex UVs and normals as index triangles, the texture as material.
  Result<Mesh> finish(const std::string& path, const Header& h) {
    if (mesh_.uv_triangles.empty() && layout_.vertex_uvs) {
      mesh_.uvs.resize(vuv_.size() / 2);
      for (std::size_t i = 0; i < mesh_.uvs.size(); ++i)
        mesh_.uvs[i] = Vec2f(vuv_[2 * i], vuv_[2 * i + 1]);
      mesh_.uv_triangles = mesh_.triangles;
    }
    if (layout_.normals) mesh_.normal_triangles = mesh_.triangles;
    if (!h.texture_file.empty()) {
      const fs::path resolved = resolve(parent_dir(path), h.texture_file);
      if (!regular_file_exists(resolved)) {
        return not_found(at_line(path, h.texture_line,
                                 "TextureFile " + quote(h.texture_file) +
                                     " does not exist (looked for " + resolved.string() + ")"));
      }
      std::string name = fs::path(h.texture_file).stem().string();
      if (name.empty()) name = "texture";
      mesh_.materials.push_back(Material{name, h.texture_file, Vec3f(1, 1, 1)});
      mesh_.submeshes.push_back(
          Submesh{0, std::uint32_t(mesh_.triangles.size()), MaterialIndex(0)});
    }
    T3DV_RETURN_IF_ERROR(validate_mesh(mesh_, path).status());
    return std::move(mesh_);
  }

 private:
  /// One list property of record r; its values go to `dst` when kept. A face's index list
  /// (`indices`) has at least 3 entries, each a vertex.
  Status read_list(Source& src, const Property& p, std::uint64_t r, const char* what,
                   std::vector<double>* dst, bool indices) {
    src.skip_to_value();  // so that errors about this list name its line
    const Source::Mark list_at = src.mark();
    double count_d;
    T3DV_RETURN_IF_ERROR(src.read(p.count_type, count_d, what));
    if (count_d < 0) {
      return src.error_at(list_at, StatusCode::kParseError, "negative list length");
    }
    const auto count = std::uint64_t(count_d);
    if (count > 0 && count > src.remaining() / src.min_bytes(p.type) + 1) {
      return src.error_at(
          list_at, StatusCode::kParseError,
          "list of " + std::to_string(count) + " values is longer than the rest of the file");
    }
    if (dst) dst->clear();
    for (std::uint64_t k = 0; k < count; ++k) {
      double v;
      T3DV_RETURN_IF_ERROR(src.read(p.type, v, what));
      if (dst) dst->push_back(v);
    }
    if (!indices) return {};
    if (count < 3) {
      return src.error_at(list_at, StatusCode::kParseError,
                          "face " + std::to_string(r) + " has " + std::to_string(count) +
                              " vertices (at least 3 needed)");
    }
    const std::uint64_t nverts = layout_.vertex->count;
    for (double x : poly_) {
      if (x < 0 || x >= double(nverts)) {
        return src.error_at(list_at, StatusCode::kCorrupt,
                            "face " + std::to_string(r) + " vertex index " +
                                std::to_string(static_cast<long long>(x)) + " out of range (" +
                                std::to_string(nverts) + " vertices)");
      }
    }
    return {};
  }

  Status add_vertex(const Source& src, std::uint64_t r, const double (&slots)[kSlots]) {
    const Vec3f pos(static_cast<float>(slots[kX]), static_cast<float>(slots[kY]),
                    static_cast<float>(slots[kZ]));
    if (!pos.allFinite()) {
      return src.error(StatusCode::kCorrupt,
                       "vertex " + std::to_string(r) + " has a non-finite coordinate");
    }
    mesh_.positions.push_back(pos);
    if (layout_.normals) {
      const Vec3f n(static_cast<float>(slots[kNX]), static_cast<float>(slots[kNY]),
                    static_cast<float>(slots[kNZ]));
      if (!n.allFinite()) {
        return src.error(StatusCode::kCorrupt,
                         "vertex " + std::to_string(r) + " has a non-finite normal");
      }
      mesh_.normals.push_back(n);
    }
    if (layout_.vertex_uvs) {
      if (!std::isfinite(static_cast<float>(slots[kU])) ||
          !std::isfinite(static_cast<float>(slots[kV]))) {
        return src.error(StatusCode::kCorrupt,
                         "vertex " + std::to_string(r) + " has a non-finite UV");
      }
      vuv_.push_back(static_cast<float>(slots[kU]));
      vuv_.push_back(static_cast<float>(slots[kV]));
    }
    return {};
  }

  /// Face r (its lists in poly_ and tcs_), fanned into triangles.
  Status add_face(const Source& src, std::uint64_t r) {
    const std::size_t n = poly_.size();
    if (mesh_.triangles.size() + (n - 2) > limits_.max_triangles) {
      return src.error(StatusCode::kLimitExceeded,
                       "more than " + std::to_string(limits_.max_triangles) + " triangles");
    }
    const int mode = (layout_.texcoord_prop >= 0 && !tcs_.empty()) ? 1 : 0;
    if (face_uv_mode_ >= 0 && mode != face_uv_mode_) {
      return src.error(
          StatusCode::kParseError,
          "face " + std::to_string(r) + " texcoord presence differs from earlier faces");
    }
    face_uv_mode_ = mode;
    if (mode == 1 && tcs_.size() != 2 * n) {
      return src.error(StatusCode::kParseError,
                       "face " + std::to_string(r) + " has " + std::to_string(tcs_.size()) +
                           " texcoord values for " + std::to_string(n) + " corners");
    }
    const auto base = std::uint32_t(mesh_.uvs.size());
    if (mode == 1) {
      for (std::size_t k = 0; k < n; ++k) {
        const Vec2f uv(float(tcs_[2 * k]), float(tcs_[2 * k + 1]));
        if (!uv.allFinite()) {
          return src.error(StatusCode::kCorrupt,
                           "face " + std::to_string(r) + " has a non-finite texcoord");
        }
        mesh_.uvs.push_back(uv);
      }
    }
    for (std::size_t k = 1; k + 1 < n; ++k) {
      mesh_.triangles.push_back(
          {std::uint32_t(poly_[0]), std::uint32_t(poly_[k]), std::uint32_t(poly_[k + 1])});
      if (mode == 1) {
        mesh_.uv_triangles.push_back({base, base + std::uint32_t(k), base + std::uint32_t(k + 1)});
      }
    }
    return {};
  }

  const Layout& layout_;
  const MeshReadLimits& limits_;
  Mesh mesh_;
  std::vector<float> vuv_;          // per-vertex UVs, interleaved
  std::vector<double> poly_, tcs_;  // the current face's index and texcoord lists
  int face_uv_mode_ = -1;           // 1: faces carry texcoords, 0: they do not
};

}  // namespace

Result<Mesh> read_ply(const std::string& path, const MeshReadLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, read_file_bytes(path));
  const char* data = reinterpret_cast<const char*>(bytes.data());
  if (bytes.empty()) return parse_error(at_line(path, 1, "empty file"));
  T3DV_ASSIGN_OR_RETURN(const Header h, parse_header(path, data, bytes.size()));
  Source src(path, data, bytes.size(), h.data_offset, h.encoding, h.lines + 1);
  Layout layout;
  T3DV_RETURN_IF_ERROR(check_elements(path, h, src, limits, layout));
  T3DV_RETURN_IF_ERROR(find_vertex_slots(path, layout));
  T3DV_RETURN_IF_ERROR(find_face_lists(path, layout));
  MeshBuilder builder(layout, limits);
  for (const Element& el : h.elements) T3DV_RETURN_IF_ERROR(builder.read_element(src, el));
  T3DV_RETURN_IF_ERROR(src.finish());
  return builder.finish(path, h);
}

}  // namespace t3dv
