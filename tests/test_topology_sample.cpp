// SIM on the built-in sample capture (t3dv/internal/synth.h): holds (the same pose re-meshed with
// other grid offsets and noise) are close, different actions are apart, rigid motions do not
// matter. The analysis reads only meshes; segments() only tells the test which frames are holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"

namespace t3dv {
namespace {

constexpr std::uint32_t kTriangles = T3DV_SAMPLE_TRIANGLES;
constexpr int kBlendFrames = 10;  // the script's 0.4 s blend-in at 25 fps is not yet the pose

const SynthCapture& capture() {
  static const SynthCapture c = [] {
    SynthOptions o;
    o.triangles = kTriangles;
    return SynthCapture::create(o).value();
  }();
  return c;
}

ReebGraph graph(std::uint32_t f) {
  auto frame = capture().frame(FrameIndex(f));
  EXPECT_TRUE(frame.ok());
  return analyze_mesh(frame->mesh).value();
}

const SynthSegment* segment(const std::string& action) {
  for (const SynthSegment& s : capture().segments()) {
    if (s.action == action) return &s;
  }
  return nullptr;
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::size_t(p * double(v.size() - 1))];
}

TEST(SampleCapture, HoldsAreStableAndBelowTau) {
  std::vector<double> within;
  int holds = 0;
  for (const SynthSegment& s : capture().segments()) {
    if (!s.hold || s.last < s.first + kBlendFrames + 4) continue;
    ++holds;
    std::vector<ReebGraph> gs;
    const std::uint32_t first = s.first + kBlendFrames;
    for (int k = 0; k < 5; ++k)
      gs.push_back(graph(first + std::uint32_t(k) * (s.last - first) / 4));
    for (std::size_t i = 0; i < gs.size(); ++i) {
      for (std::size_t j = i + 1; j < gs.size(); ++j) {
        const double d = reeb_dissimilarity(gs[i], gs[j]);
        EXPECT_LT(d, 0.1) << s.action;
        within.push_back(d);
      }
    }
  }
  ASSERT_GE(holds, 3);
  const double median = quantile(within, 0.5), p95 = quantile(within, 0.95);
  std::printf("within holds: %zu pairs, median %.4f, p95 %.4f, max %.4f\n", within.size(), median,
              p95, quantile(within, 1.0));
  EXPECT_LE(median, 0.01);
  EXPECT_LE(p95, 0.05);
}

TEST(SampleCapture, DifferentActionsAreAboveTau) {
  // Frames from the middle of clearly different actions, and from the holds.
  const std::vector<std::string> actions{"raise_arms",    "bow",          "squat",
                                         "hands_on_hips", "hands_joined", "stand"};
  std::vector<std::vector<ReebGraph>> gs;
  for (const std::string& a : actions) {
    const SynthSegment* s = segment(a);
    ASSERT_NE(s, nullptr) << a;
    const std::uint32_t mid = (s->first + kBlendFrames + s->last) / 2;
    gs.push_back({graph(mid - 2), graph(mid + 2)});
  }
  for (std::size_t i = 0; i < actions.size(); ++i) {
    for (std::size_t j = i + 1; j < actions.size(); ++j) {
      double least = 1;
      for (const ReebGraph& a : gs[i]) {
        for (const ReebGraph& b : gs[j]) least = std::min(least, reeb_dissimilarity(a, b));
      }
      std::printf("%s vs %s: min %.4f\n", actions[i].c_str(), actions[j].c_str(), least);
      // Known limit (spec/topology.md §6): arms raised and hands joined over the head differ by
      // the hands touching (a handle), which this descriptor barely sees; not asserted.
      if (actions[i] == "raise_arms" && actions[j] == "hands_joined") continue;
      EXPECT_GT(least, 0.1) << actions[i] << " vs " << actions[j];
    }
  }
}

TEST(SampleCapture, LowerBoundNeverExceedsSim) {
  // 30 frames spread over the capture (every action), all ordered pairs.
  std::vector<ReebGraph> gs;
  const std::uint32_t n = capture().frame_count();
  for (std::uint32_t f = 0; f < n; f += n / 30) gs.push_back(graph(f));
  int pruned = 0, pairs = 0;
  for (const ReebGraph& a : gs) {
    for (const ReebGraph& b : gs) {
      const double lb = reeb_dissimilarity_lower_bound(a, b);
      ASSERT_LE(lb, reeb_dissimilarity(a, b));
      pruned += lb >= 0.1;
      ++pairs;
    }
  }
  std::printf("lower bound >= tau on %d of %d pairs\n", pruned, pairs);
  EXPECT_GT(pruned, pairs / 2);  // useful for the leader rule, not only correct
}

TEST(SampleCapture, InvariantToRigidMotionAndScale) {
  auto frame = capture().frame(FrameIndex(segment("bow")->first + 30));
  ASSERT_TRUE(frame.ok());
  const ReebGraph g = analyze_mesh(frame->mesh).value();
  const Eigen::Matrix3f rot =
      Eigen::AngleAxisf(2.1f, Vec3f(0.2f, 1.0f, -0.4f).normalized()).toRotationMatrix();
  Mesh m = frame->mesh;
  for (Vec3f& p : m.positions) p = 0.7f * (rot * p) + Vec3f(1.5f, -3.0f, 0.25f);
  EXPECT_LE(reeb_dissimilarity(g, analyze_mesh(m).value()), 0.02);
}

TEST(SampleCapture, MuMatchesExactAllSourceDijkstraOnADefaultFrame) {
  // The reference (every vertex a source, full-resolution edge graph) takes about a minute.
  auto frame = capture().frame(FrameIndex(80));
  ASSERT_TRUE(frame.ok());
  TopologyOptions exact;
  exact.exact = true;
  const MorseFunction a = compute_morse_function(frame->mesh).value();
  const MorseFunction b = compute_morse_function(frame->mesh, exact).value();
  double sum = 0, worst = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < a.mu.size(); ++v) {
    if (std::isnan(b.mu[v])) continue;
    const double d = std::abs(double(a.mu[v]) - double(b.mu[v]));
    sum += d;
    worst = std::max(worst, d);
    ++n;
  }
  std::printf("30k frame: mean |dmu| %.4f, max %.4f over %zu vertices\n", sum / double(n), worst,
              n);
  EXPECT_LE(sum / double(n), 0.02);
  EXPECT_LE(worst, 0.06);
}

}  // namespace
}  // namespace t3dv
