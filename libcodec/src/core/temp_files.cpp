#include "t3dv/internal/temp_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <random>

namespace t3dv::temp_files {
namespace {

namespace fs = std::filesystem;

// --- the registry the signal handlers read --------------------------------------------------
// Fixed storage, lock-free slots: a handler may run at any point of the owner's code, so it
// reads nothing that needs a lock or an allocation. A slot is free (0), being written (1) or
// holds a path (2); only state 2 is read by a handler.
constexpr int kSlots = 128;
struct Slot {
  std::atomic<int> state{0};
  bool directory = false;
  char path[PATH_MAX] = {};
};
Slot g_slots[kSlots];

int register_path(const std::string& path, bool directory) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].directory = directory;
    g_slots[i].state.store(2);
    return i;
  }
  return -1;  // table full: the entry is still removed by its owner or, later, as stale
}

void unregister_path(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

/// Removes a directory holding only files, with async-signal-safe calls only (getdents64
/// instead of opendir, which allocates).
void remove_flat_directory_signal_safe(const char* path) {
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    alignas(8) char buf[4096];
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        // struct linux_dirent64: u64 ino, s64 off, u16 reclen, u8 type, char name[].
        unsigned short reclen;
        std::memcpy(&reclen, buf + off + 16, sizeof reclen);
        const char* name = buf + off + 19;
        if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0) ::unlinkat(fd, name, 0);
        off += reclen;
      }
    }
    ::close(fd);
  }
  ::rmdir(path);
}

void remove_registered(int sig) {
  for (Slot& s : g_slots) {
    if (s.state.load() != 2) continue;
    if (s.directory) {
      remove_flat_directory_signal_safe(s.path);
    } else {
      ::unlink(s.path);
    }
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// --- names ------------------------------------------------------------------------------------

std::string entry_prefix(const fs::path& target) {
  std::string p(1, '.');  // built by appends: g++ 12 -Wrestrict false positive on "." + str
  p.append(target.filename().string()).append(1, '.');
  return p;
}

/// The writer pid of a temporary entry of `target` named `name`, or -1 when the name is not one.
long owner_pid(const std::string& name, const std::string& prefix) {
  if (name.size() <= prefix.size() + kSuffix.size() || name.compare(0, prefix.size(), prefix) ||
      name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix))
    return -1;
  // <tag>.<pid>.<random> between prefix and suffix
  const std::string mid = name.substr(prefix.size(), name.size() - prefix.size() - kSuffix.size());
  const auto last = mid.rfind('.');
  if (last == std::string::npos || last == 0) return -1;
  const auto before = mid.rfind('.', last - 1);
  if (before == std::string::npos) return -1;
  const std::string pid = mid.substr(before + 1, last - before - 1);
  if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stol(pid);
}

bool process_alive(long pid) {
  if (pid == long(::getpid())) return true;
  return ::kill(pid_t(pid), 0) == 0 || errno == EPERM;
}

bool is_existing_directory(const fs::path& dir) {
  struct stat st {};
  return ::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

fs::path parent_of(const fs::path& target) {
  return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

}  // namespace

// --- TempEntry --------------------------------------------------------------------------------

TempEntry::TempEntry(TempEntry&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(other.fd_),
      slot_(other.slot_),
      directory_(other.directory_) {
  other.path_.clear();
  other.fd_ = -1;
  other.slot_ = -1;
}

TempEntry& TempEntry::operator=(TempEntry&& other) noexcept {
  if (this != &other) {
    discard();
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    slot_ = other.slot_;
    directory_ = other.directory_;
    other.path_.clear();
    other.fd_ = -1;
    other.slot_ = -1;
  }
  return *this;
}

TempEntry::~TempEntry() {
  discard();
}

void TempEntry::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!path_.empty()) {
    std::error_code ec;
    if (directory_) {
      fs::remove_all(path_, ec);
    } else {
      ::unlink(path_.c_str());
    }
  }
  unregister_path(slot_);
  slot_ = -1;
  path_.clear();
}

Status TempEntry::close_and_rename(const std::string& final_path) {
  if (path_.empty()) return internal_error(final_path + ": temporary entry already gone");
  if (fd_ >= 0 && ::close(fd_) != 0) {
    const int e = errno;
    fd_ = -1;
    discard();
    return io_error(final_path + ": close failed: " + std::strerror(e));
  }
  fd_ = -1;
  if (::rename(path_.c_str(), final_path.c_str()) != 0) {
    const int e = errno;
    discard();
    return io_error(final_path + ": rename failed: " + std::strerror(e));
  }
  unregister_path(slot_);
  slot_ = -1;
  path_.clear();
  return {};
}

// --- creation and stale removal ---------------------------------------------------------------

Result<TempEntry> create_entry(const fs::path& target, std::string_view tag, bool directory) {
  const fs::path dir = parent_of(target);
  if (!is_existing_directory(dir))
    return not_found(target.string() + ": directory " + dir.string() + " does not exist");
  remove_stale(target);
  std::random_device rd;
  const std::string prefix = entry_prefix(target);
  for (int attempt = 0; attempt < 16; ++attempt) {
    std::string name = prefix;
    name.append(tag).append(1, '.').append(std::to_string(::getpid())).append(1, '.');
    name.append(std::to_string(rd() % 1000000000u)).append(kSuffix);
    const std::string p = (dir / name).string();
    int fd = -1;
    if (directory) {
      if (::mkdir(p.c_str(), 0755) == 0) fd = ::open(p.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    } else {
      fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    }
    if (fd >= 0) {
      ::flock(fd, LOCK_EX | LOCK_NB);  // fresh entry: nobody else can hold it
      TempEntry e;
      e.path_ = p;
      e.fd_ = fd;
      e.directory_ = directory;
      e.slot_ = register_path(p, directory);
      return e;
    }
    if (errno != EEXIST) {
      const int err = errno;
      if (directory) ::rmdir(p.c_str());
      return io_error(target.string() + ": cannot create a temporary " +
                      (directory ? "directory" : "file") + " in " + dir.string() + ": " +
                      std::strerror(err));
    }
  }
  return io_error(target.string() + ": cannot create a unique temporary name");
}

Result<TempEntry> create_temp_file(const fs::path& target, std::string_view tag) {
  return create_entry(target, tag, false);
}

Result<TempEntry> create_temp_dir(const fs::path& target, bool inside) {
  if (!inside) return create_entry(target, "dir", true);
  std::error_code ec;
  if (!fs::is_directory(target, ec)) return not_found(target.string() + ": not a directory");
  // An entry named after the directory, inside it: ".<dir>.staged.<pid>.<n>.t3dv-tmp".
  return create_entry(target / target.filename(), "staged", true);
}

int remove_stale(const fs::path& target) {
  const fs::path dir = parent_of(target);
  const std::string prefix = entry_prefix(target);
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = owner_pid(name, prefix);
    if (pid <= 0 || process_alive(pid)) continue;
    const std::string p = it->path().string();
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    const bool free_lock = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    struct stat st {};
    const bool is_dir = ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
    if (free_lock) {
      std::error_code rec;
      if (is_dir ? fs::remove_all(p, rec) > 0 : ::unlink(p.c_str()) == 0) ++removed;
    }
    ::close(fd);
  }
  return removed;
}

void install_cleanup_handlers() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction sa {};
  sa.sa_handler = remove_registered;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal ignored by the parent (nohup, a shell's background job) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace t3dv::temp_files
