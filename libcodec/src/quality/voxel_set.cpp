// VoxelSet: occupied voxels as sorted 4³ blocks plus an open-addressing hash index.
#include <algorithm>
#include <bit>

#include "block_key.h"
#include "t3dv/quality.h"

namespace t3dv {

using namespace quality_detail;

VoxelSet VoxelSet::from_blocks(std::vector<Block> blocks) {
  VoxelSet s;
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.key < b.key; });
  s.blocks_ = std::move(blocks);
  // Load factor <= 1/2 keeps probe sequences short.
  int bits = 4;
  while ((std::size_t(1) << bits) < 2 * s.blocks_.size()) ++bits;
  s.table_shift_ = 64 - bits;
  const std::size_t size = std::size_t(1) << bits;
  s.table_keys_.assign(size, kEmptyKey);
  s.table_masks_.assign(size, 0);
  for (const Block& b : s.blocks_) {
    s.count_ += std::size_t(std::popcount(b.mask));
    std::size_t i = hash_slot(b.key, s.table_shift_);
    while (s.table_keys_[i] != kEmptyKey) i = (i + 1) & (size - 1);
    s.table_keys_[i] = b.key;
    s.table_masks_[i] = b.mask;
  }
  return s;
}

Result<VoxelSet> VoxelSet::from_voxels(const std::vector<Voxel>& voxels) {
  std::vector<Block> blocks;
  blocks.reserve(voxels.size());
  for (const Voxel& v : voxels) {
    if (!in_voxel_range(v.x) || !in_voxel_range(v.y) || !in_voxel_range(v.z)) {
      return limit_exceeded("voxel coordinate out of the metric's range ±2^22");
    }
    blocks.push_back(
        {block_key_of(v.x, v.y, v.z), std::uint64_t(1) << block_bit_of(v.x, v.y, v.z)});
  }
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.key < b.key; });
  std::vector<Block> merged;
  for (const Block& b : blocks) {
    if (!merged.empty() && merged.back().key == b.key) {
      merged.back().mask |= b.mask;
    } else {
      merged.push_back(b);
    }
  }
  return from_blocks(std::move(merged));
}

std::uint64_t VoxelSet::block_mask(std::uint64_t key) const {
  if (table_keys_.empty()) return 0;
  const std::size_t m = table_keys_.size() - 1;
  for (std::size_t i = hash_slot(key, table_shift_);; i = (i + 1) & m) {
    const std::uint64_t k = table_keys_[i];
    if (k == key) return table_masks_[i];
    if (k == kEmptyKey) return 0;
  }
}

bool VoxelSet::contains(const Voxel& v) const {
  if (!in_voxel_range(v.x) || !in_voxel_range(v.y) || !in_voxel_range(v.z)) return false;
  return (block_mask(block_key_of(v.x, v.y, v.z)) >> block_bit_of(v.x, v.y, v.z)) & 1;
}

std::vector<Voxel> VoxelSet::voxels() const {
  std::vector<Voxel> out;
  out.reserve(count_);
  for (const Block& b : blocks_) {
    const std::int64_t x0 = block_origin(block_x(b.key)), y0 = block_origin(block_y(b.key)),
                       z0 = block_origin(block_z(b.key));
    for (std::uint64_t m = b.mask; m; m &= m - 1) {
      const int bit = std::countr_zero(m);
      out.push_back({x0 + (bit & 3), y0 + ((bit >> 2) & 3), z0 + (bit >> 4)});
    }
  }
  return out;
}

}  // namespace t3dv
