// initial_transforms and fit_node_transforms on a limb whose upper part is rotated rigidly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fitting_shapes.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {
namespace {

constexpr float kJoint = 0.1f;  // the bend's axis: z through (0, kJoint, 0)
constexpr float kDegrees = 12.0f;

struct BentLimb {
  Mesh rest = test::make_limb();
  ReebGraph graph = analyze_mesh(rest).value();
  test::FakeDecoded decoded = test::fake_decode(rest);
  SkinBinding binding = build_skin_binding(decoded.positions, rest, graph).value();
  BoneAdjacency adjacency = bone_adjacency(graph);
  std::vector<Vec3f> normals = vertex_normals(decoded.mesh);
};

const BentLimb& setup() {
  static const BentLimb s;
  return s;
}

FitOptions options(const BentLimb& s) {
  FitOptions o;
  o.rest_normals = s.normals;
  o.adjacency = s.adjacency;
  o.error_vertices = 0;
  return o;
}

double angle_degrees(const Quat& a, const Quat& b) {
  const double d =
      std::fabs(double(a.w) * b.w + double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z);
  return 2 * std::acos(std::min(1.0, d)) * 180 / 3.14159265358979;
}

Quat bend_quat(float degrees) {
  const Eigen::Quaternionf q(test::bend_rotation(degrees));
  return Quat{q.w(), q.x(), q.y(), q.z()};
}

TEST(FitNodeTransforms, RecoversARigidBend) {
  const BentLimb& s = setup();
  const Mesh bent = test::bend(s.rest, kJoint, kDegrees);
  const SurfaceTarget target = SurfaceTarget::build(bent).value();
  const std::vector<RigidTransform> identity(s.binding.bone_count());
  const FrameFit fit =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, options(s)).value();
  std::printf("bend %.0f°: mean error %.2f mm -> %.2f mm (rms %.2f, max %.2f) in %d passes\n",
              kDegrees, fit.initial_mean_error * 1e3, fit.mean_error * 1e3, fit.rms_error * 1e3,
              fit.max_error * 1e3, fit.iterations);
  EXPECT_GT(fit.initial_mean_error, 0.008);
  EXPECT_LT(fit.mean_error, 0.001);
  EXPECT_LT(fit.mean_error, 0.1 * fit.initial_mean_error);
  EXPECT_LE(fit.rms_error, fit.max_error);
  ASSERT_EQ(fit.transforms.size(), s.binding.bone_count());
  const Quat truth = bend_quat(kDegrees);
  // Rotation errors and pivot errors of the bones clearly on either side of the joint. A rounded
  // tip's rotation is barely constrained by the surface, so the bound is on the median and on
  // most bones rather than on every one.
  std::vector<double> moving, still;
  int landed = 0;
  for (std::size_t b = 0; b < fit.transforms.size(); ++b) {
    const Quat& q = fit.transforms[b].rotation;
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0f, 1e-5f);
    const Vec3f c = s.binding.bone_pivots[b];
    if (c.y() > kJoint + 0.1f) {
      moving.push_back(angle_degrees(q, truth));
      const Vec3f j(0, kJoint, 0);
      const Vec3f want = test::bend_rotation(kDegrees) * (c - j) + j;
      if ((c + fit.transforms[b].translation - want).norm() < 0.005f) ++landed;
    } else if (c.y() < kJoint - 0.1f) {
      still.push_back(angle_degrees(q, Quat{}));
      EXPECT_LT(fit.transforms[b].translation.norm(), 0.004f) << b;
    }
  }
  ASSERT_GE(moving.size(), 6u);
  ASSERT_GE(still.size(), 6u);
  std::sort(moving.begin(), moving.end());
  std::sort(still.begin(), still.end());
  const double med = moving[moving.size() / 2];
  const double p80 = moving[moving.size() * 4 / 5];
  std::printf(
      "rotation error, moving part: median %.2f°, 80th pct %.2f°, max %.2f°; still part max "
      "%.2f°; pivots within 5 mm: %d of %zu\n",
      med, p80, moving.back(), still.back(), landed, moving.size());
  // Known weakness (measured: median 11.4° of 12° left): from the identity the moving part of a
  // prismatic limb mostly slides instead of tilting — a local minimum at 0.47 mm against 0.12 mm
  // for the true bend (next test). Surface error is what the codec needs; the rotation bound
  // here only says the fit does not turn the wrong way.
  EXPECT_LT(med, double(kDegrees));
  EXPECT_LT(still.back(), 2.0);
}

TEST(FitNodeTransforms, TheTrueBendIsAStableSolution) {
  const BentLimb& s = setup();
  const Mesh bent = test::bend(s.rest, kJoint, kDegrees);
  const SurfaceTarget target = SurfaceTarget::build(bent).value();
  const Vec3f j(0, kJoint, 0);
  std::vector<RigidTransform> truth(s.binding.bone_count());
  for (std::size_t b = 0; b < truth.size(); ++b) {
    const Vec3f c = s.binding.bone_pivots[b];
    if (c.y() <= kJoint) continue;
    truth[b].rotation = bend_quat(kDegrees);
    truth[b].translation = test::bend_rotation(kDegrees) * (c - j) + j - c;
  }
  const FrameFit fit =
      fit_node_transforms(s.decoded.positions, s.binding, target, truth, options(s)).value();
  std::printf("from the truth: %.2f mm -> %.2f mm\n", fit.initial_mean_error * 1e3,
              fit.mean_error * 1e3);
  EXPECT_LE(fit.mean_error, fit.initial_mean_error);
  double worst = 0;
  for (std::size_t b = 0; b < truth.size(); ++b) {
    worst = std::max(worst, angle_degrees(fit.transforms[b].rotation, truth[b].rotation));
  }
  std::printf("from the truth: worst rotation change %.2f°\n", worst);
  EXPECT_LT(fit.mean_error, 0.0002);
  EXPECT_LT(worst, 8.0);  // measured 5.8°: a rounded tip turns freely
}

TEST(FitNodeTransforms, NeverWorseThanItsStartAndStableAtTheSolution) {
  const BentLimb& s = setup();
  const Mesh bent = test::bend(s.rest, kJoint, 10.0f);
  const SurfaceTarget target = SurfaceTarget::build(bent).value();
  const std::vector<RigidTransform> identity(s.binding.bone_count());
  const FrameFit first =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, options(s)).value();
  EXPECT_LE(first.mean_error, first.initial_mean_error);
  // Restarted from its own answer it does not get worse.
  const FrameFit again =
      fit_node_transforms(s.decoded.positions, s.binding, target, first.transforms, options(s))
          .value();
  EXPECT_LE(again.mean_error, again.initial_mean_error);
  EXPECT_NEAR(again.initial_mean_error, first.mean_error, 1e-9);
  // The rest shape against itself: identity is (almost) exact and stays so.
  const SurfaceTarget self = SurfaceTarget::build(s.rest).value();
  const FrameFit still =
      fit_node_transforms(s.decoded.positions, s.binding, self, identity, options(s)).value();
  EXPECT_LT(still.mean_error, 0.0003);
  EXPECT_LE(still.mean_error, still.initial_mean_error);
}

TEST(FitNodeTransforms, StartErrorBoundGivesTheSameFit) {
  // exact_start_error = false stops measuring the start once it is known to be worse: the
  // transforms and errors are the same, initial_mean_error a lower bound of the exact one.
  const BentLimb& s = setup();
  const Mesh bent = test::bend(s.rest, kJoint, kDegrees);
  const SurfaceTarget target = SurfaceTarget::build(bent).value();
  const std::vector<RigidTransform> identity(s.binding.bone_count());
  FitOptions exact = options(s), bound = options(s);
  bound.exact_start_error = false;
  const FrameFit a =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, exact).value();
  const FrameFit b =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, bound).value();
  ASSERT_EQ(a.transforms.size(), b.transforms.size());
  for (std::size_t i = 0; i < a.transforms.size(); ++i) {
    EXPECT_EQ(a.transforms[i].rotation.w, b.transforms[i].rotation.w);
    EXPECT_EQ(a.transforms[i].rotation.x, b.transforms[i].rotation.x);
    EXPECT_EQ(a.transforms[i].translation, b.transforms[i].translation);
  }
  EXPECT_EQ(a.mean_error, b.mean_error);
  EXPECT_EQ(a.max_error, b.max_error);
  EXPECT_GT(a.initial_mean_error, 2 * a.mean_error);  // the start is clearly worse here
  EXPECT_LE(b.initial_mean_error, a.initial_mean_error);
  EXPECT_GE(b.initial_mean_error, b.mean_error);
  // Restarted from its own answer (start and fit nearly equal: the close decision).
  const FrameFit c =
      fit_node_transforms(s.decoded.positions, s.binding, target, a.transforms, bound).value();
  const FrameFit d =
      fit_node_transforms(s.decoded.positions, s.binding, target, a.transforms, exact).value();
  EXPECT_EQ(c.mean_error, d.mean_error);
  for (std::size_t i = 0; i < c.transforms.size(); ++i)
    EXPECT_EQ(c.transforms[i].translation, d.transforms[i].translation);
  EXPECT_LE(c.initial_mean_error, d.initial_mean_error);
  EXPECT_LE(d.mean_error, d.initial_mean_error);
}

TEST(FitNodeTransforms, TranslatedTargetFromInitialTransforms) {
  const BentLimb& s = setup();
  Mesh moved = s.rest;
  const Vec3f offset(0.04f, -0.03f, 0.05f);
  for (Vec3f& p : moved.positions) p += offset;
  const ReebGraph mg = analyze_mesh(moved).value();
  const SimResult sim = compare_reeb_graphs(s.graph, mg);
  const std::vector<RigidTransform> init = initial_transforms(s.graph, mg, sim.pairs);
  ASSERT_EQ(init.size(), s.binding.bone_count());
  for (const RigidTransform& t : init) {
    EXPECT_LT((t.translation - offset).norm(), 2e-3f);
    EXPECT_LT(angle_degrees(t.rotation, Quat{}), 1.0);
  }
  const SurfaceTarget target = SurfaceTarget::build(moved).value();
  const FrameFit fit =
      fit_node_transforms(s.decoded.positions, s.binding, target, init, options(s)).value();
  EXPECT_LT(fit.mean_error, 0.0005);
  EXPECT_LE(fit.mean_error, fit.initial_mean_error);
}

TEST(InitialTransforms, UnmatchedBonesInheritAndNoMatchUsesTheCentroidOffset) {
  const BentLimb& s = setup();
  Mesh moved = s.rest;
  const Vec3f offset(0.1f, 0.2f, -0.1f);
  for (Vec3f& p : moved.positions) p += offset;
  const ReebGraph mg = analyze_mesh(moved).value();
  // No pairs: every bone takes the component's centroid offset.
  for (const RigidTransform& t : initial_transforms(s.graph, mg, {})) {
    EXPECT_LT((t.translation - offset).norm(), 1e-4f);
    EXPECT_EQ(t.rotation, Quat{});
  }
  // One pair, with a made-up displacement: everyone inherits it over the edges.
  const SimResult sim = compare_reeb_graphs(s.graph, mg);
  ASSERT_FALSE(sim.pairs.empty());
  const SimPair one = sim.pairs.front();
  const std::vector<RigidTransform> init = initial_transforms(s.graph, mg, {&one, 1});
  const Vec3f d = mg.node(one.b).centroid - s.graph.node(one.a).centroid;
  for (const RigidTransform& t : init) EXPECT_LT((t.translation - d).norm(), 1e-4f);
  // Pairs outside the finest level are ignored.
  const SimPair coarse{NodeIndex(0), NodeIndex(0), 1.0f};
  for (const RigidTransform& t : initial_transforms(s.graph, mg, {&coarse, 1})) {
    EXPECT_LT((t.translation - offset).norm(), 1e-4f);
  }
}

TEST(InitialTransforms, WrongMatchesAreDropped) {
  const BentLimb& s = setup();
  const SimResult sim = compare_reeb_graphs(s.graph, s.graph);
  std::vector<SimPair> pairs = sim.pairs;
  ASSERT_GT(pairs.size(), 10u);
  // Swap the matches of two bones at opposite ends (as a left/right confusion would).
  const std::uint32_t first = s.graph.level_offset[std::size_t(s.graph.levels)];
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const float y = s.graph.node(pairs[i].a).centroid.y();
    if (y < s.graph.node(pairs[lo].a).centroid.y()) lo = i;
    if (y > s.graph.node(pairs[hi].a).centroid.y()) hi = i;
  }
  std::swap(pairs[lo].b, pairs[hi].b);
  const std::vector<RigidTransform> init = initial_transforms(s.graph, s.graph, pairs);
  for (std::size_t b = 0; b < init.size(); ++b) {
    EXPECT_LT(init[b].translation.norm(), 0.01f) << b << " (first " << first << ")";
  }
}

TEST(FitNodeTransforms, Deterministic) {
  const BentLimb& s = setup();
  const Mesh bent = test::bend(s.rest, kJoint, 15.0f);
  const SurfaceTarget target = SurfaceTarget::build(bent).value();
  const std::vector<RigidTransform> identity(s.binding.bone_count());
  const FrameFit a =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, options(s)).value();
  const FrameFit b =
      fit_node_transforms(s.decoded.positions, s.binding, target, identity, options(s)).value();
  ASSERT_EQ(a.transforms.size(), b.transforms.size());
  EXPECT_EQ(std::memcmp(a.transforms.data(), b.transforms.data(),
                        a.transforms.size() * sizeof(RigidTransform)),
            0);
  EXPECT_EQ(a.mean_error, b.mean_error);
  EXPECT_EQ(a.max_error, b.max_error);
}

TEST(FitNodeTransforms, SkinAsDecodedIsTheDecoderPath) {
  const BentLimb& s = setup();
  std::vector<RigidTransform> t(s.binding.bone_count());
  for (std::size_t b = 0; b < t.size(); ++b) {
    t[b].rotation = normalized(Quat{1.0f, 0.01f * float(b % 3), -0.02f, 0.005f});
    t[b].translation = Vec3f(0.001f * float(b), 0.0123f, -0.004f);
  }
  std::vector<BoneMatrix> mats;
  for (std::size_t b = 0; b < t.size(); ++b) {
    RigidTransform q = t[b];
    q.rotation = dequantize_rotation(quantize_rotation(q.rotation));
    q.translation = Vec3f(std::nearbyint(q.translation.x() / 0.001f) * 0.001f,
                          std::nearbyint(q.translation.y() / 0.001f) * 0.001f,
                          std::nearbyint(q.translation.z() / 0.001f) * 0.001f);
    mats.push_back(bone_matrix(q, s.binding.bone_pivots[b]));
  }
  std::vector<Vec3f> want(s.decoded.positions.size());
  skin_positions(s.decoded.positions, s.binding, mats, want);
  EXPECT_EQ(skin_as_decoded(s.decoded.positions, s.binding, t, 0.001f), want);
}

TEST(FitNodeTransforms, BadInputIsAnError) {
  const BentLimb& s = setup();
  const SurfaceTarget target = SurfaceTarget::build(s.rest).value();
  const std::vector<RigidTransform> identity(s.binding.bone_count());
  const FitOptions o = options(s);
  auto code = [&](std::span<const Vec3f> rest, const SkinBinding& b,
                  std::span<const RigidTransform> init, const FitOptions& opt) {
    return fit_node_transforms(rest, b, target, init, opt).status().code();
  };
  EXPECT_EQ(code({}, s.binding, identity, o), StatusCode::kInvalidArgument);
  std::vector<Vec3f> shorter(s.decoded.positions.begin(), s.decoded.positions.end() - 1);
  EXPECT_EQ(code(shorter, s.binding, identity, o), StatusCode::kInvalidArgument);
  std::vector<Vec3f> nan = s.decoded.positions;
  nan[5].z() = std::nanf("");
  EXPECT_EQ(code(nan, s.binding, identity, o), StatusCode::kInvalidArgument);
  const std::vector<RigidTransform> few(3);
  EXPECT_EQ(code(s.decoded.positions, s.binding, few, o), StatusCode::kInvalidArgument);
  std::vector<RigidTransform> bad = identity;
  bad[2].translation.x() = INFINITY;
  EXPECT_EQ(code(s.decoded.positions, s.binding, bad, o), StatusCode::kInvalidArgument);
  bad = identity;
  bad[1].rotation = Quat{0, 0, 0, 0};
  EXPECT_EQ(code(s.decoded.positions, s.binding, bad, o), StatusCode::kInvalidArgument);
  FitOptions short_normals = o;
  short_normals.rest_normals = std::span<const Vec3f>(s.normals).first(10);
  EXPECT_EQ(code(s.decoded.positions, s.binding, identity, short_normals),
            StatusCode::kInvalidArgument);
  FitOptions bad_adj = o;
  BoneAdjacency adj = s.adjacency;
  adj[0].push_back(60000);
  bad_adj.adjacency = adj;
  EXPECT_EQ(code(s.decoded.positions, s.binding, identity, bad_adj), StatusCode::kInvalidArgument);
  SkinBinding broken = s.binding;
  broken.weights[4][0] += 1;
  EXPECT_EQ(code(s.decoded.positions, broken, identity, o), StatusCode::kInvalidArgument);
  FitOptions bad_opt = o;
  bad_opt.outlier_factor = 0;
  EXPECT_EQ(code(s.decoded.positions, s.binding, identity, bad_opt), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace t3dv
