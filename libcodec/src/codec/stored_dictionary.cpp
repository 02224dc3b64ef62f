// The dict and skim chunk payloads (spec/dictionary.md "Stored form in .t3dv"): the readers (the
// writers are in stored_dictionary_write.cpp). The dict chunk wraps the dictionary payload of
// dictionary_io.h behind the container's prefix; the skim chunk stores each level's frame lists
// as varint-coded maximal runs (a level-1 stored set of 7,500 frames is a few hundred bytes).
#include "t3dv/stored_dictionary.h"

#include <cstring>
#include <string>

#include "t3dv/decoder.h"
#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/decoder_access.h"

namespace t3dv {
namespace {

constexpr std::size_t kSkimHeaderBytes = 16;  // magic, version, flags, T, S

class SkimReader {
 public:
  explicit SkimReader(std::span<const std::uint8_t> b) : b_(b) {}
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  Status parse_err(const std::string& what) const {
    return parse_error("skim payload: byte " + std::to_string(pos_) + ": " + what);
  }
  Status corrupt_at(const std::string& what) const {
    return corrupt("skim payload: byte " + std::to_string(pos_) + ": " + what);
  }
  Result<std::uint32_t> u32() {
    if (remaining() < 4) return parse_err("truncated");
    const std::uint32_t v = byte_codec::load_u32(b_.data() + pos_);
    pos_ += 4;
    return v;
  }
  /// A varint of at most 5 bytes with a value <= 0xFFFFFFFF.
  Result<std::uint32_t> varint() {
    std::uint64_t v = 0;
    switch (byte_codec::read_varint(b_, pos_, 5, v)) {
      case byte_codec::VarintRead::kTruncated:
        return parse_err("truncated varint");
      case byte_codec::VarintRead::kTooLong:
        return corrupt_at("varint longer than 5 bytes");
      case byte_codec::VarintRead::kOk:
        break;
    }
    if (v > 0xFFFFFFFFu) return corrupt_at("varint above 2^32 - 1");
    return std::uint32_t(v);
  }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
};

Status read_runs(SkimReader& r, std::uint32_t frame_count, std::uint64_t& budget,
                 std::vector<FrameIndex>& out, const std::string& what) {
  T3DV_ASSIGN_OR_RETURN(std::uint32_t k, r.varint());
  if (std::uint64_t(k) * 2 > r.remaining()) {
    return r.parse_err(what + ": " + std::to_string(k) + " runs exceed the remaining bytes");
  }
  std::uint64_t end = 0;
  for (std::uint32_t i = 0; i < k; ++i) {
    T3DV_ASSIGN_OR_RETURN(std::uint32_t gap, r.varint());
    T3DV_ASSIGN_OR_RETURN(std::uint32_t len1, r.varint());
    const std::uint64_t first = i == 0 ? gap : end + 1 + gap;
    const std::uint64_t length = std::uint64_t(len1) + 1;
    if (first + length > frame_count) {
      return r.corrupt_at(what + ": frame " + std::to_string(first + length - 1) +
                          " beyond the sequence of " + std::to_string(frame_count) + " frames");
    }
    if (length > budget) {
      return limit_exceeded("skim payload: byte " + std::to_string(r.pos()) + ": " + what +
                            ": more skim frames than the limit");
    }
    budget -= length;
    for (std::uint64_t f = first; f < first + length; ++f) {
      out.push_back(FrameIndex(std::uint32_t(f)));
    }
    end = first + length;
  }
  return {};
}

}  // namespace

Result<ParsedDictionary> parse_dictionary_chunk(std::span<const std::uint8_t> payload,
                                                const DictionaryLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(DictionarySummary summary, parse_dictionary_summary(payload));
  T3DV_ASSIGN_OR_RETURN(ParsedDictionary parsed,
                        parse_dictionary(payload.subspan(format::kDictionaryPrefixBytes), limits));
  if (summary.class_count != parsed.dict.class_count()) {
    return corrupt("dict prefix: class count " + std::to_string(summary.class_count) +
                   " differs from the dictionary's " + std::to_string(parsed.dict.class_count()));
  }
  return parsed;
}

Result<std::vector<SkimLevel>> parse_skim_chunk(std::span<const std::uint8_t> payload,
                                                std::uint32_t frame_count,
                                                const DictionaryLimits& limits) {
  SkimReader r(payload);
  if (payload.size() < kSkimHeaderBytes) return r.parse_err("truncated header");
  if (std::memcmp(payload.data(), kSkimPayloadMagic, 4) != 0) {
    return parse_error("skim payload: byte 0: bad magic");
  }
  const std::uint16_t version = byte_codec::load_u16(payload.data() + 4);
  if (version != kSkimPayloadVersion) {
    return unsupported("skim payload: version " + std::to_string(version) + " is not supported");
  }
  if (payload[6] != 0 || payload[7] != 0) {
    return unsupported("skim payload: byte 6: unknown flags");
  }
  (void)r.u32();  // magic, checked above
  (void)r.u32();  // version and flags, checked above
  T3DV_ASSIGN_OR_RETURN(std::uint32_t t, r.u32());
  T3DV_ASSIGN_OR_RETURN(std::uint32_t s, r.u32());
  if (t != frame_count) {
    return corrupt("skim payload: byte 8: " + std::to_string(t) + " frames, the file has " +
                   std::to_string(frame_count));
  }
  if (s > limits.max_skim_levels) {
    return limit_exceeded("skim payload: byte 12: " + std::to_string(s) +
                          " levels exceed the limit of " + std::to_string(limits.max_skim_levels));
  }
  // Each level takes at least 6 bytes (level u32 and two zero run counts).
  if (std::uint64_t(s) * 6 > r.remaining()) return r.parse_err("level count exceeds the bytes");
  std::vector<SkimLevel> levels;
  levels.reserve(s);
  std::uint64_t budget = limits.max_skim_frames;
  std::uint32_t present = 0;
  for (std::uint32_t i = 0; i < s; ++i) {
    SkimLevel lv;
    T3DV_ASSIGN_OR_RETURN(lv.level, r.u32());
    if (i > 0 && lv.level <= levels.back().level) {
      return r.corrupt_at("skim levels not strictly increasing");
    }
    const std::string name = "level " + std::to_string(lv.level);
    T3DV_RETURN_IF_ERROR(read_runs(r, frame_count, budget, lv.stored, name + " stored"));
    T3DV_RETURN_IF_ERROR(read_runs(r, frame_count, budget, lv.timeline, name + " timeline"));
    if (lv.level < 4) present |= 1u << lv.level;
    if (lv.level == 0 && lv.timeline.size() != frame_count) {
      return r.corrupt_at("level 0's timeline is not every frame");
    }
    levels.push_back(std::move(lv));
  }
  if (r.remaining() != 0) {
    return r.parse_err(std::to_string(r.remaining()) + " trailing bytes");
  }
  if (present != 0xFu) return corrupt("skim payload: levels 0, 1, 2 and 3 are required");
  return levels;
}

Result<ParsedDictionary> read_stored_dictionary(const ContainerReader& file,
                                                const DictionaryLimits& limits) {
  const std::uint32_t c = file.find_chunk(format::kChunkDictionary);
  if (c == format::kNone) return not_found("no dictionary (dict) chunk");
  const std::string where = "dict chunk at byte " + std::to_string(file.chunks()[c].offset);
  auto payload = file.read_chunk(c);
  if (!payload.ok()) return payload.status().with_context(where);
  auto parsed = parse_dictionary_chunk(*payload, limits);
  if (!parsed.ok()) return parsed.status().with_context(where);
  if (parsed->dict.frame_count() != file.header().frame_count) {
    return corrupt(where + ": the dictionary has " + std::to_string(parsed->dict.frame_count()) +
                   " frames, the file " + std::to_string(file.header().frame_count));
  }
  return parsed;
}

Result<std::vector<SkimLevel>> read_stored_skims(const ContainerReader& file,
                                                 std::uint32_t frame_count,
                                                 const DictionaryLimits& limits) {
  const std::uint32_t c = file.find_chunk(format::kChunkSkim);
  if (c == format::kNone) return not_found("no skim tables (skim) chunk");
  const std::string where = "skim chunk at byte " + std::to_string(file.chunks()[c].offset);
  auto payload = file.read_chunk(c);
  if (!payload.ok()) return payload.status().with_context(where);
  auto levels = parse_skim_chunk(*payload, frame_count, limits);
  if (!levels.ok()) return levels.status().with_context(where);
  return levels;
}

Result<ParsedDictionary> read_stored_dictionary(const Decoder& file,
                                                const DictionaryLimits& limits) {
  return read_stored_dictionary(internal::decoder_container(file), limits);
}

Result<std::vector<SkimLevel>> read_stored_skims(const Decoder& file,
                                                 const DictionaryLimits& limits) {
  return read_stored_skims(internal::decoder_container(file), file.frame_count(), limits);
}

}  // namespace t3dv
