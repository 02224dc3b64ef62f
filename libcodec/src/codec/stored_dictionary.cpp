// The dict and skim chunk payloads (spec/dictionary.md "Stored form in .t3dv"). The dict chunk
// wraps the dictionary payload of dictionary_io.h behind the container's prefix; the skim chunk
// stores each level's frame lists as varint-coded maximal runs (a level-1 stored set of 7,500
// frames is a few hundred bytes).
#include "t3dv/stored_dictionary.h"

#include <cstring>
#include <string>

namespace t3dv {
namespace {

constexpr std::size_t kSkimHeaderBytes = 16;  // magic, version, flags, T, S

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}
void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(std::uint8_t(v | 0x80));
    v >>= 7;
  }
  out.push_back(std::uint8_t(v));
}

Status check_increasing(const std::vector<FrameIndex>& v, std::uint32_t n, std::uint32_t level,
                        const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].valid() || v[i].value() >= n || (i > 0 && !(v[i - 1] < v[i]))) {
      return invalid_argument("skim level " + std::to_string(level) + ": " + what +
                              " frames are not increasing and below " + std::to_string(n));
    }
  }
  return {};
}

// Runs: varint K, then per run varint (first − end of the previous run − 1, or first for the
// first run) and varint (length − 1). Maximal runs have a gap >= 1, hence the − 1.
void put_runs(std::vector<std::uint8_t>& out, const std::vector<FrameIndex>& frames) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;
  for (FrameIndex f : frames) {
    if (!runs.empty() && runs.back().first + runs.back().second == f.value()) {
      ++runs.back().second;
    } else {
      runs.push_back({f.value(), 1});
    }
  }
  put_varint(out, runs.size());
  std::uint64_t end = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    put_varint(out, i == 0 ? runs[i].first : runs[i].first - end - 1);
    put_varint(out, runs[i].second - 1);
    end = std::uint64_t(runs[i].first) + runs[i].second;
  }
}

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
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(b_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  /// A varint of at most 5 bytes with a value <= 0xFFFFFFFF.
  Result<std::uint32_t> varint() {
    std::uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      if (pos_ >= b_.size()) return parse_err("truncated varint");
      const std::uint8_t byte = b_[pos_++];
      v |= std::uint64_t(byte & 0x7F) << (7 * i);
      if (!(byte & 0x80)) {
        if (v > 0xFFFFFFFFu) return corrupt_at("varint above 2^32 - 1");
        return std::uint32_t(v);
      }
    }
    return corrupt_at("varint longer than 5 bytes");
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

Result<std::vector<std::uint8_t>> encode_dictionary_chunk(const Dictionary& dict) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> body, serialize_dictionary(dict, nullptr));
  std::vector<std::uint8_t> out;
  out.reserve(format::kDictionaryPrefixBytes + body.size());
  put_u32(out, dict.class_count());
  put_u32(out, 0);
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

Result<std::vector<std::uint8_t>> encode_skim_chunk(const std::vector<SkimLevel>& levels) {
  if (levels.empty() || levels[0].level != 0) {
    return invalid_argument("skim chunk: level 0 must be the first level");
  }
  const auto n = std::uint32_t(levels[0].timeline.size());
  if (levels[0].timeline.size() > 0xFFFFFFFFu || n == 0 ||
      levels[0].timeline.back().value() != n - 1) {
    return invalid_argument("skim chunk: level 0's timeline must be every frame");
  }
  std::uint32_t present = 0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const SkimLevel& s = levels[i];
    if (i > 0 && s.level <= levels[i - 1].level) {
      return invalid_argument("skim chunk: levels not strictly increasing");
    }
    if (s.level < 4) present |= 1u << s.level;
    T3DV_RETURN_IF_ERROR(check_increasing(s.stored, n, s.level, "stored"));
    T3DV_RETURN_IF_ERROR(check_increasing(s.timeline, n, s.level, "timeline"));
  }
  if (present != 0xFu) return invalid_argument("skim chunk: levels 0, 1, 2 and 3 are required");
  std::vector<std::uint8_t> out(kSkimPayloadMagic, kSkimPayloadMagic + 4);
  out.push_back(std::uint8_t(kSkimPayloadVersion));
  out.push_back(std::uint8_t(kSkimPayloadVersion >> 8));
  out.push_back(0);  // flags
  out.push_back(0);
  put_u32(out, n);
  put_u32(out, std::uint32_t(levels.size()));
  for (const SkimLevel& s : levels) {
    put_u32(out, s.level);
    put_runs(out, s.stored);
    put_runs(out, s.timeline);
  }
  return out;
}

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
  const std::uint16_t version = std::uint16_t(payload[4] | payload[5] << 8);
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

}  // namespace t3dv
