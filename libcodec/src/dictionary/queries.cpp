// Queries on shape and semantics (§4.3; spec/dictionary.md "Queries").
#include "oracle_check.h"
#include "t3dv/dictionary.h"

namespace t3dv {
namespace {

template <typename Pred>
std::vector<FrameRange> ranges_where(std::uint32_t n, Pred pred) {
  std::vector<FrameRange> out;
  for (std::uint32_t t = 0; t < n; ++t) {
    if (!pred(t)) continue;
    if (!out.empty() && out.back().last.value() + 1 == t)
      out.back().last = FrameIndex(t);
    else
      out.push_back({FrameIndex(t), FrameIndex(t)});
  }
  return out;
}

}  // namespace

std::vector<FrameRange> frames_with_label(const Dictionary& dict, const std::string& label) {
  if (label.empty()) return {};
  return ranges_where(dict.frame_count(), [&](std::uint32_t t) {
    const std::uint32_t c = dict.frame_class[t].value();
    return c < dict.class_count() && dict.classes[c].label == label;
  });
}

Result<std::vector<FrameRange>> frames_of_class(const Dictionary& dict, ClusterIndex c) {
  if (!c.valid() || c.value() >= dict.class_count())
    return invalid_argument("class " + std::to_string(c.value()) + " does not exist (" +
                            std::to_string(dict.class_count()) + " classes)");
  return ranges_where(dict.frame_count(),
                      [&](std::uint32_t t) { return dict.frame_class[t] == c; });
}

Result<std::optional<ClusterIndex>> class_of_shape(
    const Dictionary& dict, const std::function<double(FrameIndex leader)>& compare,
    std::uint64_t* sim_calls) {
  std::uint64_t calls = 0;
  std::optional<ClusterIndex> found;
  for (std::uint32_t c = 0; c < dict.class_count(); ++c) {
    ++calls;
    const double d = compare(dict.classes[c].leader);
    if (!detail::valid_dissimilarity(d))
      return detail::bad_dissimilarity(d, FrameIndex::invalid(), dict.classes[c].leader);
    if (d < dict.tau) {
      found = ClusterIndex(c);
      break;
    }
  }
  if (sim_calls) *sim_calls = calls;
  return found;
}

}  // namespace t3dv
