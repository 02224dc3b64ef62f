// Mesh → occupied voxels: the reference grid, the exact lattice sampling and the block set.
#include <emmintrin.h>  // SSE2, part of the x86-64 baseline
#include <immintrin.h>  // AVX2, used only where the CPU has it (uses_avx2)

#include <algorithm>
#include <atomic>
#include <bit>
#include <string>

#include "block_key.h"
#include "lattice.h"
#include "simd.h"
#include "t3dv/quality.h"

namespace t3dv {

using namespace quality_detail;

namespace {

Vec3d to_double(const Vec3f& p) {
  return Vec3d(double(p.x()), double(p.y()), double(p.z()));
}

/// Block key → occupancy mask. Blocks inside a window (the mesh's box, set before any add) live
/// in a dense array indexed by position, the rest in a growable open-addressing map with a
/// one-entry cache (consecutive lattice samples almost always fall in the same block). The
/// window holds every block of an ordinary mesh, so hashing is only the general fallback.
class BlockAccumulator {
 public:
  /// At most this many blocks (8 bytes each) in the dense window: a 2 m × 1 m × 1 m box needs
  /// 125,000; a mesh spread wider uses the map.
  static constexpr std::uint64_t kMaxWindowBlocks = std::uint64_t(1) << 21;

  BlockAccumulator() { rehash(10); }

  /// Makes the blocks holding voxels [lo, hi] (inclusive, per axis) dense, when they are few
  /// enough. Precondition: nothing added yet; lo <= hi within ±kMetricMaxVoxelCoord.
  void set_window(const std::int64_t lo[3], const std::int64_t hi[3]) {
    std::uint64_t size[3], total = 1;
    for (int k = 0; k < 3; ++k) {
      size[k] = std::uint64_t((hi[k] >> 2) - (lo[k] >> 2) + 1);
      total *= size[k];
      if (total > kMaxWindowBlocks) return;
    }
    wx_ = lo[0] >> 2;
    wy_ = lo[1] >> 2;
    wz_ = lo[2] >> 2;
    wnx_ = size[0];
    wny_ = size[1];
    wnz_ = size[2];
    window_.assign(total, 0);
  }

  void add(std::int64_t x, std::int64_t y, std::int64_t z) {
    add_mask(x, y, z, std::uint64_t(1) << block_bit_of(x, y, z));
  }

  /// ORs `bit` (one or more voxels of the block holding voxel x, y, z) into the block.
  void add_mask(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t bit) {
    // Unsigned differences: a block before the window wraps to a huge index.
    const std::uint64_t bx = std::uint64_t((x >> 2) - wx_), by = std::uint64_t((y >> 2) - wy_),
                        bz = std::uint64_t((z >> 2) - wz_);
    if (bx < wnx_ && by < wny_ && bz < wnz_) {
      window_[(bz * wny_ + by) * wnx_ + bx] |= bit;
      return;
    }
    add_hashed(x, y, z, bit);
  }

  std::vector<VoxelSet::Block> take() const {
    std::vector<VoxelSet::Block> out;
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      if (keys_[i] != kEmptyKey) out.push_back({keys_[i], masks_[i]});
    }
    std::size_t i = 0;
    for (std::uint64_t bz = 0; bz < wnz_; ++bz) {
      for (std::uint64_t by = 0; by < wny_; ++by) {
        for (std::uint64_t bx = 0; bx < wnx_; ++bx, ++i) {
          if (window_[i] == 0) continue;
          out.push_back({pack_block(std::uint64_t(wx_ + std::int64_t(bx) + kBlockOffset),
                                    std::uint64_t(wy_ + std::int64_t(by) + kBlockOffset),
                                    std::uint64_t(wz_ + std::int64_t(bz) + kBlockOffset)),
                         window_[i]});
        }
      }
    }
    return out;
  }

 private:
  void add_hashed(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t bit) {
    const std::uint64_t key = block_key_of(x, y, z);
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
  // The dense window: first block (wx_, wy_, wz_) in block coordinates, wnx_ × wny_ × wnz_
  // blocks (all 0 when there is none).
  std::int64_t wx_ = 0, wy_ = 0, wz_ = 0;
  std::uint64_t wnx_ = 0, wny_ = 0, wnz_ = 0;
  std::vector<std::uint64_t> window_;
};

bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

std::atomic<bool> g_baseline_only{false};

/// out[k] = floor((((a + u[k]·e1) + v[k]·e2) − origin) / voxel) for k < len, four at a time:
/// the same IEEE operations in the same order as the SSE2 path (no fused multiply-add: the
/// target enables AVX2 only), so the same voxels. Precondition: len a multiple of 4, every
/// result within ±2^31.
__attribute__((target("avx2"))) void lattice_flat_avx2(const double* u, const double* v,
                                                       std::size_t len, double a, double e1,
                                                       double e2, double origin, double voxel,
                                                       std::int32_t* out) {
  const __m256d va = _mm256_set1_pd(a), v1 = _mm256_set1_pd(e1), v2 = _mm256_set1_pd(e2),
                vo = _mm256_set1_pd(origin), vh = _mm256_set1_pd(voxel);
  for (std::size_t k = 0; k < len; k += 4) {
    const __m256d p = _mm256_add_pd(_mm256_add_pd(va, _mm256_mul_pd(_mm256_loadu_pd(u + k), v1)),
                                    _mm256_mul_pd(_mm256_loadu_pd(v + k), v2));
    const __m256d t = _mm256_floor_pd(_mm256_div_pd(_mm256_sub_pd(p, vo), vh));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm256_cvtpd_epi32(t));
  }
}

/// The scatter's first pass, eight samples at a time (see TriangleRasterizer::scatter): each
/// sample's local block and bit, and whether any lies outside the box. Precondition: the rows
/// and outputs have room for len rounded up to a multiple of 8.
__attribute__((target("avx2"))) bool block_slots_avx2(const std::int32_t* xs,
                                                      const std::int32_t* ys,
                                                      const std::int32_t* zs, std::size_t len,
                                                      const std::int32_t origin[3],
                                                      const std::int32_t last[3], int sx, int sy,
                                                      std::int32_t* slots, std::int32_t* bits) {
  const __m256i vx0 = _mm256_set1_epi32(origin[0]), vy0 = _mm256_set1_epi32(origin[1]),
                vz0 = _mm256_set1_epi32(origin[2]);
  const __m256i wx = _mm256_set1_epi32(last[0]), wy = _mm256_set1_epi32(last[1]),
                wz = _mm256_set1_epi32(last[2]);
  const __m256i three = _mm256_set1_epi32(3);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m128i shift_y = _mm_cvtsi32_si128(sx), shift_z = _mm_cvtsi32_si128(sx + sy);
  __m256i outside = _mm256_setzero_si256();
  for (std::size_t i = 0; i < len; i += 8) {
    const __m256i lx =
        _mm256_sub_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(xs + i)), vx0);
    const __m256i ly =
        _mm256_sub_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(ys + i)), vy0);
    const __m256i lz =
        _mm256_sub_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(zs + i)), vz0);
    __m256i bad = _mm256_or_si256(_mm256_or_si256(lx, _mm256_sub_epi32(wx, lx)),
                                  _mm256_or_si256(ly, _mm256_sub_epi32(wy, ly)));
    bad = _mm256_or_si256(bad, _mm256_or_si256(lz, _mm256_sub_epi32(wz, lz)));
    if (i + 8 > len) {  // lanes past len hold stale values: ignore them
      bad = _mm256_and_si256(bad, _mm256_cmpgt_epi32(_mm256_set1_epi32(int(len - i)), lane));
    }
    outside = _mm256_or_si256(outside, bad);
    const __m256i bit =
        _mm256_or_si256(_mm256_or_si256(_mm256_and_si256(lx, three),
                                        _mm256_slli_epi32(_mm256_and_si256(ly, three), 2)),
                        _mm256_slli_epi32(_mm256_and_si256(lz, three), 4));
    const __m256i slot =
        _mm256_or_si256(_mm256_or_si256(_mm256_srli_epi32(lx, 2),
                                        _mm256_sll_epi32(_mm256_srli_epi32(ly, 2), shift_y)),
                        _mm256_sll_epi32(_mm256_srli_epi32(lz, 2), shift_z));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(slots + i), slot);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(bits + i), bit);
  }
  return _mm256_movemask_ps(_mm256_castsi256_ps(outside)) != 0;
}

/// Marks the voxels of triangles' lattice samples. The samples of one triangle fall in a few
/// blocks, so they set bits in a small local array of block masks that is merged into the
/// accumulator once per triangle (a hash update per sample would cost more than sampling).
/// Triangles whose box spans many blocks, or that come near the coordinate limit, take the
/// per-sample path. Every path computes the same points and voxels.
class TriangleRasterizer {
 public:
  TriangleRasterizer(const MetricGrid& grid, BlockAccumulator& acc)
      : origin_(grid.origin), voxel_(grid.voxel), acc_(acc), avx2_(quality_detail::uses_avx2()) {}

  /// False when a sample lies outside ±kMetricMaxVoxelCoord.
  bool add(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const std::uint64_t n = divisions(a, b, c, voxel_);
    // The triangle's voxel box from its corners, widened by one voxel because a rounded sample
    // may stray from the corners' hull by an ulp.
    std::int64_t lo[3], hi[3];
    constexpr double kSafe = double(kMetricMaxVoxelCoord - 8);
    for (int k = 0; k < 3; ++k) {
      const double ta = (a[k] - origin_[k]) / voxel_, tb = (b[k] - origin_[k]) / voxel_,
                   tc = (c[k] - origin_[k]) / voxel_;
      const double mn = std::min(ta, std::min(tb, tc)), mx = std::max(ta, std::max(tb, tc));
      if (!(mn > -kSafe && mx < kSafe)) return add_checked(a, b, c, n);
      lo[k] = std::int64_t(std::floor(mn)) - 1;
      hi[k] = std::int64_t(std::floor(mx)) + 1;
    }
    const std::int64_t bx0 = lo[0] >> 2, by0 = lo[1] >> 2, bz0 = lo[2] >> 2;
    const std::int64_t nx = (hi[0] >> 2) - bx0 + 1, ny = (hi[1] >> 2) - by0 + 1,
                       nz = (hi[2] >> 2) - bz0 + 1;
    const std::int64_t x0 = bx0 * 4, y0 = by0 * 4, z0 = bz0 * 4;
    // Local blocks at power-of-two strides, so that a sample's block is shifts and ors.
    const int sx = std::bit_width(std::uint64_t(nx - 1)),
              sy = std::bit_width(std::uint64_t(ny - 1)),
              sz = std::bit_width(std::uint64_t(nz - 1));
    const std::int64_t blocks = std::int64_t(1) << (sx + sy + sz);
    if (blocks > kLocalBlocks) return add_checked(a, b, c, n);
    const Box box{x0, y0, z0, nx, ny, nz, sx, sy, blocks};
    if (n <= kFlatMaxDivisions) {
      // Small triangles (all of a capture mesh's): one SIMD loop over the whole lattice.
      const FlatLattice& lattice = flat_lattice(n);
      const std::size_t len = lattice.u.size();
      reserve_rows(len);
      lattice_flat(lattice, a.x(), b.x() - a.x(), c.x() - a.x(), origin_.x(), row_x_.data());
      lattice_flat(lattice, a.y(), b.y() - a.y(), c.y() - a.y(), origin_.y(), row_y_.data());
      lattice_flat(lattice, a.z(), b.z() - a.z(), c.z() - a.z(), origin_.z(), row_z_.data());
      scatter(len, box);
    } else {
      // The lattice of for_each_lattice_point, one row (fixed j) at a time, two samples per SSE2
      // instruction: the divisions dominate the metric's cost. Inside the checked box no range
      // checks are needed and every coordinate fits 32 bits.
      fill_table(n);
      reserve_rows(std::size_t(n) + 1);
      const double e1x = b.x() - a.x(), e1y = b.y() - a.y(), e1z = b.z() - a.z();
      const double e2x = c.x() - a.x(), e2y = c.y() - a.y(), e2z = c.z() - a.z();
      for (std::uint64_t j = 0; j <= n; ++j) {
        const double v = table_[j];
        const std::size_t len = std::size_t(n - j + 1);
        lattice_row(table_.data(), len, a.x(), e1x, v * e2x, origin_.x(), voxel_, row_x_.data());
        lattice_row(table_.data(), len, a.y(), e1y, v * e2y, origin_.y(), voxel_, row_y_.data());
        lattice_row(table_.data(), len, a.z(), e1z, v * e2z, origin_.z(), voxel_, row_z_.data());
        scatter(len, box);
      }
    }
    for (std::int64_t bz = 0; bz < nz; ++bz) {
      for (std::int64_t by = 0; by < ny; ++by) {
        for (std::int64_t bx = 0; bx < nx; ++bx) {
          const std::int64_t k = (bz << (sx + sy)) | (by << sx) | bx;
          const std::uint64_t m = local_[k] | local_[k + blocks];
          local_[k] = local_[k + blocks] = 0;  // zero again for the next triangle
          if (m) acc_.add_mask((bx0 + bx) * 4, (by0 + by) * 4, (bz0 + bz) * 4, m);
        }
      }
    }
    return true;
  }

 private:
  static constexpr std::int64_t kLocalBlocks = 512;
  static constexpr std::uint64_t kFlatMaxDivisions = 64;

  /// The (u, v) = (i/n, j/n) of a whole lattice in for_each_lattice_point's order, padded to a
  /// multiple of 4 by repeating the last sample (a repeated sample marks no new voxel).
  struct FlatLattice {
    std::vector<double> u, v;
  };
  const FlatLattice& flat_lattice(std::uint64_t n) {
    if (flat_.size() <= n) flat_.resize(std::size_t(n) + 1);
    FlatLattice& f = flat_[std::size_t(n)];
    if (f.u.empty()) {
      for (std::uint64_t j = 0; j <= n; ++j) {
        for (std::uint64_t i = 0; i + j <= n; ++i) {
          f.u.push_back(double(i) / double(n));
          f.v.push_back(double(j) / double(n));
        }
      }
      while (f.u.size() % 4) {
        f.u.push_back(f.u.back());
        f.v.push_back(f.v.back());
      }
    }
    return f;
  }

  /// out[k] = floor((((a + u_k·e1) + v_k·e2) − origin) / voxel): one coordinate of every sample,
  /// in the operation order of for_each_lattice_point and voxel_coord, four per instruction
  /// with AVX2, else two. Precondition: every result lies within ±2^31.
  void lattice_flat(const FlatLattice& f, double a, double e1, double e2, double origin,
                    std::int32_t* out) const {
    if (avx2_) {
      lattice_flat_avx2(f.u.data(), f.v.data(), f.u.size(), a, e1, e2, origin, voxel_, out);
      return;
    }
    const __m128d va = _mm_set1_pd(a), v1 = _mm_set1_pd(e1), v2 = _mm_set1_pd(e2),
                  vo = _mm_set1_pd(origin), vh = _mm_set1_pd(voxel_);
    for (std::size_t k = 0; k < f.u.size(); k += 2) {
      const __m128d p = _mm_add_pd(_mm_add_pd(va, _mm_mul_pd(_mm_loadu_pd(&f.u[k]), v1)),
                                   _mm_mul_pd(_mm_loadu_pd(&f.v[k]), v2));
      const __m128d t = _mm_div_pd(_mm_sub_pd(p, vo), vh);
      __m128i q = _mm_cvttpd_epi32(t);
      const __m128d above = _mm_cmpgt_pd(_mm_cvtepi32_pd(q), t);
      q = _mm_add_epi32(q, _mm_shuffle_epi32(_mm_castpd_si128(above), _MM_SHUFFLE(3, 3, 2, 0)));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + k), q);
    }
  }

  /// The local box of a triangle: nx × ny × nz blocks whose first voxel is (x0, y0, z0), block
  /// (bx, by, bz) at bx | by << sx | bz << (sx + sy) of `blocks` (two copies of the masks).
  struct Box {
    std::int64_t x0, y0, z0, nx, ny, nz;
    int sx, sy;
    std::int64_t blocks;
  };

  /// Room for `len` samples in the rows (scatter reads them in groups of up to eight).
  void reserve_rows(std::size_t len) {
    if (row_x_.size() < len + 7) {
      row_x_.resize(len + 7);
      row_y_.resize(len + 7);
      row_z_.resize(len + 7);
      slot_.resize(len + 7);
      bit_.resize(len + 7);
    }
  }

  /// Sets the bits of the voxels row_x_/row_y_/row_z_[0, len) in the local block masks, after
  /// one SIMD pass (AVX2 or SSE2) that computes every sample's block and bit and checks it lies in
  /// the box; a run with a sample outside (not reached with a one-voxel margin) goes to the
  /// accumulator sample by sample instead. Precondition: reserve_rows(len).
  void scatter(std::size_t len, const Box& box) {
    const bool outside = avx2_ ? avx2_slots(len, box) : sse2_slots(len, box);
    if (outside) {
      for (std::size_t i = 0; i < len; ++i) acc_.add(row_x_[i], row_y_[i], row_z_[i]);
      return;
    }
    for (std::size_t i = 0; i < len; ++i) {
      // Consecutive samples mostly hit the same block: alternating between two copies of the
      // masks halves the read-modify-write dependency chain through memory.
      local_[std::size_t(slot_[i]) + (i & 1) * std::size_t(box.blocks)] |= std::uint64_t(1)
                                                                           << bit_[i];
    }
  }

  bool avx2_slots(std::size_t len, const Box& box) {
    const std::int32_t origin[3] = {std::int32_t(box.x0), std::int32_t(box.y0),
                                    std::int32_t(box.z0)};
    const std::int32_t last[3] = {std::int32_t(box.nx * 4 - 1), std::int32_t(box.ny * 4 - 1),
                                  std::int32_t(box.nz * 4 - 1)};
    return block_slots_avx2(row_x_.data(), row_y_.data(), row_z_.data(), len, origin, last, box.sx,
                            box.sy, slot_.data(), bit_.data());
  }

  /// scatter's first pass with SSE2, four samples at a time: true when a sample lies outside.
  bool sse2_slots(std::size_t len, const Box& box) {
    const __m128i vx0 = _mm_set1_epi32(std::int32_t(box.x0)),
                  vy0 = _mm_set1_epi32(std::int32_t(box.y0)),
                  vz0 = _mm_set1_epi32(std::int32_t(box.z0));
    // lx in [0, wx) ⟺ lx ≥ 0 and (wx − 1) − lx ≥ 0: the sign bits of both, ored, catch both.
    const __m128i wx = _mm_set1_epi32(std::int32_t(box.nx * 4 - 1)),
                  wy = _mm_set1_epi32(std::int32_t(box.ny * 4 - 1)),
                  wz = _mm_set1_epi32(std::int32_t(box.nz * 4 - 1));
    const __m128i three = _mm_set1_epi32(3);
    const __m128i shift_y = _mm_cvtsi32_si128(box.sx), shift_z = _mm_cvtsi32_si128(box.sx + box.sy);
    __m128i outside = _mm_setzero_si128();
    const std::size_t groups = (len + 3) / 4;
    for (std::size_t g = 0; g < groups; ++g) {
      const std::size_t i = 4 * g;
      const __m128i lx =
          _mm_sub_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row_x_.data() + i)), vx0);
      const __m128i ly =
          _mm_sub_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row_y_.data() + i)), vy0);
      const __m128i lz =
          _mm_sub_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row_z_.data() + i)), vz0);
      __m128i bad = _mm_or_si128(_mm_or_si128(lx, _mm_sub_epi32(wx, lx)),
                                 _mm_or_si128(ly, _mm_sub_epi32(wy, ly)));
      bad = _mm_or_si128(bad, _mm_or_si128(lz, _mm_sub_epi32(wz, lz)));
      if (i + 4 > len) {
        // Lanes past len hold stale values: ignore them.
        const int valid = int(len - i);
        alignas(16) std::int32_t keep[4] = {-1, valid > 1 ? -1 : 0, valid > 2 ? -1 : 0, 0};
        bad = _mm_and_si128(bad, _mm_load_si128(reinterpret_cast<const __m128i*>(keep)));
      }
      outside = _mm_or_si128(outside, bad);
      const __m128i bit = _mm_or_si128(
          _mm_or_si128(_mm_and_si128(lx, three), _mm_slli_epi32(_mm_and_si128(ly, three), 2)),
          _mm_slli_epi32(_mm_and_si128(lz, three), 4));
      const __m128i slot = _mm_or_si128(
          _mm_or_si128(_mm_srli_epi32(lx, 2), _mm_sll_epi32(_mm_srli_epi32(ly, 2), shift_y)),
          _mm_sll_epi32(_mm_srli_epi32(lz, 2), shift_z));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(slot_.data() + i), slot);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(bit_.data() + i), bit);
    }
    return _mm_movemask_ps(_mm_castsi128_ps(outside)) != 0;
  }

  /// out[i] = floor((((a + u[i]·e) + r) − origin) / voxel) for i < len: one coordinate of a
  /// lattice row, in exactly the operation order of for_each_lattice_point and voxel_coord.
  /// Precondition: every result lies within ±2^31.
  static void lattice_row(const double* u, std::size_t len, double a, double e, double r,
                          double origin, double voxel, std::int32_t* out) {
    const __m128d va = _mm_set1_pd(a), ve = _mm_set1_pd(e), vr = _mm_set1_pd(r),
                  vo = _mm_set1_pd(origin), vh = _mm_set1_pd(voxel);
    std::size_t i = 0;
    for (; i + 1 < len; i += 2) {
      const __m128d p = _mm_add_pd(_mm_add_pd(va, _mm_mul_pd(_mm_loadu_pd(u + i), ve)), vr);
      const __m128d t = _mm_div_pd(_mm_sub_pd(p, vo), vh);
      __m128i k = _mm_cvttpd_epi32(t);  // truncation toward zero
      const __m128d above = _mm_cmpgt_pd(_mm_cvtepi32_pd(k), t);
      // Each all-ones 64-bit lane is -1 in its low 32 bits: move lanes 0 and 2 down and add.
      k = _mm_add_epi32(k, _mm_shuffle_epi32(_mm_castpd_si128(above), _MM_SHUFFLE(3, 3, 2, 0)));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), k);
    }
    for (; i < len; ++i) {
      const double t = (((a + u[i] * e) + r) - origin) / voxel;
      const std::int32_t k = std::int32_t(t);
      out[i] = k - (double(k) > t);
    }
  }

  /// The same table as for_each_lattice_point's: table_[i] = i / n.
  void fill_table(std::uint64_t n) {
    if (table_n_ == n) return;
    table_.resize(std::size_t(n) + 1);
    for (std::uint64_t i = 0; i <= n; ++i) table_[std::size_t(i)] = double(i) / double(n);
    table_n_ = n;
  }

  bool add_checked(const Vec3d& a, const Vec3d& b, const Vec3d& c, std::uint64_t n) {
    bool inside = true;
    for_each_lattice_point(a, b, c, n, table_, table_n_, [&](double px, double py, double pz) {
      std::int64_t x, y, z;
      if (voxel_coord(px, origin_.x(), voxel_, x) && voxel_coord(py, origin_.y(), voxel_, y) &&
          voxel_coord(pz, origin_.z(), voxel_, z)) {
        acc_.add(x, y, z);
      } else {
        inside = false;
      }
    });
    return inside;
  }

  Vec3d origin_;
  double voxel_;
  BlockAccumulator& acc_;
  bool avx2_;
  std::vector<double> table_;
  std::uint64_t table_n_ = 0;
  std::vector<std::int32_t> row_x_, row_y_, row_z_;
  std::vector<std::int32_t> slot_, bit_;  // scatter: per sample, its local block and bit
  std::vector<FlatLattice> flat_;
  // The local block masks, all zero between triangles (the box loop in add clears what the
  // samples set: no sample outside the box is written here).
  std::uint64_t local_[2 * kLocalBlocks] = {};
};

Status out_of_range(const char* what, std::size_t index) {
  return limit_exceeded(std::string(what) + " " + std::to_string(index) +
                        " lies more than 2^22 voxels (about 20.97 km) from the metric grid");
}

}  // namespace

namespace quality_detail {

bool uses_avx2() {
  return cpu_has_avx2() && !g_baseline_only.load(std::memory_order_relaxed);
}

void set_baseline_simd(bool baseline_only) {
  g_baseline_only.store(baseline_only, std::memory_order_relaxed);
}

}  // namespace quality_detail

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
  if (nv > limits.max_samples) {
    return limit_exceeded("mesh needs more than " + std::to_string(limits.max_samples) +
                          " metric samples (MetricLimits::max_samples)");
  }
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
    const std::uint64_t lattice = (n + 1) * (n + 2) / 2;  // n <= 2^31: no overflow
    if (lattice > limits.max_samples || samples > limits.max_samples - lattice) {
      return limit_exceeded("mesh needs more than " + std::to_string(limits.max_samples) +
                            " metric samples (MetricLimits::max_samples)");
    }
    samples += lattice;
  }

  // The vertices' voxels first: their box (and a voxel more, for rounding) is the dense window.
  std::vector<Voxel> corners(nv);
  std::int64_t lo[3] = {kMetricMaxVoxelCoord, kMetricMaxVoxelCoord, kMetricMaxVoxelCoord};
  std::int64_t hi[3] = {-kMetricMaxVoxelCoord, -kMetricMaxVoxelCoord, -kMetricMaxVoxelCoord};
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3d p = to_double(mesh.positions[v]);
    Voxel& q = corners[v];
    if (!voxel_coord(p.x(), grid.origin.x(), grid.voxel, q.x) ||
        !voxel_coord(p.y(), grid.origin.y(), grid.voxel, q.y) ||
        !voxel_coord(p.z(), grid.origin.z(), grid.voxel, q.z)) {
      return out_of_range("vertex", v);
    }
    const std::int64_t c[3] = {q.x, q.y, q.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k] - 1);
      hi[k] = std::max(hi[k], c[k] + 1);
    }
  }
  BlockAccumulator acc;
  if (nv > 0) acc.set_window(lo, hi);
  for (const Voxel& q : corners) acc.add(q.x, q.y, q.z);
  TriangleRasterizer raster(grid, acc);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    if (!raster.add(to_double(mesh.positions[tri[0]]), to_double(mesh.positions[tri[1]]),
                    to_double(mesh.positions[tri[2]]))) {
      return out_of_range("triangle", t);
    }
  }
  return VoxelSet::from_blocks(acc.take());
}

}  // namespace t3dv
