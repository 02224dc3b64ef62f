// Class annotations and action segments (§4.3; spec/dictionary.md "Annotations").
#include <algorithm>
#include <map>

#include "t3dv/dictionary.h"
#include "t3dv/recognition.h"

namespace t3dv {

Status annotate_classes(Dictionary& dict, const std::vector<std::string>& frame_labels) {
  if (frame_labels.size() != dict.frame_count())
    return invalid_argument("labels cover " + std::to_string(frame_labels.size()) +
                            " frames but the sequence has " + std::to_string(dict.frame_count()));
  std::vector<std::map<std::string, std::uint32_t>> votes(dict.class_count());
  for (std::uint32_t t = 0; t < dict.frame_count(); ++t) {
    const std::uint32_t c = dict.frame_class[t].value();
    if (c >= dict.class_count()) return invalid_argument("frame names an unknown class");
    if (!frame_labels[t].empty()) ++votes[c][frame_labels[t]];
  }
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    auto& cls = dict.classes[c];
    cls.label.clear();
    cls.label_confidence = 0.0;
    std::uint32_t best = 0;
    for (const auto& [label, n] : votes[c]) {  // map order: ties keep the smallest label
      if (n > best) {
        best = n;
        cls.label = label;
      }
    }
    if (best > 0 && cls.size > 0) cls.label_confidence = double(best) / double(cls.size);
  }
  return {};
}

std::vector<ActionSegment> action_segments(const std::vector<std::string>& frame_labels,
                                           const std::vector<FrameIndex>& timeline) {
  std::vector<ActionSegment> out;
  const std::string* cur = nullptr;
  for (FrameIndex f : timeline) {
    const std::string& l = frame_labels[f.value()];
    if (cur && *cur == l) {
      if (!l.empty()) out.back().last = f;
      continue;
    }
    cur = &l;
    if (!l.empty()) out.push_back({l, f, f});
  }
  return out;
}

std::vector<ActionSegment> action_segments(const std::vector<std::string>& frame_labels) {
  std::vector<FrameIndex> all(frame_labels.size());
  for (std::uint32_t t = 0; t < all.size(); ++t) all[t] = FrameIndex(t);
  return action_segments(frame_labels, all);
}

std::vector<std::string> class_labels_per_frame(const Dictionary& dict) {
  std::vector<std::string> out(dict.frame_count());
  for (std::uint32_t t = 0; t < dict.frame_count(); ++t) {
    const std::uint32_t c = dict.frame_class[t].value();
    if (c < dict.class_count()) out[t] = dict.classes[c].label;
  }
  return out;
}

const LabelSwitch* LabelSwitchModel::find(std::uint32_t from, std::uint32_t to) const {
  auto it =
      std::lower_bound(switches.begin(), switches.end(), std::pair(from, to),
                       [](const LabelSwitch& s, const std::pair<std::uint32_t, std::uint32_t>& k) {
                         return std::pair(s.from, s.to) < k;
                       });
  return it != switches.end() && it->from == from && it->to == to ? &*it : nullptr;
}

Result<LabelSwitchModel> learn_label_switches(const Dictionary& dict,
                                              const std::vector<std::string>& frame_labels) {
  const std::uint32_t n = dict.frame_count();
  if (frame_labels.size() != n)
    return invalid_argument("labels cover " + std::to_string(frame_labels.size()) +
                            " frames but the sequence has " + std::to_string(n));
  for (ClusterIndex c : dict.frame_class)
    if (c.value() >= dict.class_count()) return invalid_argument("frame names an unknown class");
  // Per transition: the switch length of every occurrence; per class: the switch lengths of its
  // runs followed by frames of another label.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> per;
  std::vector<std::vector<std::uint32_t>> per_class(dict.class_count());
  std::uint32_t first = 0;  // first frame of the current run
  for (std::uint32_t t = 1; t < n; ++t) {
    const std::uint32_t c = dict.frame_class[t - 1].value(), next = dict.frame_class[t].value();
    if (c == next) continue;
    // The run first..t-1 of c is followed by `next` at t.
    const std::string& l = frame_labels[t];
    std::uint32_t s = 0;
    const bool change = !l.empty() && l != dict.classes[c].label;
    if (change)
      while (s < t - first && frame_labels[t - 1 - s] == l) ++s;
    per[{c, next}].push_back(s);
    if (change) per_class[c].push_back(s);
    first = t;
  }
  auto lower_median = [](std::vector<std::uint32_t>& v) {
    std::sort(v.begin(), v.end());
    return v[(v.size() - 1) / 2];
  };
  LabelSwitchModel m;
  for (auto& [key, lengths] : per) {  // map order: sorted by (from, to)
    LabelSwitch sw;
    sw.from = key.first;
    sw.to = key.second;
    sw.occurrences = std::uint32_t(lengths.size());
    sw.frames = lower_median(lengths);
    sw.switched =
        std::uint32_t(lengths.end() - std::upper_bound(lengths.begin(), lengths.end(), 0u));
    m.switches.push_back(sw);
  }
  m.class_frames.assign(dict.class_count(), 0);
  for (std::uint32_t c = 0; c < dict.class_count(); ++c)
    if (!per_class[c].empty()) m.class_frames[c] = lower_median(per_class[c]);
  return m;
}

}  // namespace t3dv
