#include <nlohmann/json.hpp>

#include "t3dv/io.h"

namespace t3dv {

Result<CaptureLabels> read_capture_labels(const std::string& path) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, read_file_bytes(path, 1ull << 30));
  const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return parse_error(path + ": not a JSON object");
  CaptureLabels out;
  if (const auto it = j.find("fps"); it != j.end()) {
    if (!it->is_number() || !(it->get<double>() > 0))
      return parse_error(path + ": \"fps\" is not a positive number");
    out.fps = it->get<double>();
  }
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
