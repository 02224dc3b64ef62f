// StagedDirectory: multi-file outputs that appear whole or not at all (t3dv/io.h).
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>

#include "t3dv/internal/temp_files.h"
#include "t3dv/io.h"

namespace t3dv {

namespace fs = std::filesystem;

struct StagedDirectory::Impl {
  fs::path dir;                        // the final directory
  bool existed = false;                // files are moved into an existing directory
  temp_files::TempEntry staging;       // where the files are written
  std::vector<fs::path> made_parents;  // parents this run created, deepest last
  std::set<std::string> names;
  bool committed = false;

  ~Impl() {
    if (committed) return;
    staging.discard();
    // Only empty directories go: a parent someone else filled meanwhile stays.
    for (auto it = made_parents.rbegin(); it != made_parents.rend(); ++it) ::rmdir(it->c_str());
  }
};

StagedDirectory::StagedDirectory(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StagedDirectory::StagedDirectory(StagedDirectory&&) noexcept = default;
StagedDirectory& StagedDirectory::operator=(StagedDirectory&&) noexcept = default;
StagedDirectory::~StagedDirectory() = default;

namespace {

/// Creates the missing ancestors of `dir` (not `dir` itself), recording them.
Status make_parents(const fs::path& dir, std::vector<fs::path>& made) {
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = fs::absolute(dir, ec).parent_path(); !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (::mkdir(it->c_str(), 0755) != 0 && errno != EEXIST)
      return io_error(dir.string() + ": cannot create directory " + it->string() + ": " +
                      std::strerror(errno));
    made.push_back(*it);
  }
  return {};
}

}  // namespace

Result<StagedDirectory> StagedDirectory::begin(const std::string& dir) {
  auto impl = std::make_unique<Impl>();
  impl->dir = fs::path(dir);
  std::error_code ec;
  const fs::file_status st = fs::status(impl->dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) return invalid_argument(dir + ": exists and is not a directory");
    impl->existed = true;
    T3DV_ASSIGN_OR_RETURN(impl->staging, temp_files::create_temp_dir(impl->dir, true));
  } else {
    T3DV_RETURN_IF_ERROR(make_parents(impl->dir, impl->made_parents));
    T3DV_ASSIGN_OR_RETURN(impl->staging, temp_files::create_temp_dir(impl->dir));
  }
  return StagedDirectory(std::move(impl));
}

std::string StagedDirectory::path_for(const std::string& name) {
  impl_->names.insert(name);
  return (fs::path(impl_->staging.path()) / name).string();
}

std::vector<std::string> StagedDirectory::final_paths() const {
  std::vector<std::string> out;
  for (const std::string& n : impl_->names) out.push_back((impl_->dir / n).string());
  return out;
}

Status StagedDirectory::commit() {
  Impl& m = *impl_;
  if (m.committed) return {};
  if (!m.existed) {
    T3DV_RETURN_IF_ERROR(m.staging.close_and_rename(m.dir.string()));
    m.committed = true;
    return {};
  }
  const fs::path staging = m.staging.path();
  for (const std::string& n : m.names) {
    std::error_code ec;
    if (!fs::exists(staging / n, ec)) continue;  // named but never written
    if (::rename((staging / n).c_str(), (m.dir / n).c_str()) != 0)
      return io_error((m.dir / n).string() + ": rename failed: " + std::strerror(errno));
  }
  m.staging.discard();
  m.committed = true;
  return {};
}

Status check_directory_writable(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return not_found("directory " + dir + " does not exist");
  // A real file made and removed the way every write makes its temporary file.
  auto probe = temp_files::create_temp_file(fs::path(dir) / "write-probe", "probe");
  if (!probe.ok()) {
    const std::string why = probe.status().message();  // "...: <the system's reason>"
    const auto reason = why.rfind(": ");
    return io_error("cannot create a file in directory " + dir +
                    (reason == std::string::npos ? "" : why.substr(reason)));
  }
  probe->discard();
  return {};
}

void remove_temporaries_on_signals() {
  temp_files::install_cleanup_handlers();
}

}  // namespace t3dv
