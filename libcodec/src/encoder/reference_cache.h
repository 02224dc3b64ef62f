// ReferenceCache: each frame's reference voxels, kept across the encoder's stages. Every trial
// that re-codes a frame against another keyframe measures it against the same voxels, which
// cost as much as a third of the metric to rebuild.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "frame_coding.h"

namespace t3dv::encoder_detail {

class ReferenceCache {
 public:
  /// Holds references up to `budget_bytes` (least recently used first out); 0 keeps none.
  explicit ReferenceCache(std::size_t budget_bytes) : budget_(budget_bytes) {}

  /// Frame `frame`'s reference, from the cache or made by `make` (outside the lock: two
  /// threads may both make one, and the results are equal). Thread-safe. Errors: make's.
  Result<std::shared_ptr<const FrameReference>> get(
      std::uint32_t frame, const std::function<Result<FrameReference>()>& make);

  std::size_t bytes() const;

 private:
  struct Entry {
    std::shared_ptr<const FrameReference> reference;
    std::size_t bytes = 0;
    std::list<std::uint32_t>::iterator lru;
  };
  mutable std::mutex mutex_;
  std::size_t budget_ = 0, bytes_ = 0;
  std::unordered_map<std::uint32_t, Entry> entries_;
  std::list<std::uint32_t> lru_;  // most recently used first
};

}  // namespace t3dv::encoder_detail
