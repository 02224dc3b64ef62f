#include "reference_cache.h"

namespace t3dv::encoder_detail {

Result<std::shared_ptr<const FrameReference>> ReferenceCache::get(
    std::uint32_t frame, const std::function<Result<FrameReference>()>& make) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(frame);
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      return it->second.reference;
    }
  }
  T3DV_ASSIGN_OR_RETURN(FrameReference made, make());
  auto reference = std::make_shared<const FrameReference>(std::move(made));
  const std::size_t bytes = sizeof(FrameReference) + reference->voxels.memory_bytes();
  std::lock_guard<std::mutex> lock(mutex_);
  if (bytes > budget_ || entries_.count(frame)) return reference;
  while (bytes_ + bytes > budget_ && !lru_.empty()) {
    auto old = entries_.find(lru_.back());
    bytes_ -= old->second.bytes;
    entries_.erase(old);
    lru_.pop_back();
  }
  lru_.push_front(frame);
  entries_[frame] = Entry{reference, bytes, lru_.begin()};
  bytes_ += bytes;
  return reference;
}

std::size_t ReferenceCache::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

}  // namespace t3dv::encoder_detail
