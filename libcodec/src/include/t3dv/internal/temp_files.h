// Temporary files and directories beside the file they become, named so that a later run can
// tell whose they are: ".<target name>.<tag>.<pid>.<random>.t3dv-tmp". The owner holds an
// exclusive flock on the entry while it is open; a new temporary entry for the same target
// first removes the stale ones of that target: those whose writer process no longer runs and
// whose lock is free (a writer killed by SIGKILL, or a crash). A live writer's entry, in this
// process or another, is never touched.
//
// Every entry is registered in a fixed table that install_temp_cleanup_handlers()' signal
// handlers read, so SIGINT, SIGTERM and SIGHUP remove the temporaries of writes in progress
// before the process ends.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "t3dv/status.h"

namespace t3dv::temp_files {

/// Suffix of every temporary entry t3dv creates.
inline constexpr std::string_view kSuffix = ".t3dv-tmp";

/// A temporary file or directory that is removed when destroyed unless it was renamed into
/// place. Move-only. Not thread-safe (one owner).
class TempEntry {
 public:
  TempEntry() = default;
  TempEntry(TempEntry&& other) noexcept;
  TempEntry& operator=(TempEntry&& other) noexcept;
  TempEntry(const TempEntry&) = delete;
  TempEntry& operator=(const TempEntry&) = delete;
  ~TempEntry();

  /// The entry's path; empty once discarded or renamed.
  const std::string& path() const { return path_; }
  /// A file: open read-write. A directory: open read-only (it carries the lock).
  int fd() const { return fd_; }
  bool is_directory() const { return directory_; }

  /// Closes the entry and renames it to `final_path` (replacing a file there). On failure the
  /// entry is removed and the error names `final_path`.
  Status close_and_rename(const std::string& final_path);
  /// Removes the entry now (a directory with the files in it).
  void discard();

 private:
  friend Result<TempEntry> create_entry(const std::filesystem::path&, std::string_view, bool);
  std::string path_;
  int fd_ = -1;
  int slot_ = -1;
  bool directory_ = false;
};

/// Creates an empty temporary file beside `target` (whose directory must exist). `tag` tells
/// the entries of one writer apart ("part", "data"). Errors: kNotFound (no such directory),
/// kIoError (not writable).
Result<TempEntry> create_temp_file(const std::filesystem::path& target, std::string_view tag);
/// Creates an empty temporary directory beside `target` (or, with `inside`, in `target`
/// itself, which must be a directory). Its files are removed with it.
Result<TempEntry> create_temp_dir(const std::filesystem::path& target, bool inside = false);

/// Removes the stale temporary entries of `target` (see the file comment). Returns how many.
int remove_stale(const std::filesystem::path& target);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every registered temporary
/// entry and then end the process by the same signal (so the exit status says which). Call once
/// from main(); idempotent.
void install_cleanup_handlers();

}  // namespace t3dv::temp_files
