// Byte layout of a dictionary and its skim tables (spec/dictionary.md "Serialised layout"): the
// payload the container stores in its dictionary chunks. Framing, checksums and chunk types are
// the container's; this header only produces and consumes payload bytes.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: pure functions over bytes,
// reentrant.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/dictionary.h"
#include "t3dv/skim.h"

namespace t3dv {

/// Payload format version written by serialize_dictionary.
inline constexpr std::uint16_t kDictionaryPayloadVersion = 1;
/// First four bytes of the payload.
inline constexpr char kDictionaryPayloadMagic[4] = {'T', 'D', 'I', 'C'};

/// Resource limits of parse_dictionary (untrusted input).
struct DictionaryLimits {
  std::uint32_t max_frames = 1u << 22;  ///< 46 h at 25 fps
  std::uint32_t max_classes = 1u << 22;
  std::uint32_t max_skim_levels = 8;
  std::uint64_t max_skim_frames = 1u << 25;         ///< stored + timeline frames of all levels
  std::uint64_t max_descriptor_bytes = 1ull << 30;  ///< all leader descriptors together
  std::uint32_t max_label_bytes = 1u << 16;         ///< one label
  std::uint32_t max_labels = 1u << 16;
};

/// Serialises dict (classes, frame classes, transition counts, cycle occurrences, labels) and,
/// when non-null, the skim levels. Errors: kInvalidArgument when dict is inconsistent (a frame
/// class out of range, a size that does not match) or a skim level is not increasing / out of
/// range, or a size exceeds 32 bits.
Result<std::vector<std::uint8_t>> serialize_dictionary(const Dictionary& dict,
                                                       const std::vector<SkimLevel>* skims);

/// The result of parse_dictionary.
struct ParsedDictionary {
  Dictionary dict;
  std::vector<SkimLevel> skims;
};

/// Parses bytes written by serialize_dictionary. Every count is checked against the remaining
/// bytes and the limits before anything is allocated; every index and cross-reference is
/// validated (frame classes, leaders = first frames, class sizes, transition counts equal to
/// those of the frame classes, cycle occurrences being exactly those of the timeline, skim
/// frames increasing and in range). Never reads out of bounds, never recurses.
/// Errors: kParseError (truncated, bad magic, trailing bytes: "byte N: ..."), kUnsupported
/// (newer major version), kCorrupt (inconsistent content), kLimitExceeded.
Result<ParsedDictionary> parse_dictionary(std::span<const std::uint8_t> bytes,
                                          const DictionaryLimits& limits = {});

}  // namespace t3dv
