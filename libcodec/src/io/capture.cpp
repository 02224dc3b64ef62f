// Capture input: a directory of numbered frames, a list file, or a single mesh file, plus the
// frame rate (argument, else labels.json, else 25).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <string>

#include "json_util.h"
#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using namespace io_detail;

bool is_mesh_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".obj" || ext == ".ply";
}

/// Frame number of "frame_<digits>.obj|ply" (extension case-insensitive), or -1.
long long frame_number(const std::string& name) {
  if (name.size() < 11 || name.compare(0, 6, "frame_") != 0 || !is_mesh_extension(name)) return -1;
  const std::string digits = name.substr(6, name.size() - 10);
  if (digits.empty() || digits.size() > 18) return -1;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
  }
  return std::stoll(digits);
}

Status scan_directory(const std::string& dir, Capture& cap) {
  std::map<long long, std::string> frames;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long long n = frame_number(name);
    if (n < 0) continue;
    std::error_code fec;
    if (!it->is_regular_file(fec)) continue;
    const auto [pos, inserted] = frames.emplace(n, it->path().string());
    if (!inserted) {
      const std::string a = fs::path(pos->second).filename().string();
      return invalid_argument(dir + ": " + a + " and " + name + " are both frame " +
                              std::to_string(n));
    }
  }
  if (ec) return io_error(dir + ": cannot list directory: " + ec.message());
  if (frames.empty()) {
    return invalid_argument(dir + ": no frame_<digits>.obj or .ply files in the directory");
  }
  // A missing frame would shift every later frame in time without a word: refuse it, and say
  // how to encode a capture with intended gaps (a list file gives the order explicitly).
  for (auto it = frames.begin(), next = std::next(it); next != frames.end(); ++it, ++next) {
    if (next->first != it->first + 1) {
      const std::string a = fs::path(it->second).filename().string();
      const std::string b = fs::path(next->second).filename().string();
      const long long missing = next->first - it->first - 1;
      return invalid_argument(
          dir + ": frame " + std::to_string(it->first + 1) +
          (missing > 1 ? " (and " + std::to_string(missing - 1) + " more)" : std::string()) +
          " missing between " + a + " and " + b +
          " (list the frames in a text file to encode a capture with gaps)");
    }
  }
  for (auto& [n, p] : frames) cap.frame_paths.push_back(std::move(p));
  return {};
}

Status read_list(const std::string& list_path, Capture& cap) {
  T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes,
                        read_file_bytes(list_path, 64ull << 20));
  const char* data = reinterpret_cast<const char*>(bytes.data());
  const fs::path dir = parent_dir(list_path);
  std::size_t pos = 0;
  std::uint64_t line = 0;
  while (pos < bytes.size()) {
    const void* nl = std::memchr(data + pos, '\n', bytes.size() - pos);
    const char* b = data + pos;
    const char* e = nl ? static_cast<const char*>(nl) : data + bytes.size();
    pos = std::size_t(e - data) + 1;
    ++line;
    if (find_binary_byte(b, e) >= 0) {
      return parse_error(at_line(list_path, line, "binary data in a frame list"));
    }
    const std::string entry(trim(std::string_view(b, std::size_t(e - b))));
    if (entry.empty() || entry[0] == '#') continue;
    if (!is_mesh_extension(entry)) {
      return parse_error(at_line(list_path, line, quote(entry) + " is not an .obj or .ply file"));
    }
    const std::string frame = resolve(dir, entry).string();
    if (!regular_file_exists(frame)) {
      return not_found(at_line(
          list_path, line, "frame " + quote(entry) + " does not exist (looked for " + frame + ")"));
    }
    cap.frame_paths.push_back(frame);
  }
  if (cap.frame_paths.empty()) return invalid_argument(list_path + ": the frame list is empty");
  return {};
}

}  // namespace

Status validate_fps(double fps) {
  if (!(fps >= kMinFps && fps <= kMaxFps))
    return invalid_argument("fps " + number_text(fps) + " outside [" + number_text(kMinFps) + ", " +
                            number_text(kMaxFps) + "]");
  return {};
}

Result<Capture> open_capture(const std::string& path, std::optional<double> fps) {
  Capture cap;
  cap.source = path;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return not_found(path + ": no such file or directory");
  fs::path labels_dir;
  if (fs::is_directory(st)) {
    T3DV_RETURN_IF_ERROR(scan_directory(path, cap));
    labels_dir = path;
  } else if (fs::is_regular_file(st)) {
    if (is_mesh_extension(path)) {
      cap.frame_paths.push_back(path);
    } else {
      T3DV_RETURN_IF_ERROR(read_list(path, cap));
    }
    labels_dir = parent_dir(path);
  } else {
    return invalid_argument(path + ": neither a directory nor a regular file");
  }
  const fs::path labels = labels_dir / "labels.json";
  if (regular_file_exists(labels)) cap.labels_path = labels.string();

  if (fps) {
    T3DV_RETURN_IF_ERROR(validate_fps(*fps));
    cap.fps = *fps;
  } else if (!cap.labels_path.empty()) {
    T3DV_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes,
                          read_file_bytes(cap.labels_path, 1ull << 30));
    T3DV_ASSIGN_OR_RETURN(const nlohmann::json j,
                          io_detail::parse_json_object(cap.labels_path, bytes));
    T3DV_ASSIGN_OR_RETURN(const std::optional<double> labels_fps,
                          io_detail::labels_fps(j, cap.labels_path));
    if (labels_fps) cap.fps = *labels_fps;
  }
  return cap;
}

}  // namespace t3dv
