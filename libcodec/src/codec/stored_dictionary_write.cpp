// The writers of the dict and skim chunk payloads (spec/dictionary.md "Stored form in .t3dv";
// the readers are in stored_dictionary.cpp). Encoder side: part of t3dv::codec only.
#include <string>

#include "t3dv/internal/byte_codec.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv {
namespace {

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
void put_runs(byte_codec::ByteWriter& w, const std::vector<FrameIndex>& frames) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;
  for (FrameIndex f : frames) {
    if (!runs.empty() && runs.back().first + runs.back().second == f.value()) {
      ++runs.back().second;
    } else {
      runs.push_back({f.value(), 1});
    }
  }
  w.varint(runs.size());
  std::uint64_t end = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    w.varint(i == 0 ? runs[i].first : runs[i].first - end - 1);
    w.varint(runs[i].second - 1);
    end = std::uint64_t(runs[i].first) + runs[i].second;
  }
}

}  // namespace

Result<std::vector<std::uint8_t>> encode_dictionary_chunk(const Dictionary& dict) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> body, serialize_dictionary(dict, nullptr));
  std::vector<std::uint8_t> out;
  out.reserve(format::kDictionaryPrefixBytes + body.size());
  byte_codec::ByteWriter w(out);
  w.u32(dict.class_count());
  w.u32(0);
  w.bytes(body);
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
  byte_codec::ByteWriter w(out);
  w.u16(kSkimPayloadVersion);
  w.u16(0);  // flags
  w.u32(n);
  w.u32(std::uint32_t(levels.size()));
  for (const SkimLevel& s : levels) {
    w.u32(s.level);
    put_runs(w, s.stored);
    put_runs(w, s.timeline);
  }
  return out;
}

}  // namespace t3dv
