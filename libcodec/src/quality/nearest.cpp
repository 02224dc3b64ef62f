// Exact nearest-voxel distances between two occupied-voxel sets.
//
// Queries run over the target's occupied voxels only. The query set is walked block by block
// (4³ voxels); for each query block the 27 surrounding target blocks are fetched once from the
// hash index, and every query voxel tests the voxel offsets of squared length < 25 in
// increasing order against their masks: the first hit is the nearest voxel. Offsets that short
// never leave the 27 blocks. When none hits (the nearest voxel is 5 or more voxels away; rare
// unless the sets are far apart) the query falls back to a kd-tree over the target's voxels. All
// arithmetic is on integers (the kd-tree uses doubles holding integers below 2^53, which is exact),
// so the result does not depend on the search order.
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <limits>
#include <memory>

#include "block_key.h"
#include "t3dv/quality.h"

namespace t3dv {

using namespace quality_detail;

namespace {

/// Any target voxel outside the 3×3×3 block neighbourhood of a query voxel is at least this
/// far away (local coordinate l ∈ [0, 3]: min(l + 5, 8 − l) >= 5).
constexpr int kNeighbourhoodMargin = 5;

/// Every voxel offset with squared length below kNeighbourhoodMargin², sorted by squared
/// length. Each component lies in [-4, 4], so from any voxel of a block the offset stays
/// within the 27 surrounding blocks.
struct Offset {
  std::int8_t dx, dy, dz;
  std::uint8_t d2;
};

const std::vector<Offset>& sorted_offsets() {
  static const std::vector<Offset> offsets = [] {
    std::vector<Offset> v;
    for (int dz = -4; dz <= 4; ++dz) {
      for (int dy = -4; dy <= 4; ++dy) {
        for (int dx = -4; dx <= 4; ++dx) {
          const int d2 = dx * dx + dy * dy + dz * dz;
          if (d2 < kNeighbourhoodMargin * kNeighbourhoodMargin) {
            v.push_back({std::int8_t(dx), std::int8_t(dy), std::int8_t(dz), std::uint8_t(d2)});
          }
        }
      }
    }
    std::stable_sort(v.begin(), v.end(),
                     [](const Offset& a, const Offset& b) { return a.d2 < b.d2; });
    return v;
  }();
  return offsets;
}

/// nanoflann adaptor over voxel coordinates held as doubles.
struct VoxelCloud {
  std::vector<std::array<double, 3>> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using VoxelKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, VoxelCloud>,
                                        VoxelCloud, 3>;

/// The kd-tree fallback, built on first use.
class FarSearch {
 public:
  explicit FarSearch(const VoxelSet& to) : to_(to) {}
  std::int64_t nearest(std::int64_t x, std::int64_t y, std::int64_t z) {
    if (!tree_) {
      for (const Voxel& v : to_.voxels()) {
        cloud_.pts.push_back({double(v.x), double(v.y), double(v.z)});
      }
      tree_ =
          std::make_unique<VoxelKdTree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(8));
    }
    const double q[3] = {double(x), double(y), double(z)};
    std::uint32_t index = 0;
    double d2 = 0;
    tree_->knnSearch(q, 1, &index, &d2);
    // Recompute in integers rather than trusting the double (exact anyway below 2^53).
    const auto& p = cloud_.pts[index];
    return squared_distance({x, y, z},
                            {std::int64_t(p[0]), std::int64_t(p[1]), std::int64_t(p[2])});
  }

 private:
  const VoxelSet& to_;
  VoxelCloud cloud_;
  std::unique_ptr<VoxelKdTree> tree_;
};

}  // namespace

std::vector<std::int64_t> nearest_squared_distances(const VoxelSet& from, const VoxelSet& to) {
  std::vector<std::int64_t> out;
  out.reserve(from.size());
  if (to.empty()) return out;  // precondition violated; nothing sensible to return
  const std::vector<Offset>& offsets = sorted_offsets();
  FarSearch far(to);
  std::array<std::uint64_t, 27> masks;
  for (const VoxelSet::Block& qb : from.blocks()) {
    const std::uint64_t bx = block_x(qb.key), by = block_y(qb.key), bz = block_z(qb.key);
    const std::uint64_t own = to.block_mask(qb.key);
    if ((qb.mask & ~own) == 0) {  // every voxel of the block is in `to`: no search
      out.insert(out.end(), std::size_t(std::popcount(qb.mask)), 0);
      continue;
    }
    for (int k = 0; k < 27; ++k) {
      const std::uint64_t x = bx + std::uint64_t(k % 3) - 1, y = by + std::uint64_t(k / 3 % 3) - 1,
                          z = bz + std::uint64_t(k / 9) - 1;
      // Wrapped (out of range) coordinates hold no voxel.
      const bool valid = x <= kBlockCoordMask && y <= kBlockCoordMask && z <= kBlockCoordMask;
      masks[std::size_t(k)] = k == 13 ? own : valid ? to.block_mask(pack_block(x, y, z)) : 0;
    }
    for (std::uint64_t m = qb.mask; m; m &= m - 1) {
      const int bit = std::countr_zero(m);
      if ((own >> bit) & 1) {
        out.push_back(0);
        continue;
      }
      const int lx = bit & 3, ly = (bit >> 2) & 3, lz = bit >> 4;
      // Offsets in increasing squared length: the first occupied one is the nearest voxel.
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      for (const Offset& o : offsets) {
        const int x = lx + o.dx, y = ly + o.dy, z = lz + o.dz;  // in [-4, 7]
        const int block = ((z >> 2) + 1) * 9 + ((y >> 2) + 1) * 3 + ((x >> 2) + 1);
        if ((masks[std::size_t(block)] >> ((x & 3) | (y & 3) << 2 | (z & 3) << 4)) & 1) {
          best = o.d2;
          break;
        }
      }
      if (best == std::numeric_limits<std::int64_t>::max()) {  // nothing within the margin
        best = far.nearest(block_origin(bx) + lx, block_origin(by) + ly, block_origin(bz) + lz);
      }
      out.push_back(best);
    }
  }
  return out;
}

DirectedDistances directed_distances(const VoxelSet& from, const VoxelSet& to) {
  DirectedDistances d;
  d.count = from.size();
  if (to.empty()) return d;
  // The exact integer sum can pass 2^64 for distant large sets, so accumulate in 128 bits and
  // round once.
  __extension__ using u128 = unsigned __int128;
  u128 sum = 0;
  for (std::int64_t s : nearest_squared_distances(from, to)) {
    sum += u128(s);
    d.max_squared = std::max(d.max_squared, s);
  }
  d.sum_squared = double(sum);
  return d;
}

}  // namespace t3dv
