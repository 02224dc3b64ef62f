// Where a ContainerReader's bytes come from: a caller's memory span, a file (read with portable
// C++ streams, so that reading frame i touches only the byte ranges it needs), or a caller's
// RandomAccessInput.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/status.h"

namespace t3dv::container_detail {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::uint64_t size() const = 0;
  /// Copies [offset, offset + bytes) to out. Precondition: the range lies inside size().
  virtual Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const = 0;
  /// The bytes in place when the source is memory, else an empty span.
  virtual std::span<const std::uint8_t> view(std::uint64_t offset, std::uint64_t bytes) const = 0;
};

std::unique_ptr<ByteSource> memory_source(std::span<const std::uint8_t> bytes);

/// The bytes of a push stream (spec/t3dv-format.md §6.4): appended in file order, kept in fixed
/// blocks so that appending never moves what has arrived. size() is the bytes arrived so far; a
/// read past them fails with kNeedMoreInput (callers check first; this is the safety net that
/// keeps the reader from ever using a byte that has not arrived). Appending and reading may
/// happen on different threads.
class GrowingSource final : public ByteSource {
 public:
  explicit GrowingSource(std::string name) : name_(std::move(name)) {}
  std::uint64_t size() const override;
  Status read(std::uint64_t offset, std::uint64_t bytes, std::uint8_t* out) const override;
  std::span<const std::uint8_t> view(std::uint64_t, std::uint64_t) const override { return {}; }
  void append(std::span<const std::uint8_t> bytes);

 private:
  static constexpr std::size_t kBlockBytes = std::size_t(1) << 20;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<std::uint8_t[]>> blocks_;
  std::uint64_t size_ = 0;
  std::string name_;
};
/// Opens a regular file. Errors: kNotFound, kIoError.
Result<std::unique_ptr<ByteSource>> file_source(const std::string& path);
/// A caller's input; `name` is used in messages.
std::unique_ptr<ByteSource> input_source(std::unique_ptr<RandomAccessInput> input,
                                         const std::string& name);

}  // namespace t3dv::container_detail
