// The dictionary payload's writer (spec/dictionary.md "Serialised layout"; the parser is in
// serialize.cpp). Little-endian, no padding. Encoder side: part of t3dv::codec only.
#include <cmath>
#include <map>
#include <set>

#include "runs.h"
#include "t3dv/dictionary_io.h"
#include "t3dv/internal/byte_codec.h"

namespace t3dv {
namespace {

constexpr std::uint32_t kNoLabel = 0xFFFFFFFFu;

void write_frame_runs(byte_codec::ByteWriter& w, const std::vector<FrameIndex>& frames) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;
  for (FrameIndex f : frames) {
    if (!runs.empty() && runs.back().first + runs.back().second == f.value())
      ++runs.back().second;
    else
      runs.push_back({f.value(), 1});
  }
  w.u32(std::uint32_t(runs.size()));
  for (auto [first, count] : runs) {
    w.u32(first);
    w.u32(count);
  }
}

Status check_frames(const std::vector<FrameIndex>& v, std::uint32_t n, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].valid() || v[i].value() >= n)
      return invalid_argument(std::string(what) + ": frame out of range");
    if (i > 0 && !(v[i - 1] < v[i]))
      return invalid_argument(std::string(what) + ": not increasing");
  }
  return {};
}

}  // namespace

Result<std::vector<std::uint8_t>> serialize_dictionary(const Dictionary& dict,
                                                       const std::vector<SkimLevel>* skims) {
  const std::uint32_t n = dict.frame_count();
  const std::uint32_t k = dict.class_count();
  if (dict.frame_class.size() > 0xFFFFFFFFu) return invalid_argument("too many frames");
  // Consistency: every frame's class exists; sizes and leaders agree with the timeline.
  std::vector<std::uint32_t> sizes(k, 0);
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::uint32_t c = dict.frame_class[t].value();
    if (c >= k) return invalid_argument("frame " + std::to_string(t) + " names an unknown class");
    if (sizes[c]++ == 0 && dict.classes[c].leader != FrameIndex(t))
      return invalid_argument("the leader of class " + std::to_string(c) +
                              " is not its first frame");
  }
  for (std::uint32_t c = 0; c < k; ++c)
    if (sizes[c] == 0 || sizes[c] != dict.classes[c].size)
      return invalid_argument("class " + std::to_string(c) + " size does not match its frames");
  if (skims) {
    for (const auto& s : *skims) {
      T3DV_RETURN_IF_ERROR(check_frames(s.stored, n, "skim stored frames"));
      T3DV_RETURN_IF_ERROR(check_frames(s.timeline, n, "skim timeline"));
    }
  }

  std::vector<std::uint8_t> out;
  byte_codec::ByteWriter w(out);
  w.bytes(kDictionaryPayloadMagic, 4);
  w.u16(kDictionaryPayloadVersion);
  w.u16(0);  // flags, none defined
  w.u32(n);
  w.u32(k);
  w.f64(dict.tau);
  w.f64(dict.fps);
  // Class timeline as runs.
  const auto runs = detail::class_runs(dict.frame_class);
  w.u32(std::uint32_t(runs.size()));
  for (const auto& r : runs) {
    w.u32(r.cls.value());
    w.u32(r.last - r.first + 1);
  }
  // Label table: distinct non-empty labels in first-use order by class id.
  std::vector<std::string> labels;
  std::vector<std::uint32_t> label_of(k, kNoLabel);
  std::map<std::string, std::uint32_t> label_index;
  for (std::uint32_t c = 0; c < k; ++c) {
    const std::string& l = dict.classes[c].label;
    if (l.empty()) continue;
    if (l.size() > 0xFFFFFFFFu) return invalid_argument("label too long");
    auto [it, inserted] = label_index.try_emplace(l, std::uint32_t(labels.size()));
    if (inserted) labels.push_back(l);
    label_of[c] = it->second;
  }
  w.u32(std::uint32_t(labels.size()));
  for (const auto& l : labels) {
    w.u32(std::uint32_t(l.size()));
    w.bytes(l.data(), l.size());
  }
  for (std::uint32_t c = 0; c < k; ++c) {
    const auto& cls = dict.classes[c];
    w.u32(cls.leader.value());
    w.u32(cls.size);
    w.u32(label_of[c]);
    w.f64(cls.label_confidence);
    w.u64(cls.leader_descriptor.size());
    w.bytes(cls.leader_descriptor.data(), cls.leader_descriptor.size());
  }
  const auto counts = count_transitions(dict.frame_class);
  w.u32(std::uint32_t(counts.size()));
  for (const auto& e : counts) {
    w.u32(e.from.value());
    w.u32(e.to.value());
    w.u32(e.count);
  }
  w.u32(std::uint32_t(dict.cycles.occurrences.size()));
  for (const auto& o : dict.cycles.occurrences) {
    w.u32(o.first.value());
    w.u32(o.last.value());
  }
  const std::uint32_t levels = skims ? std::uint32_t(skims->size()) : 0;
  w.u32(levels);
  for (std::uint32_t i = 0; i < levels; ++i) {
    w.u32((*skims)[i].level);
    write_frame_runs(w, (*skims)[i].stored);
    write_frame_runs(w, (*skims)[i].timeline);
  }
  return out;
}

}  // namespace t3dv
