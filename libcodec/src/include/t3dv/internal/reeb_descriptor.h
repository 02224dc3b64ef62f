// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The leader descriptor (spec/dictionary.md "Leader descriptor"): a compact, self-contained form
// of one aMRG holding exactly what SIM reads, stored once per dictionary class in a .t3dv so
// that recognition and shape queries need nothing but the file.
//
// Kept: the level count, per component its relative area, per node its interval, child count,
// area, length, μ range, cord, axial, radial and UN/DN/UE/DE. Derived on parsing (and checked when
// serialising): node levels, parents, first children and components (nodes are ordered by
// level then parent, as build_reeb_graph orders them). Left out (SIM does not read them): the
// per-vertex arrays, edges, centroids, principal axes, kept/island areas. A parsed descriptor
// therefore compares with SIM exactly as the original graph does:
//   reeb_dissimilarity(parse(serialize(a)), parse(serialize(b))) == reeb_dissimilarity(a, b).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/internal/topology.h"
#include "t3dv/status.h"

namespace t3dv {

/// First four bytes of a leader descriptor.
inline constexpr char kReebDescriptorMagic[4] = {'T', 'R', 'G', 'D'};
/// Descriptor layout version written by serialize_reeb_descriptor.
inline constexpr std::uint8_t kReebDescriptorVersion = 2;  ///< 2: axial, radial

/// Resource limits of parse_reeb_descriptor (untrusted input).
struct ReebDescriptorLimits {
  std::uint64_t max_body_bytes = 1u << 22;  ///< uncompressed body
  std::uint32_t max_nodes = 65'534;         ///< all levels (as the .t3da reader)
  std::uint32_t max_components = 4096;
};

/// Serialises the SIM-relevant part of `graph` (see the header comment); the body is
/// zstd-compressed when that makes it smaller. Deterministic: the same graph gives the same
/// bytes. Errors: kInvalidArgument when the graph fails validate_reeb_graph or is not in the
/// canonical order this layout derives (level-0 node c is component c's root and has
/// component c; children laid out in parent order), or an attribute exceeds the layout's range.
Result<std::vector<std::uint8_t>> serialize_reeb_descriptor(const ReebGraph& graph);

/// Parses a descriptor into a ReebGraph with empty vertex tables and no edges, then checks it
/// with validate_reeb_graph. Every count is checked against the remaining bytes and the limits
/// before allocating; never reads out of bounds, never recurses.
/// Errors: kParseError (bad magic, truncation, trailing bytes, bad zstd frame: "leader
/// descriptor: byte N: what"), kUnsupported (other version or codec), kLimitExceeded,
/// kCorrupt (inconsistent content).
Result<ReebGraph> parse_reeb_descriptor(std::span<const std::uint8_t> bytes,
                                        const ReebDescriptorLimits& limits = {});

}  // namespace t3dv
