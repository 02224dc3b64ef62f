// Exact nearest-voxel distances between two occupied-voxel sets.
//
// Queries run over the target's occupied voxels only. The query set is walked block by block
// (4³ voxels); for each query block the 27 surrounding target blocks are fetched once from the
// hash index, and every query voxel tests the voxel offsets of squared length < 25 in
// increasing order against their masks: the first hit is the nearest voxel. Offsets that short
// never leave the 27 blocks. The voxels none hits (the nearest voxel is 5 or more voxels away;
// common only when a coding is badly off) are searched together per query block over the
// target's blocks (FarSearch). Distances are integers, so the result does not depend on the
// search order.
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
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

/// Where offset k of sorted_offsets() lands from voxel `bit` of a block: which of the 27
/// neighbourhood blocks (z, y, x in -1..1 → 9·(z+1) + 3·(y+1) + (x+1)) and which voxel in it.
/// Looked up instead of computed because the scan below tests hundreds of offsets per voxel.
struct Probe {
  std::uint8_t block, bit;
};

/// probes()[64 · k + bit]: offset k from voxel `bit` (offset-major, so that a scan's first
/// offsets, for every voxel, share a few cache lines).
const std::vector<Probe>& probes() {
  static const std::vector<Probe> table = [] {
    const std::vector<Offset>& offsets = sorted_offsets();
    std::vector<Probe> t(offsets.size() * 64);
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      for (int bit = 0; bit < 64; ++bit) {
        const int x = (bit & 3) + offsets[k].dx, y = ((bit >> 2) & 3) + offsets[k].dy,
                  z = (bit >> 4) + offsets[k].dz;  // each in [-4, 7]
        const int block = ((z >> 2) + 1) * 9 + ((y >> 2) + 1) * 3 + ((x >> 2) + 1);
        t[64 * k + std::size_t(bit)] = {std::uint8_t(block),
                                        std::uint8_t((x & 3) | (y & 3) << 2 | (z & 3) << 4)};
      }
    }
    return t;
  }();
  return table;
}

/// nanoflann adaptor over the centres of the target's blocks (voxel units, held as doubles:
/// integers plus 1.5, exact).
struct BlockCloud {
  std::vector<std::array<double, 3>> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using BlockKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, BlockCloud>,
                                        BlockCloud, 3>;

/// Every voxel of a block lies within this distance of the block's centre (√3 · 1.5 ≈ 2.598,
/// rounded up so that bounds built from it stay conservative).
constexpr double kBlockRadius = 2.6;

/// The search for query voxels with no target voxel within the 27-block neighbourhood, one
/// query block at a time. A kd-tree over the target's block centres (built on first use, a
/// sixteenth or less of the voxels) gives the target block nearest the query block; its voxels
/// bound each query voxel's distance, so every target block that can hold a nearer voxel has
/// its centre within that bound plus two block radii. Those blocks are searched exactly,
/// nearest first, skipping a block whose every voxel is farther than the best found. The
/// distances themselves are integers, so the result does not depend on the search order.
class FarSearch {
 public:
  explicit FarSearch(const VoxelSet& to) : to_(to) {}

  /// Squared distances of `n` query voxels (coordinates xs, ys, zs) of the query block with
  /// centre (cx, cy, cz) to their nearest target voxels, into out.
  void resolve(const double centre[3], const std::int64_t* xs, const std::int64_t* ys,
               const std::int64_t* zs, int n, std::int64_t* out) {
    if (!tree_) build();
    std::uint32_t first = 0;
    double d2 = 0;
    tree_->knnSearch(centre, 1, &first, &d2);
    std::int64_t bound = 0;
    // skip[i]: a block whose centre lies farther than this (squared) from voxel i holds no
    // voxel nearer than out[i]: (sqrt(out) + block radius)², the bound test without a root.
    std::array<double, 64> skip;
    auto set_skip = [&](int i) {
      const double r = std::sqrt(double(out[i])) + kBlockRadius;
      skip[std::size_t(i)] = r * r;
    };
    for (int i = 0; i < n; ++i) {
      out[i] = block_distance(first, xs[i], ys[i], zs[i], std::numeric_limits<std::int64_t>::max());
      bound = std::max(bound, out[i]);
      set_skip(i);
    }
    const double radius = std::sqrt(double(bound)) + 2 * kBlockRadius;
    matches_.clear();
    nanoflann::SearchParams params;
    params.sorted = true;
    tree_->radiusSearch(centre, radius * radius, matches_, params);
    for (const auto& [block, centre_d2] : matches_) {
      const double reach = std::sqrt(centre_d2) - 2 * kBlockRadius;
      // Sorted by centre distance: once no voxel of the query block can be nearer than a
      // candidate's lower bound, no later candidate can help either.
      bool useful = false;
      for (int i = 0; i < n; ++i) useful = useful || reach <= 0 || reach * reach <= double(out[i]);
      if (!useful) break;
      if (block == first) continue;
      const auto& c = cloud_.pts[block];
      for (int i = 0; i < n; ++i) {
        const double dx = double(xs[i]) - c[0], dy = double(ys[i]) - c[1],
                     dz = double(zs[i]) - c[2];
        if (dx * dx + dy * dy + dz * dz > skip[std::size_t(i)]) continue;
        const std::int64_t d = block_distance(block, xs[i], ys[i], zs[i], out[i]);
        if (d < out[i]) {
          out[i] = d;
          set_skip(i);
        }
      }
    }
  }

 private:
  void build() {
    for (const VoxelSet::Block& b : to_.blocks()) {
      cloud_.pts.push_back({double(block_origin(block_x(b.key))) + 1.5,
                            double(block_origin(block_y(b.key))) + 1.5,
                            double(block_origin(block_z(b.key))) + 1.5});
    }
    tree_ = std::make_unique<BlockKdTree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(8));
  }
  /// min(best, the squared distance of (x, y, z) to the nearest voxel of target block i).
  std::int64_t block_distance(std::size_t i, std::int64_t x, std::int64_t y, std::int64_t z,
                              std::int64_t best) const {
    const VoxelSet::Block& b = to_.blocks()[i];
    const std::int64_t ox = block_origin(block_x(b.key)), oy = block_origin(block_y(b.key)),
                       oz = block_origin(block_z(b.key));
    for (std::uint64_t m = b.mask; m; m &= m - 1) {
      const int bit = std::countr_zero(m);
      best = std::min(best, squared_distance({x, y, z}, {ox + (bit & 3), oy + ((bit >> 2) & 3),
                                                         oz + (bit >> 4)}));
    }
    return best;
  }

  const VoxelSet& to_;
  BlockCloud cloud_;
  std::unique_ptr<BlockKdTree> tree_;
  std::vector<std::pair<std::uint32_t, double>> matches_;
};

}  // namespace

std::vector<std::int64_t> nearest_squared_distances(const VoxelSet& from, const VoxelSet& to) {
  std::vector<std::int64_t> out;
  out.reserve(from.size());
  if (to.empty()) return out;  // precondition violated; nothing sensible to return
  const std::vector<Offset>& offsets = sorted_offsets();
  const std::vector<Probe>& probe_table = probes();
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
    // With no target voxel in the 27 blocks, every voxel of the block is far: skip the scan.
    bool near_any = false;
    for (std::uint64_t mk : masks) near_any = near_any || mk != 0;
    int far_n = 0;
    std::array<std::int64_t, 64> fx, fy, fz, fd;
    std::array<std::size_t, 64> fslot;
    const std::int64_t ox = block_origin(bx), oy = block_origin(by), oz = block_origin(bz);
    for (std::uint64_t m = qb.mask; m; m &= m - 1) {
      const int bit = std::countr_zero(m);
      if ((own >> bit) & 1) {
        out.push_back(0);
        continue;
      }
      const int lx = bit & 3, ly = (bit >> 2) & 3, lz = bit >> 4;
      // Offsets in increasing squared length: the first occupied one is the nearest voxel.
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      if (near_any) {
        const Probe* probe = probe_table.data() + bit;
        for (std::size_t k = 0; k < offsets.size(); ++k, probe += 64) {
          if ((masks[probe->block] >> probe->bit) & 1) {
            best = offsets[k].d2;
            break;
          }
        }
      }
      if (best == std::numeric_limits<std::int64_t>::max()) {  // nothing within the margin
        fx[std::size_t(far_n)] = ox + lx;
        fy[std::size_t(far_n)] = oy + ly;
        fz[std::size_t(far_n)] = oz + lz;
        fslot[std::size_t(far_n)] = out.size();
        ++far_n;
      }
      out.push_back(best);
    }
    if (far_n > 0) {
      const double centre[3] = {double(ox) + 1.5, double(oy) + 1.5, double(oz) + 1.5};
      far.resolve(centre, fx.data(), fy.data(), fz.data(), far_n, fd.data());
      for (int i = 0; i < far_n; ++i) out[fslot[std::size_t(i)]] = fd[std::size_t(i)];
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
