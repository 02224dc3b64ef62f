// Class annotations and action segments (§4.3; spec/dictionary.md "Annotations").
#include <map>

#include "t3dv/dictionary.h"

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

}  // namespace t3dv
