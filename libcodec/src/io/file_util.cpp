// Whole-file reads with a size cap, and atomic writes (temporary file + rename) so that a
// failed write never leaves a damaged file under the final name.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "t3dv/internal/temp_files.h"
#include "t3dv/io.h"

namespace t3dv {

Result<std::vector<std::uint8_t>> read_file_bytes(const std::string& path,
                                                  std::uint64_t max_bytes) {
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
  if (std::uint64_t(st.st_size) > max_bytes) {
    ::close(fd);
    return limit_exceeded(path + ": file is " + std::to_string(st.st_size) +
                          " bytes, more than the limit of " + std::to_string(max_bytes));
  }
  std::vector<std::uint8_t> bytes(std::size_t(st.st_size));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return io_error(path + ": read failed at byte " + std::to_string(got));
    }
    got += std::size_t(n);
  }
  ::close(fd);
  return bytes;
}

Status write_file_atomic(const std::string& path, const void* data, std::size_t size) {
  T3DV_ASSIGN_OR_RETURN(temp_files::TempEntry tmp, temp_files::create_temp_file(path, "part"));
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(tmp.fd(), p + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return io_error(path + ": write failed: " + std::strerror(errno));
    done += std::size_t(n);
  }
  return tmp.close_and_rename(path);
}

}  // namespace t3dv
