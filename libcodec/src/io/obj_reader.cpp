// OBJ + MTL reader.
//
// Hand-written rather than tinyobjloader (which the project links for other uses): the format
// contract here is strict — every malformed number, bad or zero index, forward reference,
// non-finite coordinate, unknown statement or binary byte is an error naming file and line —
// and tinyobjloader silently accepts most of those (it parses "1x" as 1, maps bad indices to
// 0, reads garbage as an empty mesh, and reports no line numbers). Checking its output after
// the fact cannot recover the line. The parser runs once over the whole file held in memory,
// using std::from_chars (exact, locale-free), which is also faster than tinyobjloader's
// per-line std::getline path: see bench/bench_io.cpp for the measured figures.
//
// Submeshes: one submesh per run of consecutive faces drawn with the same material (faces are
// not reordered). Faces before the first `usemtl` form a submesh without material, emitted only
// when the file uses `usemtl` at all; a file without `usemtl` has no submeshes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace io_detail;

/// Splits a buffer into lines, rejecting binary bytes; tracks the 1-based line number.
class LineScanner {
 public:
  LineScanner(const char* data, std::size_t size) : p_(data), end_(data + size) {}
  /// Next line [begin, end) without the newline; false at the end of the buffer.
  bool next(const char*& begin, const char*& end) {
    if (p_ >= end_) return false;
    ++line_;
    const void* nl = std::memchr(p_, '\n', std::size_t(end_ - p_));
    begin = p_;
    end = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? end + 1 : end_;
    return true;
  }
  std::uint64_t line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  std::uint64_t line_ = 0;
};

std::string binary_message(const char* begin, std::ptrdiff_t at) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", unsigned(static_cast<unsigned char>(begin[at])));
  return std::string("binary data (byte ") + hex + ") in a text file";
}

/// Parses up to `max` whitespace-separated floats of [p, end) into out; returns how many, or
/// -1 with `bad` set to the offending token.
int parse_floats(const char* p, const char* end, float* out, int max, std::string_view& bad) {
  int n = 0;
  p = skip_blanks(p, end);
  while (p < end) {
    const char* te = token_end(p, end);
    if (n == max || !parse_number(p, te, out[n])) {
      bad = std::string_view(p, std::size_t(te - p));
      return -1;
    }
    ++n;
    p = skip_blanks(te, end);
  }
  return n;
}

/// Options of map_* statements and how many arguments each takes (at most; numeric ones).
int map_option_arguments(std::string_view opt) {
  if (opt == "-blendu" || opt == "-blendv" || opt == "-bm" || opt == "-boost" || opt == "-cc" ||
      opt == "-clamp" || opt == "-imfchan" || opt == "-texres" || opt == "-type")
    return 1;
  if (opt == "-mm") return 2;
  if (opt == "-o" || opt == "-s" || opt == "-t") return 3;
  return -1;
}

/// The file name of a `map_Kd [options] file` statement (the rest after the options, so file
/// names may contain spaces); empty on a malformed option list.
std::string_view map_file_name(const char* p, const char* end, std::string& err) {
  p = skip_blanks(p, end);
  while (p < end && *p == '-') {
    const char* te = token_end(p, end);
    const std::string_view opt(p, std::size_t(te - p));
    const int nargs = map_option_arguments(opt);
    if (nargs < 0) {
      err = "unknown map option " + quote(opt);
      return {};
    }
    p = skip_blanks(te, end);
    // First argument is mandatory; further ones (for -o/-s/-t/-mm) only when numeric.
    for (int a = 0; a < nargs && p < end; ++a) {
      const char* ae = token_end(p, end);
      float f;
      const bool numeric = parse_number(p, ae, f);
      if (a > 0 && !numeric) break;
      p = skip_blanks(ae, end);
    }
  }
  return trim(std::string_view(p, std::size_t(end - p)));
}

struct MaterialTable {
  std::vector<Material> materials;
  std::unordered_map<std::string, std::uint32_t> by_name;
};

/// Reads one MTL file into `table`. Texture paths are checked to exist (relative to the MTL's
/// directory) and stored relative to the OBJ's directory, which is the Mesh convention; when
/// the MTL lies beside the OBJ (the usual case) that is exactly the path as written.
Status read_mtl(const std::string& mtl_path, const fs::path& obj_dir, MaterialTable& table) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, read_file_bytes(mtl_path));
  const char* data = reinterpret_cast<const char*>(bytes.data());
  const fs::path mtl_dir = parent_dir(mtl_path);
  const bool same_dir =
      fs::path(mtl_dir).lexically_normal() == fs::path(obj_dir).lexically_normal();
  LineScanner lines(data, bytes.size());
  const char* b;
  const char* e;
  Material* current = nullptr;
  while (lines.next(b, e)) {
    const auto line = lines.line();
    if (const auto at = find_binary_byte(b, e); at >= 0) {
      return parse_error(at_line(mtl_path, line, binary_message(b, at)));
    }
    const char* q = skip_blanks(b, e);
    if (q == e || *q == '#') continue;
    const char* ke = token_end(q, e);
    const std::string_view kw(q, std::size_t(ke - q));
    if (kw == "newmtl") {
      const std::string name(trim(std::string_view(ke, std::size_t(e - ke))));
      if (name.empty()) return parse_error(at_line(mtl_path, line, "newmtl without a name"));
      if (table.by_name.count(name)) {
        return parse_error(at_line(mtl_path, line, "material " + quote(name) + " defined twice"));
      }
      table.by_name.emplace(name, std::uint32_t(table.materials.size()));
      table.materials.push_back(Material{name, "", Vec3f(1, 1, 1)});
      current = &table.materials.back();
      continue;
    }
    if (kw != "Kd" && kw != "map_Kd") continue;  // other material statements do not matter here
    if (!current) {
      return parse_error(at_line(mtl_path, line, std::string(kw) + " before any newmtl"));
    }
    if (kw == "Kd") {
      const char* a = skip_blanks(ke, e);
      if (std::string_view(a, std::size_t(e - a)).starts_with("spectral") ||
          std::string_view(a, std::size_t(e - a)).starts_with("xyz")) {
        return unsupported(at_line(mtl_path, line, "Kd spectral/xyz colours are not supported"));
      }
      float c[3];
      std::string_view bad;
      const int n = parse_floats(ke, e, c, 3, bad);
      if (n < 0) return parse_error(at_line(mtl_path, line, "malformed Kd value " + quote(bad)));
      if (n != 1 && n != 3) {
        return parse_error(at_line(mtl_path, line, "Kd needs 1 or 3 numbers"));
      }
      if (n == 1) c[1] = c[2] = c[0];
      for (float v : c) {
        if (!std::isfinite(v)) return corrupt(at_line(mtl_path, line, "non-finite Kd value"));
      }
      current->diffuse = Vec3f(c[0], c[1], c[2]);
      continue;
    }
    std::string err;
    const std::string file(map_file_name(ke, e, err));
    if (!err.empty()) return parse_error(at_line(mtl_path, line, err));
    if (file.empty()) return parse_error(at_line(mtl_path, line, "map_Kd without a file name"));
    const fs::path resolved = resolve(mtl_dir, file);
    if (!regular_file_exists(resolved)) {
      return not_found(at_line(mtl_path, line,
                               "map_Kd texture " + quote(file) + " does not exist (looked for " +
                                   resolved.string() + ")"));
    }
    current->texture = (same_dir || fs::path(file).is_absolute())
                           ? file
                           : resolved.lexically_relative(obj_dir).string();
  }
  return {};
}

/// Where a face corner points: position, uv, normal (-1 = absent).
struct Corner {
  std::int64_t v = -1, vt = -1, vn = -1;
};

/// Resolves a 1-based or negative (relative) OBJ index against `count` defined elements.
bool resolve_index(const char* p, const char* end, std::size_t count, std::int64_t& out,
                   std::string& err) {
  long long raw;
  if (!parse_number(p, end, raw)) {
    err = "malformed index " + quote(std::string_view(p, std::size_t(end - p)));
    return false;
  }
  if (raw == 0) {
    err = "index 0 (OBJ indices start at 1)";
    return false;
  }
  const long long n = static_cast<long long>(count);
  const long long idx = raw > 0 ? raw - 1 : n + raw;
  if (idx < 0 || idx >= n) {
    err = "index " + std::to_string(raw) + " out of range (" + std::to_string(count) +
          " defined so far)";
    return false;
  }
  out = idx;
  return true;
}

bool is_free_form(std::string_view kw) {
  static constexpr std::string_view k[] = {"vp",    "cstype", "deg",  "bmat",  "step", "curv",
                                           "curv2", "surf",   "parm", "trim",  "hole", "scrv",
                                           "sp",    "end",    "con",  "ctech", "stech"};
  for (auto s : k) {
    if (kw == s) return true;
  }
  return false;
}

bool is_ignored_statement(std::string_view kw) {
  // Grouping, smoothing, display attributes, and point/line elements (not part of a surface).
  static constexpr std::string_view k[] = {"o",          "g",         "s",        "mg",       "l",
                                           "p",          "bevel",     "c_interp", "d_interp", "lod",
                                           "shadow_obj", "trace_obj", "usemap",   "maplib"};
  for (auto s : k) {
    if (kw == s) return true;
  }
  return false;
}

/// The OBJ statements' parser: one method per statement, over the mesh being built. Every
/// method reads the current line [ke, e) after its keyword; errors name the file and line.
class ObjParser {
 public:
  ObjParser(const std::string& path, std::size_t file_bytes, const MeshReadLimits& limits)
      : path_(path), obj_dir_(parent_dir(path)), limits_(limits) {
    // Rough capacity guesses (a vertex line is >= ~20 bytes) avoid most regrowth.
    mesh_.positions.reserve(std::min<std::size_t>(file_bytes / 64, limits.max_vertices));
    mesh_.triangles.reserve(std::min<std::size_t>(file_bytes / 48, limits.max_triangles));
  }

  /// One statement `kw` of line `line`, its arguments in [ke, e).
  Status statement(std::uint64_t line, std::string_view kw, const char* ke, const char* e) {
    line_ = line;
    if (kw == "v") return vertex(ke, e);
    if (kw == "vt") return texcoord(ke, e);
    if (kw == "vn") return normal(ke, e);
    if (kw == "f") return face(ke, e);
    if (kw == "usemtl") return usemtl(ke, e);
    if (kw == "mtllib") return mtllib(ke, e);
    if (is_free_form(kw)) {
      return unsupported(at("free-form geometry (" + std::string(kw) + ") is not supported"));
    }
    if (!is_ignored_statement(kw)) return parse_error(at("unknown statement " + quote(kw)));
    return {};
  }

  /// After the last line (`lines` of them): the submeshes and materials, validated.
  Result<Mesh> finish(std::uint64_t lines) {
    if (mesh_.triangles.empty()) {
      return parse_error(
          at_line(path_, std::max<std::uint64_t>(lines, 1), "no faces (end of file)"));
    }
    if (!used_mtl_) mesh_.submeshes.clear();
    mesh_.materials = std::move(table_.materials);
    T3DV_RETURN_IF_ERROR(validate_mesh(mesh_, path_).status());
    return std::move(mesh_);
  }

 private:
  std::string at(const std::string& what) const { return at_line(path_, line_, what); }

  Status vertex(const char* ke, const char* e) {
    std::string_view bad;
    float c[7];
    const int n = parse_floats(ke, e, c, 7, bad);
    if (n < 0) return parse_error(at("malformed vertex value " + quote(bad)));
    if (n != 3 && n != 4 && n != 6 && n != 7) {
      return parse_error(at("a vertex needs x y z [w] or x y z r g b"));
    }
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
      return corrupt(at("non-finite vertex coordinate"));
    }
    if (mesh_.positions.size() >= limits_.max_vertices) {
      return limit_exceeded(at("more than " + std::to_string(limits_.max_vertices) + " vertices"));
    }
    mesh_.positions.emplace_back(c[0], c[1], c[2]);
    return {};
  }

  Status texcoord(const char* ke, const char* e) {
    std::string_view bad;
    float c[3] = {0, 0, 0};
    const int n = parse_floats(ke, e, c, 3, bad);
    if (n < 0) return parse_error(at("malformed texture coordinate " + quote(bad)));
    if (n < 1) return parse_error(at("vt needs u [v [w]]"));
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
      return corrupt(at("non-finite texture coordinate"));
    }
    if (mesh_.uvs.size() >= limits_.max_vertices) {
      return limit_exceeded(at("too many texture coordinates"));
    }
    mesh_.uvs.emplace_back(c[0], c[1]);
    return {};
  }

  Status normal(const char* ke, const char* e) {
    std::string_view bad;
    float c[3];
    const int n = parse_floats(ke, e, c, 3, bad);
    if (n < 0) return parse_error(at("malformed normal value " + quote(bad)));
    if (n != 3) return parse_error(at("vn needs x y z"));
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
      return corrupt(at("non-finite normal"));
    }
    if (mesh_.normals.size() >= limits_.max_vertices) {
      return limit_exceeded(at("too many normals"));
    }
    mesh_.normals.emplace_back(c[0], c[1], c[2]);
    return {};
  }

  /// An index that does not resolve: out of range is corrupt data, anything else bad syntax.
  Status bad_index(const char* what, const std::string& err) const {
    return (err.find("out of range") != std::string::npos ? corrupt : parse_error)(
        at(std::string(what) + " " + err));
  }

  /// One face corner [t, te): v, v/vt, v//vn or v/vt/vn; `form` gets its bits (1: vt, 2: vn).
  Status corner(const char* t, const char* te, Corner& c, int& form) const {
    std::string err;
    const char* s1 = static_cast<const char*>(std::memchr(t, '/', std::size_t(te - t)));
    const char* v_end = s1 ? s1 : te;
    form = 0;
    if (!resolve_index(t, v_end, mesh_.positions.size(), c.v, err)) return bad_index("vertex", err);
    if (!s1) return {};
    const char* s2 = static_cast<const char*>(std::memchr(s1 + 1, '/', std::size_t(te - s1 - 1)));
    const char* vt_end = s2 ? s2 : te;
    if (vt_end > s1 + 1) {
      if (!resolve_index(s1 + 1, vt_end, mesh_.uvs.size(), c.vt, err)) {
        return bad_index("texture coordinate", err);
      }
      form |= 1;
    } else if (!s2) {
      return parse_error(
          at("empty texture coordinate index in " + quote(std::string_view(t, te - t))));
    }
    if (s2) {
      if (!resolve_index(s2 + 1, te, mesh_.normals.size(), c.vn, err)) {
        return bad_index("normal", err);
      }
      form |= 2;
    }
    return {};
  }

  Status face(const char* ke, const char* e) {
    corners_.clear();
    int form = -1;
    for (const char* t = skip_blanks(ke, e); t < e;) {
      const char* te = token_end(t, e);
      Corner c;
      int this_form = 0;
      T3DV_RETURN_IF_ERROR(corner(t, te, c, this_form));
      if (form >= 0 && this_form != form) {
        return parse_error(at("face corners mix v, v/vt, v//vn, v/vt/vn forms"));
      }
      form = this_form;
      corners_.push_back(c);
      t = skip_blanks(te, e);
    }
    if (corners_.size() < 3) {
      return parse_error(
          at("a face needs at least 3 corners, has " + std::to_string(corners_.size())));
    }
    if (face_form_ >= 0 && form != face_form_) {
      return parse_error(
          at("face has different attributes (texture coordinates / normals) than earlier faces"));
    }
    face_form_ = form;
    const std::size_t ntri = corners_.size() - 2;
    if (mesh_.triangles.size() + ntri > limits_.max_triangles) {
      return limit_exceeded(
          at("more than " + std::to_string(limits_.max_triangles) + " triangles"));
    }
    if (used_mtl_ &&
        (mesh_.submeshes.empty() || mesh_.submeshes.back().material != current_material_)) {
      mesh_.submeshes.push_back(
          Submesh{std::uint32_t(mesh_.triangles.size()), 0, current_material_});
    } else if (!used_mtl_ && mesh_.submeshes.empty()) {
      // Faces before any usemtl: kept as a material-less submesh if usemtl appears later.
      mesh_.submeshes.push_back(Submesh{0, 0, MaterialIndex::invalid()});
    }
    mesh_.submeshes.back().triangle_count += std::uint32_t(ntri);
    for (std::size_t i = 1; i + 1 < corners_.size(); ++i) {
      const Corner& c0 = corners_[0];
      const Corner& c1 = corners_[i];
      const Corner& c2 = corners_[i + 1];
      mesh_.triangles.push_back({std::uint32_t(c0.v), std::uint32_t(c1.v), std::uint32_t(c2.v)});
      if (form & 1) {
        mesh_.uv_triangles.push_back(
            {std::uint32_t(c0.vt), std::uint32_t(c1.vt), std::uint32_t(c2.vt)});
      }
      if (form & 2) {
        mesh_.normal_triangles.push_back(
            {std::uint32_t(c0.vn), std::uint32_t(c1.vn), std::uint32_t(c2.vn)});
      }
    }
    return {};
  }

  Status usemtl(const char* ke, const char* e) {
    const std::string name(trim(std::string_view(ke, std::size_t(e - ke))));
    if (name.empty()) return parse_error(at("usemtl without a name"));
    const auto it = table_.by_name.find(name);
    if (it == table_.by_name.end()) {
      return parse_error(
          at("usemtl " + quote(name) + ": material not defined by an earlier mtllib"));
    }
    used_mtl_ = true;
    current_material_ = MaterialIndex(it->second);
    return {};
  }

  Status mtllib(const char* ke, const char* e) {
    const std::string rest(trim(std::string_view(ke, std::size_t(e - ke))));
    if (rest.empty()) return parse_error(at("mtllib without a file name"));
    // Several libraries may be listed; a single name containing spaces is tried first.
    std::vector<std::string> names;
    if (regular_file_exists(resolve(obj_dir_, rest))) {
      names.push_back(rest);
    } else {
      for (const char* t = skip_blanks(ke, e); t < e;) {
        const char* te = token_end(t, e);
        names.emplace_back(t, te);
        t = skip_blanks(te, e);
      }
    }
    for (const std::string& name : names) {
      const std::string mtl = resolve(obj_dir_, name).string();
      if (!regular_file_exists(mtl)) {
        return not_found(at("mtllib " + quote(name) + " does not exist (looked for " + mtl + ")"));
      }
      // Exporters often repeat the same mtllib; read each library once.
      if (!loaded_mtls_.insert(fs::path(mtl).lexically_normal().string()).second) continue;
      T3DV_RETURN_IF_ERROR(read_mtl(mtl, obj_dir_, table_));
    }
    return {};
  }

  const std::string& path_;
  const fs::path obj_dir_;
  const MeshReadLimits& limits_;
  std::uint64_t line_ = 0;
  Mesh mesh_;
  MaterialTable table_;
  std::unordered_set<std::string> loaded_mtls_;
  bool used_mtl_ = false;
  MaterialIndex current_material_ = MaterialIndex::invalid();
  int face_form_ = -1;  // bit 0: vt, bit 1: vn; -1 before the first face
  std::vector<Corner> corners_;
};

}  // namespace

Result<Mesh> read_obj(const std::string& path, const MeshReadLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, read_file_bytes(path));
  const char* data = reinterpret_cast<const char*>(bytes.data());
  ObjParser parser(path, bytes.size(), limits);
  // One fast pass over the whole file; the per-line search only runs when it finds something.
  const bool check_lines = has_binary_byte(data, data + bytes.size());
  LineScanner lines(data, bytes.size());
  const char* b;
  const char* e;
  while (lines.next(b, e)) {
    const auto line = lines.line();
    if (const auto at = check_lines ? find_binary_byte(b, e) : -1; at >= 0) {
      return parse_error(at_line(path, line, binary_message(b, at)));
    }
    const char* q = skip_blanks(b, e);
    if (q == e || *q == '#') continue;
    const char* ke = token_end(q, e);
    T3DV_RETURN_IF_ERROR(parser.statement(line, std::string_view(q, std::size_t(ke - q)), ke, e));
  }
  return parser.finish(lines.line());
}

}  // namespace t3dv
