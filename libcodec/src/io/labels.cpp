#include <nlohmann/json.hpp>

#include "json_util.h"
#include "t3dv/io.h"

namespace t3dv {

Result<CaptureLabels> read_capture_labels(const std::string& path) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, read_file_bytes(path, 1ull << 30));
  T3DV_ASSIGN_OR_RETURN(const nlohmann::json j, io_detail::parse_json_object(path, bytes));
  CaptureLabels out;
  T3DV_ASSIGN_OR_RETURN(out.fps, io_detail::labels_fps(j, path));
  const auto frames = j.find("frames");
  if (frames == j.end() || !frames->is_array()) return parse_error(path + ": no \"frames\" array");
  out.labels.reserve(frames->size());
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const auto& f = (*frames)[i];
    const auto label = f.is_object() ? f.find("label") : f.end();
    if (!f.is_object() || label == f.end() || !label->is_string())
      return parse_error(path + ": frames[" + std::to_string(i) + "] has no string \"label\"");
    out.labels.push_back(label->get<std::string>());
  }
  return out;
}

}  // namespace t3dv
