// FrameCache: per-frame values the encoder rebuilds in every trial that re-codes a frame (its
// reference voxels, its surface target), kept across stages in a byte budget. Every value is
// a pure function of the frame, so a hit gives exactly what a rebuild would.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "t3dv/status.h"

namespace t3dv::encoder_detail {

template <typename T>
class FrameCache {
 public:
  /// Holds values up to `budget_bytes` (least recently used first out; 0 keeps none), a
  /// value's size given by `bytes_of`.
  FrameCache(std::size_t budget_bytes, std::function<std::size_t(const T&)> bytes_of)
      : budget_(budget_bytes), bytes_of_(std::move(bytes_of)) {}

  /// Frame `frame`'s value, from the cache or made by `make` (outside the lock: two threads
  /// may both make one, and the results are equal). Thread-safe. Errors: make's.
  Result<std::shared_ptr<const T>> get(std::uint32_t frame,
                                       const std::function<Result<T>()>& make) {
    if (std::shared_ptr<const T> hit = find(frame)) return hit;
    T3DV_ASSIGN_OR_RETURN(T made, make());
    auto value = std::make_shared<const T>(std::move(made));
    const std::size_t bytes = sizeof(T) + bytes_of_(*value);
    std::lock_guard<std::mutex> lock(mutex_);
    if (bytes > budget_ || entries_.count(frame)) return value;
    while (bytes_ + bytes > budget_ && !lru_.empty()) {
      auto old = entries_.find(lru_.back());
      bytes_ -= old->second.bytes;
      entries_.erase(old);
      lru_.pop_back();
    }
    lru_.push_front(frame);
    entries_[frame] = Entry{value, bytes, lru_.begin()};
    bytes_ += bytes;
    return value;
  }

  /// Drops every value (the memory is freed once no caller holds one). Thread-safe.
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.clear();
    lru_.clear();
    bytes_ = 0;
  }

  /// The cached value of `frame`, or null. Thread-safe.
  std::shared_ptr<const T> find(std::uint32_t frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(frame);
    if (it == entries_.end()) return nullptr;
    lru_.splice(lru_.begin(), lru_, it->second.lru);
    return it->second.value;
  }

 private:
  struct Entry {
    std::shared_ptr<const T> value;
    std::size_t bytes = 0;
    std::list<std::uint32_t>::iterator lru;
  };
  std::mutex mutex_;
  std::size_t budget_ = 0, bytes_ = 0;
  std::function<std::size_t(const T&)> bytes_of_;
  std::unordered_map<std::uint32_t, Entry> entries_;
  std::list<std::uint32_t> lru_;  // most recently used first
};

}  // namespace t3dv::encoder_detail
