// Exact nearest-voxel distances between two occupied-voxel sets.
//
// Queries run over the target's occupied voxels only. The query set is walked block by block
// (4³ voxels); for each query block the 27 surrounding target blocks are fetched once from the
// hash index, and every query voxel scans their set bits in order of a lower bound on the
// distance. Any target voxel outside those 27 blocks is at least 5 voxels away, so a best
// squared distance <= 25 is exact; otherwise (rare: the sets are far apart) the query falls
// back to a kd-tree over the target's voxels. All arithmetic is on integers (the kd-tree uses
// doubles holding integers below 2^53, which is exact), so the result does not depend on the
// search order.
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
constexpr std::int64_t kNeighbourhoodMargin = 5;

/// For each local voxel position (0..63), the 27 neighbour blocks sorted by the squared lower
/// bound of the distance from that voxel to any voxel of the block.
struct NeighbourOrder {
  struct Entry {
    std::uint8_t block;  ///< (oz + 1) * 9 + (oy + 1) * 3 + (ox + 1)
    std::uint8_t bound;  ///< squared lower bound
  };
  std::array<std::array<Entry, 27>, 64> order;

  NeighbourOrder() {
    auto gap = [](int o, int l) { return o < 0 ? l + 1 : o > 0 ? 4 - l : 0; };
    for (int bit = 0; bit < 64; ++bit) {
      const int lx = bit & 3, ly = (bit >> 2) & 3, lz = bit >> 4;
      auto& row = order[std::size_t(bit)];
      for (int k = 0; k < 27; ++k) {
        const int ox = k % 3 - 1, oy = (k / 3) % 3 - 1, oz = k / 9 - 1;
        const int gx = gap(ox, lx), gy = gap(oy, ly), gz = gap(oz, lz);
        row[std::size_t(k)] = {std::uint8_t(k), std::uint8_t(gx * gx + gy * gy + gz * gz)};
      }
      std::stable_sort(row.begin(), row.end(),
                       [](const Entry& a, const Entry& b) { return a.bound < b.bound; });
    }
  }
};

const NeighbourOrder& neighbour_order() {
  static const NeighbourOrder order;
  return order;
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
  const NeighbourOrder& order = neighbour_order();
  FarSearch far(to);
  std::array<std::uint64_t, 27> masks;
  for (const VoxelSet::Block& qb : from.blocks()) {
    const std::uint64_t bx = block_x(qb.key), by = block_y(qb.key), bz = block_z(qb.key);
    for (int k = 0; k < 27; ++k) {
      const std::uint64_t x = bx + std::uint64_t(k % 3) - 1, y = by + std::uint64_t(k / 3 % 3) - 1,
                          z = bz + std::uint64_t(k / 9) - 1;
      // Wrapped (out of range) coordinates hold no voxel.
      const bool valid = x <= kBlockCoordMask && y <= kBlockCoordMask && z <= kBlockCoordMask;
      masks[std::size_t(k)] = valid ? to.block_mask(pack_block(x, y, z)) : 0;
    }
    const std::uint64_t own = masks[13];
    for (std::uint64_t m = qb.mask; m; m &= m - 1) {
      const int bit = std::countr_zero(m);
      if ((own >> bit) & 1) {
        out.push_back(0);
        continue;
      }
      const int lx = bit & 3, ly = (bit >> 2) & 3, lz = bit >> 4;
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      for (const NeighbourOrder::Entry& e : order.order[std::size_t(bit)]) {
        if (e.bound >= best) break;  // sorted: no later block can do better
        const std::uint64_t nm = masks[e.block];
        if (!nm) continue;
        // Offset of the neighbour block's first voxel relative to the query voxel.
        const int dx0 = (e.block % 3 - 1) * 4 - lx, dy0 = (e.block / 3 % 3 - 1) * 4 - ly,
                  dz0 = (e.block / 9 - 1) * 4 - lz;
        for (std::uint64_t r = nm; r; r &= r - 1) {
          const int b = std::countr_zero(r);
          const int dx = dx0 + (b & 3), dy = dy0 + ((b >> 2) & 3), dz = dz0 + (b >> 4);
          best = std::min<std::int64_t>(best, dx * dx + dy * dy + dz * dz);
        }
      }
      if (best > kNeighbourhoodMargin * kNeighbourhoodMargin) {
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
