// Script statistics from labels.json.
#include "compare_motion.h"

#include <nlohmann/json.hpp>

#include "t3dv/io.h"

namespace t3dv::bench {

Result<MotionStats> labels_motion_stats(const std::string& labels_path, std::uint32_t frames) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, read_file_bytes(labels_path, 1ull << 30));
  const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.contains("frames") || !j["frames"].is_array()) {
    return parse_error(labels_path + ": not a labels.json with frames");
  }
  const double fps = j.value("fps", 25.0);
  const std::vector<std::string> names = synth_joint_names();
  std::vector<std::vector<Vec3f>> joints;
  for (const nlohmann::json& f : j["frames"]) {
    if (frames > 0 && joints.size() >= frames) break;
    if (!f.contains("joints") || !f["joints"].is_object()) {
      return parse_error(labels_path + ": frame " + std::to_string(joints.size()) +
                         " has no joints");
    }
    std::vector<Vec3f> pose;
    for (const std::string& n : names) {
      const auto it = f["joints"].find(n);
      if (it == f["joints"].end() || !it->is_array() || it->size() != 3) {
        return parse_error(labels_path + ": frame " + std::to_string(joints.size()) +
                           " lacks joint '" + n + "'");
      }
      pose.emplace_back((*it)[0].get<float>(), (*it)[1].get<float>(), (*it)[2].get<float>());
    }
    joints.push_back(std::move(pose));
  }
  return motion_stats(joints, fps);
}

}  // namespace t3dv::bench
