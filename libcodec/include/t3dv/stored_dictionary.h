// The dictionary as stored in a .t3dv (spec/dictionary.md "Stored form in .t3dv"): the payloads
// of the `dict` chunk (the container's 8-byte prefix, then the dictionary payload of
// t3dv/dictionary_io.h with every class's leader descriptor) and of the `skim` chunk (the skim
// levels as runs of frames), their encoders for the writer and their validating readers.
// Decode-side: part of t3dv::decoder (no topology code; leader descriptors stay opaque bytes,
// spec/dictionary.md §12; the library's own parser is internal).
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Threading: reentrant; the readers only call a
// ContainerReader's const members (thread-safe), the overloads over a Decoder follow the Decoder's
// rule (no call overlapping another on the same decoder).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/dictionary.h"
#include "t3dv/dictionary_io.h"
#include "t3dv/skim.h"

namespace t3dv {

class Decoder;

/// First four bytes of a skim chunk payload (after which: version u16, flags u16).
inline constexpr char kSkimPayloadMagic[4] = {'T', 'S', 'K', 'M'};
inline constexpr std::uint16_t kSkimPayloadVersion = 1;

/// The `dict` chunk payload: class_count u32, reserved u32 = 0, then
/// serialize_dictionary(dict, nullptr) (skims go into the `skim` chunk).
/// Errors: those of serialize_dictionary (kInvalidArgument for an inconsistent dictionary).
Result<std::vector<std::uint8_t>> encode_dictionary_chunk(const Dictionary& dict);

/// The `skim` chunk payload. The frame count T is that of level 0, whose timeline must be every
/// frame 0 … T−1. Preconditions checked: levels strictly increasing and including 0, 1, 2, 3;
/// stored and timeline frames strictly increasing and < T. Errors: kInvalidArgument.
Result<std::vector<std::uint8_t>> encode_skim_chunk(const std::vector<SkimLevel>& levels);

/// Parses a `dict` chunk payload: the prefix (reserved = 0, class_count equal to the
/// dictionary's), then parse_dictionary with `limits`. The skims of the result are those
/// embedded in the dictionary payload (none when written by encode_dictionary_chunk).
/// Errors: those of parse_dictionary and parse_dictionary_summary; kCorrupt when the prefix's
/// class count differs.
Result<ParsedDictionary> parse_dictionary_chunk(std::span<const std::uint8_t> payload,
                                                const DictionaryLimits& limits = {});

/// Parses a `skim` chunk payload of a file with `frame_count` frames. Checks: magic, version
/// (another: kUnsupported), flags 0, T = frame_count, level count ≤ limits.max_skim_levels,
/// levels strictly increasing with 0..3 present, runs in range and maximal, level 0's timeline =
/// every frame, expanded frames ≤ limits.max_skim_frames, no trailing bytes. Counts are checked
/// against the remaining bytes before allocating. Errors: kParseError (truncation, bad magic,
/// trailing bytes: "skim payload: byte N: what"), kCorrupt, kUnsupported, kLimitExceeded.
Result<std::vector<SkimLevel>> parse_skim_chunk(std::span<const std::uint8_t> payload,
                                                std::uint32_t frame_count,
                                                const DictionaryLimits& limits = {});

/// Reads and validates the file's `dict` chunk (checksum, parse_dictionary_chunk) and checks
/// that its frame count equals the file's. Errors: kNotFound ("no dictionary (dict) chunk")
/// when the file has none; kCorrupt for a frame count that differs; those of read_chunk and
/// parse_dictionary_chunk, prefixed "dict chunk at byte N".
Result<ParsedDictionary> read_stored_dictionary(const ContainerReader& file,
                                                const DictionaryLimits& limits = {});

/// Reads and validates the file's `skim` chunk (checksum, parse_skim_chunk).
/// Errors: kNotFound ("no skim tables (skim) chunk"); those of read_chunk and parse_skim_chunk,
/// prefixed "skim chunk at byte N".
Result<std::vector<SkimLevel>> read_stored_skims(const ContainerReader& file,
                                                 std::uint32_t frame_count,
                                                 const DictionaryLimits& limits = {});

/// read_stored_dictionary of the file a Decoder has open (t3dv/decoder.h). On a push stream:
/// kNotFound until the index has arrived (Decoder::opened), then kNeedMoreInput until the
/// `dict` chunk has. Must not overlap other calls on the same decoder.
Result<ParsedDictionary> read_stored_dictionary(const Decoder& file,
                                                const DictionaryLimits& limits = {});

/// read_stored_skims of the file a Decoder has open, with its frame count; on a push stream
/// as read_stored_dictionary.
Result<std::vector<SkimLevel>> read_stored_skims(const Decoder& file,
                                                 const DictionaryLimits& limits = {});

}  // namespace t3dv
