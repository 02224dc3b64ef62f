// The .t3da reader and writer (spec/t3da-format.md): little-endian, bounded, validated.
#include "t3dv/internal/analysis_format.h"

#include <xxhash.h>

#include <cmath>
#include <cstring>

#include "t3dv/internal/byte_codec.h"

namespace t3dv {
namespace {

class Writer {
 public:
  std::vector<std::uint8_t> bytes;
  template <byte_codec::Field T>
  void put(T v) {
    byte_codec::ByteWriter(bytes).put(v);
  }
  void put_vec(const Vec3f& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
  void put_raw(const void* p, std::size_t n) { byte_codec::ByteWriter(bytes).bytes(p, n); }
};

class Reader {
 public:
  Reader(const std::uint8_t* d, std::size_t n, const std::string& name)
      : d_(d), n_(n), name_(name) {}
  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return n_ - pos_; }
  Status error(const std::string& what) const { return parse_error(at_byte(name_, pos_, what)); }
  Status corrupt_at(std::size_t at, const std::string& what) const {
    return corrupt(at_byte(name_, at, what));
  }
  template <byte_codec::Field T>
  bool get(T& v) {
    if (remaining() < sizeof(T)) return false;
    v = byte_codec::load<T>(d_ + pos_);
    pos_ += sizeof(T);
    return true;
  }
  void skip_to(std::size_t at) { pos_ = std::min(at, n_); }
  bool get_vec(Vec3f& v) { return get(v.x()) && get(v.y()) && get(v.z()); }
  bool get_raw(void* p, std::size_t n) {
    if (remaining() < n) return false;
    std::memcpy(p, d_ + pos_, n);
    pos_ += n;
    return true;
  }
  /// Checks that `count` items of `item_bytes` each fit in the remaining bytes.
  bool fits(std::uint64_t count, std::uint64_t item_bytes) const {
    return item_bytes == 0 || count <= remaining() / item_bytes;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  std::string name_;
};

constexpr std::size_t kNodeBytes = 1 + 1 + 2 + 2 + 2 + 4 * 3 + 4 * 4 + 2 * 4 + 4 + 12 + 36 + 12;
constexpr std::size_t kEdgeBytes = 8;
constexpr std::size_t kComponentBytes = 4 + 12 + 4;
constexpr std::uint16_t kNoNode = 0xffff;
constexpr std::uint16_t kNoMu = 0xffff;
constexpr float kMuScale = 65534.0f;

std::uint16_t mu_code(float mu) {
  return std::isnan(mu) ? kNoMu : std::uint16_t(std::lround(std::clamp(mu, 0.0f, 1.0f) * kMuScale));
}
float mu_of_code(std::uint16_t x) {
  return x == kNoMu ? std::numeric_limits<float>::quiet_NaN() : float(x) / kMuScale;
}

void put_frame(Writer& w, const FrameAnalysis& f) {
  const ReebGraph& g = f.graph;
  w.put(f.content_hash);
  w.put(std::uint16_t(f.name.size()));
  w.put_raw(f.name.data(), f.name.size());
  w.put(std::uint8_t(g.levels));
  w.put(std::uint32_t(g.components.size()));
  w.put(std::uint32_t(g.nodes.size()));
  w.put(std::uint32_t(g.edges.size()));
  w.put(std::uint32_t(g.vertex_node.size()));
  w.put(g.kept_area);
  w.put(g.island_area);
  w.put(g.island_count);
  for (std::uint32_t o : g.level_offset) w.put(o);
  for (std::uint32_t o : g.edge_level_offset) w.put(o);
  for (const ReebComponent& c : g.components) {
    w.put(c.area);
    w.put_vec(c.centroid);
    w.put(c.root.value());
  }
  for (const ReebNode& n : g.nodes) {
    w.put(n.level);
    w.put(std::uint8_t(0));
    w.put(n.interval);
    w.put(n.component);
    w.put(std::uint16_t(0));
    w.put(n.parent.value());
    w.put(n.first_child);
    w.put(n.child_count);
    w.put(n.area);
    w.put(n.length);
    w.put(n.mu_min);
    w.put(n.mu_max);
    w.put(n.un);
    w.put(n.dn);
    w.put(n.ue);
    w.put(n.de);
    w.put(n.cord);
    w.put_vec(n.centroid);
    for (const Vec3f& a : n.axes) w.put_vec(a);
    w.put_vec(n.axis_sigma);
  }
  for (const ReebEdge& e : g.edges) {
    w.put(e.a.value());
    w.put(e.b.value());
  }
  const std::uint32_t finest = g.level_offset[std::size_t(g.levels)];
  for (NodeIndex n : g.vertex_node) {
    w.put(n.valid() ? std::uint16_t(n.value() - finest) : kNoNode);
  }
  for (float mu : g.vertex_mu) w.put(mu_code(mu));
}

Status get_frame(Reader& r, FrameAnalysis& f, int levels, const AnalysisReadLimits& limits) {
  const std::size_t start = r.offset();
  auto truncated = [&] { return r.error("frame record truncated"); };
  std::uint16_t name_len = 0;
  if (!r.get(f.content_hash) || !r.get(name_len)) return truncated();
  f.name.resize(name_len);
  if (!r.get_raw(f.name.data(), name_len)) return truncated();
  ReebGraph& g = f.graph;
  std::uint8_t lv = 0;
  std::uint32_t nc = 0, nn = 0, ne = 0, nv = 0;
  if (!r.get(lv) || !r.get(nc) || !r.get(nn) || !r.get(ne) || !r.get(nv)) return truncated();
  if (lv != levels) return r.corrupt_at(start, "frame levels differ from the header's");
  if (nn > limits.max_nodes_per_frame || nv > limits.max_vertices_per_frame || nc > nn) {
    return limit_exceeded("frame exceeds the node or vertex limit");
  }
  g.levels = lv;
  if (!r.get(g.kept_area) || !r.get(g.island_area) || !r.get(g.island_count)) return truncated();
  const std::size_t offsets = std::size_t(lv) + 2;
  if (!r.fits(2 * offsets, 4)) return truncated();
  g.level_offset.resize(offsets);
  g.edge_level_offset.resize(offsets);
  for (auto& o : g.level_offset) r.get(o);
  for (auto& o : g.edge_level_offset) r.get(o);
  if (!r.fits(nc, kComponentBytes)) return truncated();
  g.components.resize(nc);
  for (ReebComponent& c : g.components) {
    std::uint32_t root = 0;
    r.get(c.area);
    r.get_vec(c.centroid);
    r.get(root);
    c.root = NodeIndex(root);
  }
  if (!r.fits(nn, kNodeBytes)) return truncated();
  g.nodes.resize(nn);
  for (ReebNode& n : g.nodes) {
    std::uint8_t pad8 = 0;
    std::uint16_t pad16 = 0;
    std::uint32_t parent = 0;
    r.get(n.level);
    r.get(pad8);
    r.get(n.interval);
    r.get(n.component);
    r.get(pad16);
    r.get(parent);
    n.parent = NodeIndex(parent);
    r.get(n.first_child);
    r.get(n.child_count);
    r.get(n.area);
    r.get(n.length);
    r.get(n.mu_min);
    r.get(n.mu_max);
    r.get(n.un);
    r.get(n.dn);
    r.get(n.ue);
    r.get(n.de);
    r.get(n.cord);
    r.get_vec(n.centroid);
    for (Vec3f& a : n.axes) r.get_vec(a);
    r.get_vec(n.axis_sigma);
  }
  if (!r.fits(ne, kEdgeBytes)) return truncated();
  g.edges.resize(ne);
  for (ReebEdge& e : g.edges) {
    std::uint32_t a = 0, b = 0;
    r.get(a);
    r.get(b);
    e = {NodeIndex(a), NodeIndex(b)};
  }
  if (!r.fits(nv, 4)) return truncated();
  // Offsets must be sane before vertex nodes are made absolute.
  if (g.level_offset.back() != nn || g.level_offset[std::size_t(lv)] > nn) {
    return r.corrupt_at(start, "level offsets do not match the node count");
  }
  const std::uint32_t finest = g.level_offset[std::size_t(lv)];
  g.vertex_node.resize(nv);
  for (NodeIndex& n : g.vertex_node) {
    std::uint16_t x = 0;
    r.get(x);
    n = x == kNoNode ? NodeIndex::invalid() : NodeIndex(finest + x);
  }
  g.vertex_mu.resize(nv);
  for (float& mu : g.vertex_mu) {
    std::uint16_t x = 0;
    r.get(x);
    mu = mu_of_code(x);
  }
  if (!std::isfinite(g.kept_area) || !std::isfinite(g.island_area)) {
    return r.corrupt_at(start, "non-finite area");
  }
  const Status valid = validate_reeb_graph(g);
  if (!valid.ok()) return r.corrupt_at(start, valid.message());
  compute_extrinsic_attributes(g);  // derived, not stored (spec/topology.md §3)
  return {};
}

}  // namespace

std::uint64_t content_hash(const void* data, std::size_t size) {
  return XXH3_64bits(data, size);
}

void round_vertex_mu_to_stored(ReebGraph& graph) {
  for (float& mu : graph.vertex_mu) mu = mu_of_code(mu_code(mu));
}

Result<std::vector<std::uint8_t>> serialize_analysis(const AnalysisFile& file) {
  if (file.levels < kMinReebLevels || file.levels > kMaxReebLevels || !(file.fps > 0)) {
    return invalid_argument("analysis: levels or fps out of range");
  }
  Writer w;
  w.put_raw(kT3daMagic, 4);
  w.put(kT3daVersionMajor);
  w.put(kT3daVersionMinor);
  w.put(std::uint8_t(file.levels));
  w.put(std::uint8_t(0));
  w.put(std::uint16_t(0));
  w.put(std::uint32_t(file.frames.size()));
  w.put(file.fps);
  for (std::size_t i = 0; i < file.frames.size(); ++i) {
    const FrameAnalysis& f = file.frames[i];
    const std::string where = "analysis: frame " + std::to_string(i) + ": ";
    if (f.graph.levels != file.levels) return invalid_argument(where + "levels differ");
    T3DV_RETURN_IF_ERROR(validate_reeb_graph(f.graph).with_context(where));
    if (f.graph.node_count(f.graph.levels) >= kNoNode || f.graph.nodes.size() > 0xfffffff) {
      return limit_exceeded(where + "more than 65,534 finest nodes");
    }
    if (f.name.size() > 0xffff) return invalid_argument(where + "name too long");
    // Each record is preceded by its size so readers can skip or bound it.
    Writer rec;
    put_frame(rec, f);
    w.put(std::uint32_t(rec.bytes.size()));
    w.put_raw(rec.bytes.data(), rec.bytes.size());
  }
  const std::uint64_t sum = XXH3_64bits(w.bytes.data(), w.bytes.size());
  w.put_raw(kT3daTrailerMagic, 4);
  w.put(sum);
  return std::move(w.bytes);
}

Result<AnalysisFile> parse_analysis(const std::uint8_t* data, std::size_t size,
                                    const std::string& name, const AnalysisReadLimits& limits) {
  if (size > limits.max_file_bytes) return limit_exceeded(name + ": file exceeds the size limit");
  constexpr std::size_t kHeader = 4 + 2 + 2 + 1 + 1 + 2 + 4 + 8;
  constexpr std::size_t kTrailer = 12;
  if (size < 4 || std::memcmp(data, kT3daMagic, 4) != 0) {
    return parse_error(at_byte(name, 0, "not a .t3da file (bad magic)"));
  }
  if (size < kHeader + kTrailer) return parse_error(at_byte(name, 0, "file truncated"));
  Reader head(data, size, name);
  std::uint8_t magic[4];
  std::uint16_t major = 0, minor = 0, reserved16 = 0;
  std::uint8_t levels = 0, reserved8 = 0;
  std::uint32_t frames = 0;
  AnalysisFile file;
  head.get_raw(magic, 4);
  head.get(major);
  head.get(minor);
  head.get(levels);
  head.get(reserved8);
  head.get(reserved16);
  head.get(frames);
  head.get(file.fps);
  if (major != kT3daVersionMajor) {
    return unsupported(at_byte(
        name, 4,
        "version " + std::to_string(major) + "." + std::to_string(minor) + " is not supported"));
  }
  // Trailer: magic and the checksum of everything before it.
  const std::uint8_t* trailer = data + size - kTrailer;
  if (std::memcmp(trailer, kT3daTrailerMagic, 4) != 0) {
    return parse_error(at_byte(name, size - kTrailer, "missing trailer (file truncated?)"));
  }
  const std::uint64_t stored = byte_codec::load_u64(trailer + 4);
  if (XXH3_64bits(data, size - kTrailer) != stored) {
    return corrupt(at_byte(name, size - kTrailer, "checksum mismatch: the file is damaged"));
  }
  if (levels < kMinReebLevels || levels > kMaxReebLevels) {
    return corrupt(at_byte(name, 8, "levels " + std::to_string(levels) + " out of range"));
  }
  if (!(file.fps > 0 && file.fps <= 1000)) return corrupt(at_byte(name, 16, "fps out of range"));
  if (frames > limits.max_frames) return limit_exceeded(name + ": too many frames");
  file.levels = levels;
  Reader r(data, size - kTrailer, name);
  std::uint8_t skip[kHeader];
  r.get_raw(skip, kHeader);
  // A frame record is at least 4 bytes of size: bound the allocation by the bytes present.
  // Bound the allocation by the bytes present (a record is at least kMinRecordBytes + 4).
  constexpr std::size_t kMinRecordBytes = 8 + 2 + 1 + 16 + 20 + 24;
  if (!r.fits(frames, kMinRecordBytes + 4)) {
    return parse_error(at_byte(name, 12, "frame count exceeds the file"));
  }
  file.frames.reserve(frames);
  for (std::uint32_t i = 0; i < frames; ++i) {
    std::uint32_t bytes = 0;
    const std::size_t at = r.offset();
    if (!r.get(bytes) || bytes > r.remaining()) {
      return parse_error(at_byte(name, at, "frame " + std::to_string(i) + " record truncated"));
    }
    Reader fr(data + r.offset(), bytes, "record");
    file.frames.emplace_back();
    const Status s = get_frame(fr, file.frames.back(), levels, limits);
    if (!s.ok())
      return Status(s.code(), name + ": frame " + std::to_string(i) + " (record at byte " +
                                  std::to_string(at) + "): " + s.message());
    if (fr.remaining() != 0) {
      return corrupt(
          at_byte(name, at, "frame " + std::to_string(i) + " record has trailing bytes"));
    }
    r.skip_to(at + 4 + bytes);
  }
  if (r.remaining() != 0) return corrupt(at_byte(name, r.offset(), "bytes after the last frame"));
  return file;
}

}  // namespace t3dv
