// Packing of 4×4×4 voxel blocks into 64-bit keys, shared by the voxel set, the voxelizer and
// the nearest-voxel search.
//
// A voxel coordinate v ∈ [-2^22, 2^22) lies in block v >> 2 ∈ [-2^20, 2^20); offset by 2^20 it
// fits 21 bits, and the key is z' << 42 | y' << 21 | x'. The top bit is always 0, so the
// all-ones word marks an empty hash slot. Sorting keys sorts blocks by (z, y, x).
#pragma once

#include <cstdint>

#include "t3dv/quality.h"

namespace t3dv::quality_detail {

inline constexpr int kBlockBits = 21;
inline constexpr std::int64_t kBlockOffset = std::int64_t(1) << (kBlockBits - 1);
inline constexpr std::uint64_t kBlockCoordMask = (std::uint64_t(1) << kBlockBits) - 1;
inline constexpr std::uint64_t kEmptyKey = ~std::uint64_t(0);

/// Block coordinates (already offset, each in [0, 2^21)) to a key.
inline std::uint64_t pack_block(std::uint64_t bx, std::uint64_t by, std::uint64_t bz) {
  return bz << (2 * kBlockBits) | by << kBlockBits | bx;
}
inline std::uint64_t block_x(std::uint64_t key) {
  return key & kBlockCoordMask;
}
inline std::uint64_t block_y(std::uint64_t key) {
  return (key >> kBlockBits) & kBlockCoordMask;
}
inline std::uint64_t block_z(std::uint64_t key) {
  return key >> (2 * kBlockBits);
}

/// Block key of a voxel. Precondition: coordinates within ±kMetricMaxVoxelCoord.
inline std::uint64_t block_key_of(std::int64_t x, std::int64_t y, std::int64_t z) {
  return pack_block(std::uint64_t((x >> 2) + kBlockOffset), std::uint64_t((y >> 2) + kBlockOffset),
                    std::uint64_t((z >> 2) + kBlockOffset));
}
/// Bit of a voxel inside its block's mask.
inline int block_bit_of(std::int64_t x, std::int64_t y, std::int64_t z) {
  return int((x & 3) | (y & 3) << 2 | (z & 3) << 4);
}
/// First voxel coordinate of an (offset) block coordinate.
inline std::int64_t block_origin(std::uint64_t b) {
  return (std::int64_t(b) - kBlockOffset) * 4;
}

inline bool in_voxel_range(std::int64_t v) {
  return v >= -kMetricMaxVoxelCoord && v < kMetricMaxVoxelCoord;
}

/// Fibonacci hashing into a table of 2^(64 - shift) slots.
inline std::size_t hash_slot(std::uint64_t key, int shift) {
  return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift);
}

}  // namespace t3dv::quality_detail
