// Leader descriptors (spec/dictionary.md "Leader descriptor"): the SIM-relevant part of an aMRG
// in a compact, column-wise layout (varints for the structure and the topological counts, raw
// float32 columns for the attributes, so that SIM on a parsed descriptor is bit-identical),
// zstd-compressed when that is smaller.
#include <zstd.h>

#include <array>
#include <cstring>
#include <string>

#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/reeb_descriptor.h"

namespace t3dv {
namespace {

constexpr std::size_t kHeaderBytes = 12;
constexpr std::uint8_t kCodecRaw = 0;
constexpr std::uint8_t kCodecZstd = 1;
constexpr int kZstdLevel = 19;
constexpr int kMaxVarintBytes = 10;  // 64 bits, seven a byte

/// Bounded little-endian reader over the body; errors name the byte offset within `base`.
class Reader {
 public:
  Reader(std::span<const std::uint8_t> b, std::size_t base) : b_(b), base_(base) {}
  std::size_t remaining() const { return b_.size() - at_; }
  bool done() const { return at_ == b_.size(); }
  Status error(const std::string& what) const {
    return parse_error("leader descriptor: byte " + std::to_string(base_ + at_) + ": " + what);
  }
  Result<std::uint64_t> varint(std::uint64_t max) {
    std::uint64_t v = 0;
    switch (byte_codec::read_varint(b_, at_, kMaxVarintBytes, v)) {
      case byte_codec::VarintRead::kTruncated:
        return error("truncated varint");
      case byte_codec::VarintRead::kTooLong:
        return error("varint longer than 64 bits");
      case byte_codec::VarintRead::kOk:
        break;
    }
    if (v > max) {
      --at_;  // the offset of the varint's last byte
      return corrupt("leader descriptor: byte " + std::to_string(base_ + at_) + ": value " +
                     std::to_string(v) + " out of range (max " + std::to_string(max) + ")");
    }
    return v;
  }
  Result<float> f32() {
    if (remaining() < 4) return error("truncated float");
    const float f = byte_codec::load_f32(b_.data() + at_);
    at_ += 4;
    return f;
  }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t base_;
  std::size_t at_ = 0;
};

/// Checks that `g` is in the order the layout derives (see the header) and fits its fields.
Status check_canonical(const ReebGraph& g) {
  const int R = g.levels;
  for (std::size_t c = 0; c < g.components.size(); ++c) {
    if (g.nodes[c].component != c) {
      return invalid_argument("leader descriptor: level-0 node " + std::to_string(c) +
                              " is not the root of component " + std::to_string(c));
    }
  }
  for (int r = 0; r < R; ++r) {
    std::uint32_t next = g.level_offset[std::size_t(r) + 1];
    for (std::uint32_t i = g.level_offset[std::size_t(r)]; i < g.level_offset[std::size_t(r) + 1];
         ++i) {
      const ReebNode& n = g.nodes[i];
      if (n.child_count > 0 && n.first_child != next) {
        return invalid_argument("leader descriptor: node " + std::to_string(i) +
                                ": children are not laid out in parent order");
      }
      next += n.child_count;
    }
  }
  return {};
}

}  // namespace

Result<std::vector<std::uint8_t>> serialize_reeb_descriptor(const ReebGraph& g) {
  if (Status s = validate_reeb_graph(g); !s.ok()) {
    return invalid_argument("leader descriptor: " + s.message());
  }
  T3DV_RETURN_IF_ERROR(check_canonical(g));
  const int R = g.levels;
  std::vector<std::uint8_t> body;
  body.reserve(g.nodes.size() * 34 + 64);
  byte_codec::ByteWriter w(body);
  w.varint(g.components.size());
  for (const ReebComponent& c : g.components) w.f32(c.area);
  for (int r = 0; r <= R; ++r) w.varint(g.node_count(r));
  // Structure column: child count and the interval's low bit (the rest is the parent's).
  for (const ReebNode& n : g.nodes) {
    const std::uint64_t bit = n.level == 0 ? 0 : (n.interval & 1u);
    w.varint((std::uint64_t(n.child_count) << 1) | bit);
  }
  for (const ReebNode& n : g.nodes) w.varint(n.un);
  for (const ReebNode& n : g.nodes) w.varint(n.dn);
  for (const ReebNode& n : g.nodes) w.varint(n.ue);
  for (const ReebNode& n : g.nodes) w.varint(n.de);
  for (const ReebNode& n : g.nodes) w.f32(n.area);
  for (const ReebNode& n : g.nodes) w.f32(n.length);
  for (const ReebNode& n : g.nodes) w.f32(n.mu_min);
  for (const ReebNode& n : g.nodes) w.f32(n.mu_max);
  for (const ReebNode& n : g.nodes) w.f32(n.cord);
  for (const ReebNode& n : g.nodes) w.f32(n.axial);
  for (const ReebNode& n : g.nodes) w.f32(n.radial);

  std::vector<std::uint8_t> out = {std::uint8_t(kReebDescriptorMagic[0]),
                                   std::uint8_t(kReebDescriptorMagic[1]),
                                   std::uint8_t(kReebDescriptorMagic[2]),
                                   std::uint8_t(kReebDescriptorMagic[3]),
                                   kReebDescriptorVersion,
                                   std::uint8_t(R),
                                   kCodecRaw,
                                   0};
  byte_codec::ByteWriter(out).u32(std::uint32_t(body.size()));
  std::vector<std::uint8_t> packed(ZSTD_compressBound(body.size()));
  const std::size_t z =
      ZSTD_compress(packed.data(), packed.size(), body.data(), body.size(), kZstdLevel);
  if (!ZSTD_isError(z) && z < body.size()) {
    out[6] = kCodecZstd;
    out.insert(out.end(), packed.begin(), packed.begin() + std::ptrdiff_t(z));
  } else {
    out.insert(out.end(), body.begin(), body.end());
  }
  return out;
}

Result<ReebGraph> parse_reeb_descriptor(std::span<const std::uint8_t> bytes,
                                        const ReebDescriptorLimits& limits) {
  auto perr = [](std::size_t at, const std::string& what) {
    return parse_error("leader descriptor: byte " + std::to_string(at) + ": " + what);
  };
  if (bytes.size() < kHeaderBytes) {
    return perr(0, "truncated header (" + std::to_string(bytes.size()) + " bytes, need " +
                       std::to_string(kHeaderBytes) + ")");
  }
  if (std::memcmp(bytes.data(), kReebDescriptorMagic, 4) != 0) return perr(0, "bad magic");
  if (bytes[4] != kReebDescriptorVersion) {
    return unsupported("leader descriptor: version " + std::to_string(bytes[4]) +
                       " is not supported (this reader knows version " +
                       std::to_string(kReebDescriptorVersion) + ")");
  }
  const int R = bytes[5];
  if (R < kMinReebLevels || R > kMaxReebLevels) {
    return corrupt("leader descriptor: byte 5: levels " + std::to_string(R) + " out of range");
  }
  const std::uint8_t codec = bytes[6];
  if (codec != kCodecRaw && codec != kCodecZstd) {
    return unsupported("leader descriptor: byte 6: unknown codec " + std::to_string(codec));
  }
  if (bytes[7] != 0) return corrupt("leader descriptor: byte 7: reserved byte is not 0");
  const std::uint32_t body_bytes = byte_codec::load_u32(bytes.data() + 8);
  if (body_bytes > limits.max_body_bytes) {
    return limit_exceeded("leader descriptor: body of " + std::to_string(body_bytes) +
                          " bytes exceeds the limit of " + std::to_string(limits.max_body_bytes));
  }
  const auto rest = bytes.subspan(kHeaderBytes);
  std::vector<std::uint8_t> unpacked;
  std::span<const std::uint8_t> body;
  if (codec == kCodecRaw) {
    if (rest.size() != body_bytes) {
      return perr(kHeaderBytes, "body of " + std::to_string(rest.size()) + " bytes, header says " +
                                    std::to_string(body_bytes));
    }
    body = rest;
  } else {
    const unsigned long long declared = ZSTD_getFrameContentSize(rest.data(), rest.size());
    if (declared == ZSTD_CONTENTSIZE_ERROR || declared == ZSTD_CONTENTSIZE_UNKNOWN) {
      return perr(kHeaderBytes, "not a zstd frame with a content size");
    }
    if (declared != body_bytes) {
      return perr(kHeaderBytes, "zstd content size " + std::to_string(declared) +
                                    " differs from the header's " + std::to_string(body_bytes));
    }
    const std::size_t frame = ZSTD_findFrameCompressedSize(rest.data(), rest.size());
    if (ZSTD_isError(frame) || frame != rest.size()) {
      return perr(kHeaderBytes, "truncated zstd frame or trailing bytes");
    }
    unpacked.resize(body_bytes);
    const std::size_t got =
        ZSTD_decompress(unpacked.data(), unpacked.size(), rest.data(), rest.size());
    if (ZSTD_isError(got) || got != body_bytes) {
      return perr(kHeaderBytes, std::string("zstd: ") +
                                    (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short frame"));
    }
    body = unpacked;
  }
  // Offsets in messages are into the (uncompressed) body when compressed.
  Reader in(body, codec == kCodecRaw ? kHeaderBytes : 0);
  ReebGraph g;
  g.levels = R;
  T3DV_ASSIGN_OR_RETURN(std::uint64_t C, in.varint(limits.max_components));
  if (C * 4 > in.remaining()) return in.error("component count exceeds the remaining bytes");
  g.components.resize(C);
  for (std::uint64_t c = 0; c < C; ++c) {
    T3DV_ASSIGN_OR_RETURN(g.components[c].area, in.f32());
    g.components[c].root = NodeIndex(std::uint32_t(c));
  }
  g.level_offset.assign(std::size_t(R) + 2, 0);
  std::uint64_t total = 0;
  for (int r = 0; r <= R; ++r) {
    T3DV_ASSIGN_OR_RETURN(std::uint64_t n, in.varint(limits.max_nodes));
    if (r == 0 && n != C) {
      return corrupt("leader descriptor: level 0 has " + std::to_string(n) + " nodes for " +
                     std::to_string(C) + " components");
    }
    total += n;
    if (total > limits.max_nodes) {
      return limit_exceeded("leader descriptor: more than " + std::to_string(limits.max_nodes) +
                            " nodes");
    }
    g.level_offset[std::size_t(r) + 1] = std::uint32_t(total);
  }
  // Each node takes at least 5 one-byte varints and 7 floats.
  if (total * 33 > in.remaining()) return in.error("node count exceeds the remaining bytes");
  g.nodes.resize(total);
  // Structure: levels, parents, first children, components, intervals.
  for (int r = 0; r <= R; ++r) {
    const std::uint32_t lo = g.level_offset[std::size_t(r)];
    const std::uint32_t hi = g.level_offset[std::size_t(r) + 1];
    std::uint32_t next = hi;  // first node of level r+1 not yet given a parent
    for (std::uint32_t i = lo; i < hi; ++i) {
      ReebNode& n = g.nodes[i];
      T3DV_ASSIGN_OR_RETURN(std::uint64_t packed, in.varint(std::uint64_t(limits.max_nodes) << 1));
      const auto children = std::uint32_t(packed >> 1);
      const std::uint32_t bit = std::uint32_t(packed & 1u);
      n.level = std::uint8_t(r);
      if (r == 0) {
        if (bit) return corrupt("leader descriptor: node " + std::to_string(i) + ": bad interval");
        n.component = std::uint16_t(i);
        n.interval = 0;
      } else {
        n.interval = std::uint16_t(2u * n.interval + bit);  // parent's interval set below
      }
      if (r == R ? children != 0
                 : std::uint64_t(next) + children > g.level_offset[std::size_t(r) + 2]) {
        return corrupt("leader descriptor: node " + std::to_string(i) +
                       ": children outside the next level");
      }
      n.first_child = children ? next : 0;
      n.child_count = children;
      for (std::uint32_t c = next; c < next + children; ++c) {
        ReebNode& child = g.nodes[c];
        child.parent = NodeIndex(i);
        child.component = n.component;
        child.interval = n.interval;  // doubled and given its bit when the child is read
      }
      next += children;
    }
    if (r < R && next != g.level_offset[std::size_t(r) + 2]) {
      return corrupt("leader descriptor: level " + std::to_string(r) +
                     ": child counts do not cover the next level");
    }
  }
  for (auto field : {&ReebNode::un, &ReebNode::dn, &ReebNode::ue, &ReebNode::de}) {
    for (ReebNode& n : g.nodes) {
      T3DV_ASSIGN_OR_RETURN(std::uint64_t v, in.varint(0xFFFF));
      n.*field = std::uint16_t(v);
    }
  }
  for (auto field : {&ReebNode::area, &ReebNode::length, &ReebNode::mu_min, &ReebNode::mu_max,
                     &ReebNode::cord, &ReebNode::axial, &ReebNode::radial}) {
    for (ReebNode& n : g.nodes) {
      T3DV_ASSIGN_OR_RETURN(n.*field, in.f32());
    }
  }
  if (!in.done()) return in.error(std::to_string(in.remaining()) + " trailing bytes");
  g.edge_level_offset.assign(std::size_t(R) + 2, 0);
  if (Status s = validate_reeb_graph(g); !s.ok()) {
    return corrupt("leader descriptor: " + s.message());
  }
  return g;
}

}  // namespace t3dv
