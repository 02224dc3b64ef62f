// The fast nearest-voxel search against brute force, and the voxel set's invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "t3dv/quality.h"

namespace t3dv {
namespace {

std::vector<Voxel> random_voxels(std::mt19937_64& rng, std::size_t count, std::int64_t lo,
                                 std::int64_t hi) {
  std::uniform_int_distribution<std::int64_t> d(lo, hi);
  std::vector<Voxel> v(count);
  for (Voxel& x : v) x = {d(rng), d(rng), d(rng)};
  return v;
}

std::vector<std::int64_t> brute_force(const std::vector<Voxel>& from,
                                      const std::vector<Voxel>& to) {
  std::vector<std::int64_t> out;
  for (const Voxel& a : from) {
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (const Voxel& b : to) best = std::min(best, squared_distance(a, b));
    out.push_back(best);
  }
  return out;
}

void expect_matches_brute_force(const VoxelSet& a, const VoxelSet& b) {
  const std::vector<Voxel> av = a.voxels(), bv = b.voxels();
  EXPECT_EQ(nearest_squared_distances(a, b), brute_force(av, bv));
  EXPECT_EQ(nearest_squared_distances(b, a), brute_force(bv, av));
}

TEST(QualityNearest, MatchesBruteForceOnRandomSets) {
  // Dense (neighbourhood path), sparse (kd-tree fallback) and mixed scales, around negative
  // and positive coordinates.
  struct Case {
    std::size_t na, nb;
    std::int64_t lo, hi;
  };
  const Case cases[] = {{300, 300, -6, 6},           {500, 200, 0, 20}, {200, 200, -100, 100},
                        {50, 400, -1000, 1000},      {400, 3, -30, 30}, {1, 500, -8, 8},
                        {300, 300, 4190000, 4194303}};
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const Case& c : cases) {
      std::mt19937_64 rng(seed * 7919 + c.na);
      Result<VoxelSet> a = VoxelSet::from_voxels(random_voxels(rng, c.na, c.lo, c.hi));
      Result<VoxelSet> b = VoxelSet::from_voxels(random_voxels(rng, c.nb, c.lo, c.hi));
      ASSERT_TRUE(a.ok() && b.ok());
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " range " << c.lo << ".." << c.hi);
      expect_matches_brute_force(*a, *b);
    }
  }
}

TEST(QualityNearest, MatchesBruteForceOnNearbySurfaces) {
  // Two noisy copies of a surface (most queries at distance 0..5), a copy far away, and a copy
  // half of which moved 11 to 29 voxels off.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> jitter(-3, 3);
    std::vector<Voxel> a, b, far, moved;
    const int shift = 5 + int(seed) * 6;  // 11 ... 29 voxels: a limb the coding lost
    for (int x = -20; x < 20; ++x) {
      for (int y = -20; y < 20; ++y) {
        const std::int64_t z = (x * x + y * y) / 40;
        a.push_back({x, y, z});
        if (jitter(rng) != 0) b.push_back({x + jitter(rng) / 2, y, z + jitter(rng)});
        far.push_back({x + 5000, y - 3000, z});
        // Half the surface moved off (every query block of it far), half in place.
        if (x < 0)
          moved.push_back({x - shift, y + shift / 2, z + shift + jitter(rng)});
        else
          moved.push_back({x, y, z + jitter(rng)});
      }
    }
    Result<VoxelSet> sa = VoxelSet::from_voxels(a), sb = VoxelSet::from_voxels(b),
                     sf = VoxelSet::from_voxels(far), sm = VoxelSet::from_voxels(moved);
    ASSERT_TRUE(sa.ok() && sb.ok() && sf.ok() && sm.ok());
    expect_matches_brute_force(*sa, *sb);
    expect_matches_brute_force(*sa, *sf);
    expect_matches_brute_force(*sa, *sm);
  }
}

TEST(QualityVoxelSet, DeduplicatesAndListsCanonically) {
  std::mt19937_64 rng(42);
  std::vector<Voxel> v = random_voxels(rng, 2000, -12, 12);
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> unique;
  for (const Voxel& x : v) unique.insert({x.x, x.y, x.z});
  Result<VoxelSet> s = VoxelSet::from_voxels(v);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->size(), unique.size());
  for (const Voxel& x : v) EXPECT_TRUE(s->contains(x));
  EXPECT_FALSE(s->contains({100, 0, 0}));
  EXPECT_FALSE(s->contains({-kMetricMaxVoxelCoord - 1, 0, 0}));
  // The listing depends only on the content: a shuffled input lists the same.
  std::shuffle(v.begin(), v.end(), rng);
  Result<VoxelSet> t = VoxelSet::from_voxels(v);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(s->voxels(), t->voxels());
  EXPECT_EQ(s->voxels().size(), unique.size());
}

TEST(QualityVoxelSet, RejectsOutOfRangeCoordinates) {
  EXPECT_TRUE(VoxelSet::from_voxels({{kMetricMaxVoxelCoord - 1, -kMetricMaxVoxelCoord, 0}}).ok());
  Result<VoxelSet> r = VoxelSet::from_voxels({{kMetricMaxVoxelCoord, 0, 0}});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
}

}  // namespace
}  // namespace t3dv
