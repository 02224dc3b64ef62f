// The conformance metric's self-tests (issue 7; spec/conformance.md Part 1, the voxel-grid metric).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "shapes.h"
#include "simd.h"
#include "t3dv/quality.h"

namespace t3dv {
namespace {

using test::make_box;
using test::make_sphere;
using test::make_torus;

constexpr double kInf = std::numeric_limits<double>::infinity();

Mesh translated(Mesh m, const Vec3f& d) {
  for (Vec3f& p : m.positions) p += d;
  return m;
}

Mesh scaled(Mesh m, float s) {
  for (Vec3f& p : m.positions) p *= s;
  return m;
}

/// A square of side 2·half in the plane x = const, two triangles.
Mesh plane_x(float x, float half) {
  Mesh m;
  m.positions = {{x, -half, -half}, {x, half, -half}, {x, half, half}, {x, -half, half}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

/// Two parallel planes normal to x at ±x (bounding-box centre exactly 0).
Mesh plane_pair(float x, float half) {
  Mesh m = plane_x(-x, half);
  test::append_mesh(m, plane_x(x, half));
  return m;
}

FrameMetric compare_ok(const Mesh& a, const Mesh& b) {
  Result<FrameMetric> r = compare_meshes(a, b);
  EXPECT_TRUE(r.ok()) << r.status().to_string();
  return r.ok() ? *r : FrameMetric{};
}

TEST(QualityMetric, IdenticalMeshesHaveZeroMseAndInfinitePsnr) {
  const Mesh torus = make_torus(64, 32, 0.4f, 0.12f);
  const FrameMetric m = compare_ok(torus, torus);
  EXPECT_EQ(m.mse, 0.0);
  EXPECT_TRUE(m.identical());
  EXPECT_EQ(m.psnr_db, kInf);
  EXPECT_EQ(m.rms_mm, 0.0);
  EXPECT_EQ(m.hausdorff_mm, 0.0);
  EXPECT_GT(m.ref_voxels, 1000u);
  EXPECT_EQ(m.ref_voxels, m.test_voxels);
}

TEST(QualityMetric, PlanesOneVoxelApartGiveMseOneExactly) {
  // Voxel centres: the reference's box is centred on 0, so the origin is -1 m and x = ±52.5 mm
  // lie at grid coordinates 189.5 and 210.5; the test planes one voxel (5 mm) further along +x.
  const Mesh ref = plane_pair(0.0525f, 0.3025f);
  Mesh test = plane_x(-0.0475f, 0.3025f);
  test::append_mesh(test, plane_x(0.0575f, 0.3025f));
  const FrameMetric m = compare_ok(ref, test);
  EXPECT_EQ(m.mse_ref_to_test, 1.0);
  EXPECT_EQ(m.mse_test_to_ref, 1.0);
  EXPECT_EQ(m.mse, 1.0);
  EXPECT_NEAR(m.psnr_db, 52.0412, 1e-4);
  EXPECT_DOUBLE_EQ(m.psnr_db, 10 * std::log10(160000.0));
  EXPECT_DOUBLE_EQ(m.rms_mm, 5.0);
  EXPECT_DOUBLE_EQ(m.hausdorff_mm, 5.0);
  // Each plane covers 122 × 122 voxels: ±302.5 mm are grid coordinates 139.5 and 260.5.
  EXPECT_EQ(m.ref_voxels, 2u * 122u * 122u);
  EXPECT_EQ(m.test_voxels, m.ref_voxels);
}

TEST(QualityMetric, BoxSurfaceVoxelCountIsExact) {
  // Faces at ±202.5 mm = grid coordinates 159.5 and 240.5: voxels 159..240 on each axis, so
  // the surface occupies 82³ − 80³ voxels.
  const Mesh box = make_box(Vec3f::Constant(-0.2025f), Vec3f::Constant(0.2025f));
  Result<MetricGrid> grid = grid_for_reference(box);
  ASSERT_TRUE(grid.ok());
  EXPECT_EQ(grid->origin, Vec3d::Constant(-1.0));
  Result<VoxelSet> set = voxelize(box, *grid);
  ASSERT_TRUE(set.ok());
  EXPECT_EQ(set->size(), std::size_t(82 * 82 * 82 - 80 * 80 * 80));
  EXPECT_TRUE(set->contains({159, 159, 159}));
  EXPECT_TRUE(set->contains({240, 200, 180}));
  EXPECT_FALSE(set->contains({200, 200, 200}));
}

TEST(QualityMetric, ClosedMeshShiftedOneVoxel) {
  const Mesh box = make_box(Vec3f::Constant(-0.2025f), Vec3f::Constant(0.2025f));
  const Mesh sphere = make_sphere(60, 120, 0.3f);
  for (const Mesh* mesh : {&box, &sphere}) {
    const FrameMetric m = compare_ok(*mesh, translated(*mesh, Vec3f(0.005f, 0, 0)));
    EXPECT_GT(m.mse, 0.0);
    EXPECT_LE(m.mse, 1.0);
    EXPECT_DOUBLE_EQ(m.hausdorff_mm, 5.0);
    EXPECT_GT(m.psnr_db, 52.04);
  }
}

TEST(QualityMetric, ScaledSphereMatchesGapEstimate) {
  // Radius 0.5 m against radius 0.51 m: the surfaces are 10 mm = 2 voxels apart everywhere, so
  // MSE ≈ 2² = 4 voxel² and PSNR ≈ 10·log10(400² / 4) = 46.02 dB.
  const double estimate_db = 10 * std::log10(400.0 * 400.0 / (2.0 * 2.0));
  EXPECT_NEAR(estimate_db, 46.02, 0.01);
  const Mesh sphere = make_sphere(100, 200, 0.5f);
  const FrameMetric m = compare_ok(sphere, scaled(sphere, 1.02f));
  EXPECT_NEAR(m.psnr_db, estimate_db, 1.5) << "mse " << m.mse;
  RecordProperty("psnr_db", std::to_string(m.psnr_db));
  RecordProperty("mse", std::to_string(m.mse));
  EXPECT_GE(m.hausdorff_mm, 5.0);
  EXPECT_LE(m.hausdorff_mm, 15.0);
}

TEST(QualityMetric, SymmetricOnACommonGrid) {
  // On one grid the metric is symmetric (the max of both directions), with the voxel counts
  // swapped. compare_meshes(a, b) uses a's grid, so it is symmetric when both meshes have the
  // same bounding-box centre.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  const Mesh a = make_torus(80, 40, 0.45f, 0.15f, Vec3f(0.3f, -0.2f, 0.1f));
  Mesh b = a;
  for (Vec3f& p : b.positions) p += Vec3f(noise(rng), noise(rng), noise(rng));
  Result<MetricGrid> grid = grid_for_reference(a);
  ASSERT_TRUE(grid.ok());
  Result<FrameMetric> ab = compare_meshes_on_grid(a, b, *grid);
  Result<FrameMetric> ba = compare_meshes_on_grid(b, a, *grid);
  ASSERT_TRUE(ab.ok() && ba.ok());
  EXPECT_GT(ab->mse, 0.0);
  EXPECT_EQ(ab->mse, ba->mse);
  EXPECT_EQ(ab->mse_ref_to_test, ba->mse_test_to_ref);
  EXPECT_EQ(ab->hausdorff_mm, ba->hausdorff_mm);
  EXPECT_EQ(ab->ref_voxels, ba->test_voxels);

  const Mesh p = plane_pair(0.0525f, 0.3f), q = plane_pair(0.0725f, 0.2f);
  const FrameMetric pq = compare_ok(p, q), qp = compare_ok(q, p);
  EXPECT_GT(pq.mse, 0.0);
  EXPECT_EQ(pq.mse, qp.mse);
  EXPECT_EQ(pq.psnr_db, qp.psnr_db);
  EXPECT_EQ(pq.hausdorff_mm, qp.hausdorff_mm);
}

TEST(QualityMetric, MeshesFarOutsideTheCubeAreMeasured) {
  // 10 m away along x: every voxel is ~2000 voxels from the other set, nothing is clamped.
  const Mesh sphere = make_sphere(40, 80, 0.3f);
  const FrameMetric m = compare_ok(sphere, translated(sphere, Vec3f(10.0f, 0, 0)));
  EXPECT_TRUE(std::isfinite(m.psnr_db));
  EXPECT_GT(m.mse, 1800.0 * 1800.0);
  EXPECT_LT(m.mse, 2000.0 * 2000.0);
  EXPECT_LT(m.psnr_db, 0.0);  // no clamping: PSNR goes negative
  EXPECT_GT(m.hausdorff_mm, 9990.0);
  EXPECT_LT(m.hausdorff_mm, 10700.0);
  // The reference itself far from the world origin, test shifted one voxel: still exact.
  const Mesh far = translated(make_box(Vec3f::Constant(-0.2025f), Vec3f::Constant(0.2025f)),
                              Vec3f(1000.0f, -500.0f, 30.0f));
  const FrameMetric f = compare_ok(far, translated(far, Vec3f(0, 0, 0.005f)));
  EXPECT_GT(f.mse, 0.0);
  EXPECT_LE(f.mse, 1.5);
  // Beyond 2^22 voxels (~21 km) from the grid the metric refuses rather than overflow.
  Result<FrameMetric> too_far = compare_meshes(sphere, translated(sphere, Vec3f(25e3f, 0, 0)));
  ASSERT_FALSE(too_far.ok());
  EXPECT_EQ(too_far.status().code(), StatusCode::kLimitExceeded);
}

TEST(QualityLattice, SingleTriangleHasTriangularNumberOfDistinctSamples) {
  // Mesh coordinates are floats, whose differences are exact in double, so the lattice's
  // corners are exactly the vertices.
  const Vec3d a = Vec3f(0.01f, 0.02f, -0.03f).cast<double>();
  const Vec3d b = Vec3f(0.043f, 0.021f, -0.02f).cast<double>();
  const Vec3d c = Vec3f(0.0f, 0.05f, -0.01f).cast<double>();
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  const std::uint64_t n = lattice_divisions(a, b, c, kMetricVoxelSize);
  EXPECT_EQ(n, std::uint64_t(std::ceil(longest / 0.0025)));
  EXPECT_GT(n, 10u);
  std::vector<Vec3d> samples;
  lattice_samples(a, b, c, kMetricVoxelSize, samples);
  std::set<std::tuple<double, double, double>> distinct;
  for (const Vec3d& p : samples) distinct.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(samples.size(), (n + 1) * (n + 2) / 2);
  EXPECT_EQ(distinct.size(), (n + 1) * (n + 2) / 2);
  // The corners are samples, exactly.
  EXPECT_TRUE(distinct.count({a.x(), a.y(), a.z()}));
  EXPECT_TRUE(distinct.count({b.x(), b.y(), b.z()}));
  EXPECT_TRUE(distinct.count({c.x(), c.y(), c.z()}));
}

TEST(QualityLattice, DivisionsFollowTheLongestEdge) {
  const Vec3d o = Vec3d::Zero();
  EXPECT_EQ(lattice_divisions(o, o, o, kMetricVoxelSize), 1u);  // degenerate: n = 1
  EXPECT_EQ(lattice_divisions(o, Vec3d(0.001, 0, 0), Vec3d(0, 0.001, 0), kMetricVoxelSize), 1u);
  EXPECT_EQ(lattice_divisions(o, Vec3d(0.0051, 0, 0), Vec3d(0, 0.001, 0), kMetricVoxelSize), 3u);
  EXPECT_EQ(lattice_divisions(o, Vec3d(1e9, 0, 0), o, kMetricVoxelSize), 0u);  // too large
}

TEST(QualityLattice, DegenerateTrianglesAndLoneVerticesAreSampled) {
  // A zero-area sliver along x still marks the voxels along its extent; an unreferenced vertex
  // marks its own voxel.
  Mesh m;
  m.positions = {{0.0f, 0.0f, 0.0f}, {0.1f, 0.0f, 0.0f}, {0.05f, 0.0f, 0.0f}, {0.3f, 0.3f, 0.3f}};
  m.triangles = {{0, 1, 2}};
  MetricGrid grid;
  grid.origin = Vec3d(-0.0025, -0.0025, -0.0025);  // samples at voxel centres in y, z
  Result<VoxelSet> s = voxelize(m, grid);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->size(), 21u + 1u);  // x ∈ [0, 0.1] m spans voxels 0..20, plus the lone vertex
  EXPECT_TRUE(s->contains({20, 0, 0}));
  Result<Voxel> lone = voxel_of(Vec3d(0.3f, 0.3f, 0.3f), grid);
  ASSERT_TRUE(lone.ok());
  EXPECT_TRUE(s->contains(*lone));
}

TEST(QualityLattice, VoxelOfFloorsWithoutClamping) {
  MetricGrid grid;
  grid.origin = Vec3d::Constant(-1.0);
  Result<Voxel> v = voxel_of(Vec3d(-1.0, -1.0001, 3.0), grid);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, (Voxel{0, -1, 800}));
  EXPECT_FALSE(voxel_of(Vec3d(std::nan(""), 0, 0), grid).ok());
  EXPECT_FALSE(voxel_of(Vec3d(1e6, 0, 0), grid).ok());
}

// voxelize() has several internal paths (small triangles in one pass, long rows, triangles
// spanning many blocks, triangles near the coordinate limit, meshes too spread out for the dense
// block window), each in AVX2 and SSE2. Each must give exactly the voxels of lattice_samples() +
// voxel_of() plus the vertices.
void check_fast_paths() {
  MetricGrid grid;
  grid.origin = Vec3d(-1.0, -0.37, 0.2);
  auto check = [&](const Mesh& m, const std::string& what) {
    std::vector<Vec3d> samples;
    for (const Triangle& t : m.triangles) {
      lattice_samples(m.positions[t[0]].cast<double>(), m.positions[t[1]].cast<double>(),
                      m.positions[t[2]].cast<double>(), grid.voxel, samples);
    }
    for (const Vec3f& p : m.positions) samples.push_back(p.cast<double>());
    std::vector<Voxel> expected;
    for (const Vec3d& p : samples) {
      Result<Voxel> v = voxel_of(p, grid);
      ASSERT_TRUE(v.ok());
      expected.push_back(*v);
    }
    Result<VoxelSet> want = VoxelSet::from_voxels(expected);
    Result<VoxelSet> got = voxelize(m, grid);
    ASSERT_TRUE(want.ok() && got.ok());
    EXPECT_EQ(got->voxels(), want->voxels()) << what;
  };
  std::mt19937 rng(11);
  const float scales[] = {0.003f, 0.02f, 0.1f, 0.4f};
  for (float scale : scales) {
    std::uniform_real_distribution<float> corner(-scale, scale);
    for (int k = 0; k < 12; ++k) {
      Mesh m;
      const Vec3f base(corner(rng), corner(rng), corner(rng));
      for (int v = 0; v < 3; ++v) {
        m.positions.push_back(base + Vec3f(corner(rng), corner(rng), corner(rng)));
      }
      if (k == 0) m.positions[2] = m.positions[1];  // degenerate
      m.triangles = {{0, 1, 2}};
      check(m, "scale " + std::to_string(scale) + " triangle " + std::to_string(k));
    }
  }
  // A long sliver (n = 120 in a few blocks: the row-by-row path) and a whole torus.
  Mesh sliver;
  sliver.positions = {{0.01f, 0.02f, 0.03f}, {0.31f, 0.03f, 0.03f}, {0.16f, 0.025f, 0.038f}};
  sliver.triangles = {{0, 1, 2}};
  check(sliver, "sliver");
  check(make_torus(40, 20, 0.3f, 0.1f), "torus");
  // A vertex 40 m away (unreferenced) makes the mesh's box too large for the dense window.
  Mesh spread = make_torus(40, 20, 0.3f, 0.1f);
  spread.positions.push_back({40.0f, 0.5f, -0.2f});
  check(spread, "torus with a far vertex");
  // Triangles 40 m apart: both in the map, with samples in many blocks.
  Mesh apart = make_torus(24, 12, 0.2f, 0.05f);
  const std::size_t half = apart.positions.size();
  Mesh far = make_torus(24, 12, 0.2f, 0.05f);
  for (const Vec3f& p : far.positions) apart.positions.push_back(p + Vec3f(0.0f, 40.0f, 0.0f));
  for (const Triangle& t : far.triangles)
    apart.triangles.push_back(
        {std::uint32_t(t[0] + half), std::uint32_t(t[1] + half), std::uint32_t(t[2] + half)});
  check(apart, "two tori 40 m apart");
  // Near the +2^22 limit (the checked per-sample path): still exact, and past it an error.
  MetricGrid edge;
  edge.origin = Vec3d::Constant(-double(kMetricMaxVoxelCoord - 3) * kMetricVoxelSize);
  Mesh small;
  small.positions = {{0, 0, 0}, {0.012f, 0, 0}, {0, 0.012f, 0.004f}};
  small.triangles = {{0, 1, 2}};
  Result<VoxelSet> near_limit = voxelize(small, edge);
  ASSERT_TRUE(near_limit.ok());
  EXPECT_TRUE(near_limit->contains(
      {kMetricMaxVoxelCoord - 3, kMetricMaxVoxelCoord - 3, kMetricMaxVoxelCoord - 3}));
  small.positions[1].x() = 0.05f;  // 10 voxels: past the limit
  EXPECT_EQ(voxelize(small, edge).status().code(), StatusCode::kLimitExceeded);
}

TEST(QualityVoxelize, FastPathsMatchThePlainDefinition) {
  // By default the widest paths the CPU has.
  EXPECT_EQ(quality_detail::uses_avx2(), bool(__builtin_cpu_supports("avx2")));
  check_fast_paths();
}

TEST(QualityVoxelize, BaselineSimdPathsMatchThePlainDefinition) {
  // The SSE2 paths, which a CPU without AVX2 takes (this one may have it).
  struct Baseline {
    Baseline() { quality_detail::set_baseline_simd(true); }
    ~Baseline() { quality_detail::set_baseline_simd(false); }
  } baseline;
  EXPECT_FALSE(quality_detail::uses_avx2());
  check_fast_paths();
}

TEST(QualityVoxelize, IndependentOfTriangleOrder) {
  Mesh a = make_torus(48, 24, 0.5f, 0.2f);
  Mesh b = a;
  std::mt19937 rng(3);
  std::shuffle(b.triangles.begin(), b.triangles.end(), rng);
  Result<MetricGrid> grid = grid_for_reference(a);
  ASSERT_TRUE(grid.ok());
  Result<VoxelSet> sa = voxelize(a, *grid), sb = voxelize(b, *grid);
  ASSERT_TRUE(sa.ok() && sb.ok());
  EXPECT_EQ(sa->voxels(), sb->voxels());
}

TEST(QualityVoxelize, RejectsBadMeshesAndHugeWork) {
  MetricGrid grid;
  Mesh bad_index = make_box(Vec3f::Zero(), Vec3f::Ones() * 0.1f);
  bad_index.triangles.push_back({0, 1, 99});
  Result<VoxelSet> r = voxelize(bad_index, grid);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);

  Mesh nan_vertex = make_box(Vec3f::Zero(), Vec3f::Ones() * 0.1f);
  nan_vertex.positions[2].y() = std::nanf("");
  EXPECT_EQ(voxelize(nan_vertex, grid).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(grid_for_reference(nan_vertex).status().code(), StatusCode::kInvalidArgument);

  // A 2 m box needs ~2 million samples; a limit of 1000 refuses before sampling.
  const Mesh big = make_box(Vec3f::Constant(-1.0f), Vec3f::Constant(1.0f));
  MetricLimits limits;
  limits.max_samples = 1000;
  EXPECT_EQ(voxelize(big, grid, limits).status().code(), StatusCode::kLimitExceeded);
}

TEST(QualityMetric, EmptyMeshesAreErrors) {
  const Mesh empty;
  const Mesh box = make_box(Vec3f::Zero(), Vec3f::Ones() * 0.1f);
  Result<FrameMetric> r1 = compare_meshes(empty, box);
  Result<FrameMetric> r2 = compare_meshes(box, empty);
  Result<FrameMetric> r3 = compare_meshes(empty, empty);
  for (const auto* r : {&r1, &r2, &r3}) {
    ASSERT_FALSE(r->ok());
    EXPECT_EQ(r->status().code(), StatusCode::kInvalidArgument);
  }
  EXPECT_NE(r1.status().message().find("reference"), std::string::npos);
  EXPECT_NE(r2.status().message().find("test"), std::string::npos);
  EXPECT_NE(r3.status().message().find("both"), std::string::npos);
  EXPECT_FALSE(compare_voxel_sets(VoxelSet(), VoxelSet()).ok());
  // Vertices without triangles are a point set, and measurable.
  Mesh points;
  points.positions = {{0, 0, 0}, {0.1f, 0, 0}};
  EXPECT_TRUE(compare_meshes(points, box).ok());
}

TEST(QualitySequence, SummaryFollowsTheDefinitions) {
  FrameMetric identical;  // mse 0, psnr +inf
  FrameMetric one;
  one.mse = 1.0;
  one.psnr_db = psnr_from_mse(1.0);
  FrameMetric four;
  four.mse = 4.0;
  four.psnr_db = psnr_from_mse(4.0);
  Result<SequenceMetric> s = summarize_sequence({one, identical, four});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->frames.size(), 3u);
  EXPECT_EQ(s->identical_frames, 1u);
  EXPECT_DOUBLE_EQ(s->mean_psnr_db, (one.psnr_db + four.psnr_db) / 2);
  EXPECT_DOUBLE_EQ(s->min_psnr_db, four.psnr_db);
  EXPECT_DOUBLE_EQ(s->mean_mse, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(s->psnr_of_mean_mse_db, psnr_from_mse(5.0 / 3.0));

  Result<SequenceMetric> all = summarize_sequence({identical, identical});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->identical_frames, 2u);
  EXPECT_EQ(all->mean_psnr_db, kInf);
  EXPECT_EQ(all->min_psnr_db, kInf);
  EXPECT_EQ(all->psnr_of_mean_mse_db, kInf);
  EXPECT_FALSE(summarize_sequence({}).ok());
}

}  // namespace
}  // namespace t3dv
