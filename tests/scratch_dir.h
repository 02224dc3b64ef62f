// Scratch directories for tests: fresh, per process, and removed when the process exits (ctest
// runs every case in a process of its own, so no test leaves files behind in the temp dir).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace t3dv::test {

/// An empty directory <temp>/<name>_<pid> (emptied if it exists), removed at process exit.
inline std::filesystem::path scratch_dir(const std::string& name) {
  struct Registry {
    std::mutex mutex;
    std::vector<std::filesystem::path> dirs;
    ~Registry() {
      for (const auto& d : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    }
  };
  static Registry registry;
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.dirs.push_back(d);
  return d;
}

}  // namespace t3dv::test
