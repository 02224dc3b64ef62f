// Memory and pread-backed byte sources for the reader.
#include "byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace t3dv::container_detail {
namespace {

class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::span<const std::uint8_t> b) : b_(b) {}
  std::uint64_t size() const override { return b_.size(); }
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override {
    if (bytes) std::memcpy(out, b_.data() + offset, bytes);
    return {};
  }
  std::span<const std::uint8_t> view(std::uint64_t offset, std::uint64_t bytes) const override {
    return b_.subspan(offset, bytes);
  }

 private:
  std::span<const std::uint8_t> b_;
};

class FileSource final : public ByteSource {
 public:
  FileSource(int fd, std::uint64_t size, std::string path)
      : fd_(fd), size_(size), path_(std::move(path)) {}
  ~FileSource() override { ::close(fd_); }
  std::uint64_t size() const override { return size_; }
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override {
    std::uint64_t done = 0;
    while (done < bytes) {
      const ssize_t n = ::pread(fd_, out + done, std::size_t(bytes - done), off_t(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        return io_error(
            path_ + ": read of " + std::to_string(bytes) + " bytes at byte " +
            std::to_string(offset) + " failed" +
            (n < 0 ? std::string(": ") + std::strerror(errno) : std::string(" (file shrank)")));
      }
      done += std::uint64_t(n);
    }
    return {};
  }
  std::span<const std::uint8_t> view(std::uint64_t, std::uint64_t) const override { return {}; }

 private:
  int fd_;
  std::uint64_t size_;
  std::string path_;
};

}  // namespace

std::unique_ptr<ByteSource> memory_source(std::span<const std::uint8_t> bytes) {
  return std::make_unique<MemorySource>(bytes);
}

Result<std::unique_ptr<ByteSource>> file_source(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) return not_found(path + ": no such file");
    return io_error(path + ": " + std::strerror(e));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return io_error(path + ": not a regular file");
  }
  return std::unique_ptr<ByteSource>(
      std::make_unique<FileSource>(fd, std::uint64_t(st.st_size), path));
}

}  // namespace t3dv::container_detail
