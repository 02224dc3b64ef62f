// Memory, file and caller-input byte sources for the reader. Files are read with std::ifstream
// (no POSIX calls, so the decode path builds on any C++20 platform); a mutex makes a shared
// source's seek + read pairs atomic, as pread was.
#include "byte_source.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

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
  FileSource(std::ifstream in, std::uint64_t size, std::string path)
      : in_(std::move(in)), size_(size), path_(std::move(path)) {}
  std::uint64_t size() const override { return size_; }
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    in_.clear();
    in_.seekg(std::streamoff(offset));
    std::uint64_t done = 0;
    while (in_ && done < bytes) {
      // read() takes a std::streamsize; large ranges go in pieces.
      const std::uint64_t piece = std::min<std::uint64_t>(bytes - done, 1ull << 30);
      in_.read(reinterpret_cast<char*>(out + done), std::streamsize(piece));
      done += std::uint64_t(in_.gcount());
    }
    if (done != bytes) {
      return io_error(path_ + ": read of " + std::to_string(bytes) + " bytes at byte " +
                      std::to_string(offset) + " failed (" + std::to_string(done) +
                      " bytes read; the file shrank or cannot be read)");
    }
    return {};
  }
  std::span<const std::uint8_t> view(std::uint64_t, std::uint64_t) const override { return {}; }

 private:
  mutable std::mutex mutex_;
  mutable std::ifstream in_;
  std::uint64_t size_;
  std::string path_;
};

class InputSource final : public ByteSource {
 public:
  InputSource(std::unique_ptr<RandomAccessInput> in, std::string name)
      : in_(std::move(in)), size_(in_->size()), name_(std::move(name)) {}
  std::uint64_t size() const override { return size_; }
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override {
    if (bytes == 0) return {};
    const Status s = in_->read(offset, bytes, out);
    if (s.ok()) return s;
    return Status(s.code(), name_ + ": read of " + std::to_string(bytes) + " bytes at byte " +
                                std::to_string(offset) + " failed: " + s.message());
  }
  std::span<const std::uint8_t> view(std::uint64_t, std::uint64_t) const override { return {}; }

 private:
  std::unique_ptr<RandomAccessInput> in_;
  std::uint64_t size_;
  std::string name_;
};

}  // namespace

std::unique_ptr<ByteSource> memory_source(std::span<const std::uint8_t> bytes) {
  return std::make_unique<MemorySource>(bytes);
}

Result<std::unique_ptr<ByteSource>> file_source(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) return not_found(path + ": no such file");
  if (ec) return io_error(path + ": " + ec.message());
  if (st.type() != fs::file_type::regular) return io_error(path + ": not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return io_error(path + ": " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) return io_error(path + ": cannot be opened for reading");
  return std::unique_ptr<ByteSource>(
      std::make_unique<FileSource>(std::move(in), std::uint64_t(size), path));
}

std::unique_ptr<ByteSource> input_source(std::unique_ptr<RandomAccessInput> input,
                                         const std::string& name) {
  return std::make_unique<InputSource>(std::move(input), name);
}

std::uint64_t GrowingSource::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return size_;
}

Status GrowingSource::read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (offset > size_ || bytes > size_ - offset) {
    return Status(StatusCode::kNeedMoreInput, name_ + ": bytes " + std::to_string(offset) + " to " +
                                                  std::to_string(offset + bytes) +
                                                  " have not arrived (" + std::to_string(size_) +
                                                  " so far)");
  }
  while (bytes > 0) {
    const std::size_t block = std::size_t(offset / kBlockBytes);
    const std::size_t at = std::size_t(offset % kBlockBytes);
    const std::size_t n = std::size_t(std::min<std::uint64_t>(bytes, kBlockBytes - at));
    std::memcpy(out, blocks_[block].get() + at, n);
    out += n;
    offset += n;
    bytes -= n;
  }
  return {};
}

void GrowingSource::append(std::span<const std::uint8_t> bytes) {
  const std::lock_guard<std::mutex> lock(mutex_);
  while (!bytes.empty()) {
    const std::size_t at = std::size_t(size_ % kBlockBytes);
    if (at == 0 && size_ / kBlockBytes == blocks_.size())
      blocks_.push_back(std::make_unique_for_overwrite<std::uint8_t[]>(kBlockBytes));
    const std::size_t n = std::min(bytes.size(), kBlockBytes - at);
    std::memcpy(blocks_.back().get() + at, bytes.data(), n);
    bytes = bytes.subspan(n);
    size_ += n;
  }
}

}  // namespace t3dv::container_detail
