// Mesh → occupied voxels: the reference grid, the exact lattice sampling and the block set.
#include <algorithm>
#include <string>

#include "block_key.h"
#include "lattice.h"
#include "t3dv/quality.h"

namespace t3dv {

using namespace quality_detail;

namespace {

Vec3d to_double(const Vec3f& p) {
  return Vec3d(double(p.x()), double(p.y()), double(p.z()));
}

/// Growable open-addressing map block key → occupancy mask, with a one-entry cache because
/// consecutive lattice samples almost always fall in the same block.
class BlockAccumulator {
 public:
  BlockAccumulator() { rehash(10); }

  void add(std::int64_t x, std::int64_t y, std::int64_t z) {
    const std::uint64_t key = block_key_of(x, y, z);
    const std::uint64_t bit = std::uint64_t(1) << block_bit_of(x, y, z);
    if (key == last_key_) {
      *last_mask_ |= bit;
      return;
    }
    std::size_t i = slot(key);
    if (keys_[i] == kEmptyKey) {
      if (2 * (used_ + 1) > keys_.size()) {
        rehash(bits_ + 1);
        i = slot(key);
      }
      keys_[i] = key;
      ++used_;
    }
    masks_[i] |= bit;
    last_key_ = key;
    last_mask_ = &masks_[i];
  }

  std::vector<VoxelSet::Block> take() const {
    std::vector<VoxelSet::Block> out;
    out.reserve(used_);
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      if (keys_[i] != kEmptyKey) out.push_back({keys_[i], masks_[i]});
    }
    return out;
  }

 private:
  std::size_t slot(std::uint64_t key) const {
    const std::size_t m = keys_.size() - 1;
    std::size_t i = hash_slot(key, 64 - bits_);
    while (keys_[i] != kEmptyKey && keys_[i] != key) i = (i + 1) & m;
    return i;
  }
  void rehash(int bits) {
    std::vector<std::uint64_t> old_keys = std::move(keys_), old_masks = std::move(masks_);
    bits_ = bits;
    keys_.assign(std::size_t(1) << bits, kEmptyKey);
    masks_.assign(std::size_t(1) << bits, 0);
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] == kEmptyKey) continue;
      const std::size_t j = slot(old_keys[i]);
      keys_[j] = old_keys[i];
      masks_[j] = old_masks[i];
    }
    last_key_ = kEmptyKey;
    last_mask_ = nullptr;
  }

  int bits_ = 0;
  std::size_t used_ = 0;
  std::vector<std::uint64_t> keys_, masks_;
  std::uint64_t last_key_ = kEmptyKey;
  std::uint64_t* last_mask_ = nullptr;
};

Status out_of_range(const char* what, std::size_t index) {
  return limit_exceeded(std::string(what) + " " + std::to_string(index) +
                        " lies more than 2^22 voxels (about 20.97 km) from the metric grid");
}

}  // namespace

Result<MetricGrid> grid_for_reference(const Mesh& ref) {
  if (ref.positions.empty()) return invalid_argument("reference mesh is empty");
  Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
  Vec3d hi = -lo;
  for (std::size_t i = 0; i < ref.positions.size(); ++i) {
    const Vec3d p = to_double(ref.positions[i]);
    if (!p.allFinite()) {
      return invalid_argument("reference vertex " + std::to_string(i) + " is not finite");
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  MetricGrid grid;
  const Vec3d centre = (lo + hi) / 2.0;
  grid.origin = centre - Vec3d::Constant(kMetricGridExtent / 2);
  grid.voxel = kMetricVoxelSize;
  return grid;
}

std::uint64_t lattice_divisions(const Vec3d& a, const Vec3d& b, const Vec3d& c, double voxel) {
  return divisions(a, b, c, voxel);
}

void lattice_samples(const Vec3d& a, const Vec3d& b, const Vec3d& c, double voxel,
                     std::vector<Vec3d>& out) {
  const std::uint64_t n = divisions(a, b, c, voxel);
  if (n == 0) return;
  std::vector<double> table;
  std::uint64_t table_n = 0;
  for_each_lattice_point(a, b, c, n, table, table_n,
                         [&](double x, double y, double z) { out.emplace_back(x, y, z); });
}

Result<Voxel> voxel_of(const Vec3d& p, const MetricGrid& grid) {
  Voxel v;
  if (!voxel_coord(p.x(), grid.origin.x(), grid.voxel, v.x) ||
      !voxel_coord(p.y(), grid.origin.y(), grid.voxel, v.y) ||
      !voxel_coord(p.z(), grid.origin.z(), grid.voxel, v.z)) {
    return limit_exceeded("point lies more than 2^22 voxels from the metric grid");
  }
  return v;
}

Result<VoxelSet> voxelize(const Mesh& mesh, const MetricGrid& grid, const MetricLimits& limits) {
  if (!(grid.voxel > 0) || !std::isfinite(grid.voxel) || !grid.origin.allFinite()) {
    return invalid_argument("metric grid needs a finite origin and a positive voxel size");
  }
  const std::size_t nv = mesh.positions.size();
  // Validate and count samples before sampling anything, so a hostile mesh costs O(triangles).
  std::uint64_t samples = nv;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!mesh.positions[v].allFinite()) {
      return invalid_argument("vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv) {
      return invalid_argument("triangle " + std::to_string(t) + " has a vertex index past the " +
                              std::to_string(nv) + " vertices");
    }
    const std::uint64_t n =
        divisions(to_double(mesh.positions[tri[0]]), to_double(mesh.positions[tri[1]]),
                  to_double(mesh.positions[tri[2]]), grid.voxel);
    if (n == 0) return limit_exceeded("triangle " + std::to_string(t) + " is too large to sample");
    samples += (n + 1) * (n + 2) / 2;
    if (samples > limits.max_samples) {
      return limit_exceeded("mesh needs more than " + std::to_string(limits.max_samples) +
                            " metric samples (MetricLimits::max_samples)");
    }
  }

  BlockAccumulator acc;
  const double ox = grid.origin.x(), oy = grid.origin.y(), oz = grid.origin.z();
  const double h = grid.voxel;
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3d p = to_double(mesh.positions[v]);
    std::int64_t x, y, z;
    if (!voxel_coord(p.x(), ox, h, x) || !voxel_coord(p.y(), oy, h, y) ||
        !voxel_coord(p.z(), oz, h, z)) {
      return out_of_range("vertex", v);
    }
    acc.add(x, y, z);
  }
  std::vector<double> table;
  std::uint64_t table_n = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    const Vec3d a = to_double(mesh.positions[tri[0]]);
    const Vec3d b = to_double(mesh.positions[tri[1]]);
    const Vec3d c = to_double(mesh.positions[tri[2]]);
    bool inside = true;
    for_each_lattice_point(
        a, b, c, divisions(a, b, c, h), table, table_n, [&](double px, double py, double pz) {
          std::int64_t x, y, z;
          if (voxel_coord(px, ox, h, x) && voxel_coord(py, oy, h, y) && voxel_coord(pz, oz, h, z)) {
            acc.add(x, y, z);
          } else {
            inside = false;
          }
        });
    if (!inside) return out_of_range("triangle", t);
  }
  return VoxelSet::from_blocks(acc.take());
}

}  // namespace t3dv
