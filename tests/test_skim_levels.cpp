// Skim levels 1 and 3 on hand-built class sequences with known answers (spec/dictionary.md §7):
// level 3 cuts repetitions through transitional classes and along the spliced timeline's own
// occurrences, keeps classes of at least level3_min_class_seconds, replays through
// skim_for_target_ratio; level 1 keeps its error bound within the codec's interpolation runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "t3dv/skim.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using testing::LabelOracle;

struct Fixed {
  std::unique_ptr<LabelOracle> oracle;
  Dictionary dict;
};

// A dictionary whose classes are exactly the given per-frame shapes (distinct shapes are
// dissimilar 1, equal ones 0; no isolated-pattern pass).
Fixed fixed(const std::vector<int>& shape, double fps) {
  Fixed f;
  f.oracle = std::make_unique<LabelOracle>(shape);
  DictionaryOptions o;
  o.isolated.enabled = false;
  o.fps = fps;
  auto d = learn_dictionary(*f.oracle, o);
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  f.dict = std::move(d).value();
  return f;
}

std::vector<int> from_blocks(const std::vector<std::pair<int, int>>& blocks) {
  std::vector<int> s;
  for (auto [shape, count] : blocks) s.insert(s.end(), std::size_t(count), shape);
  return s;
}

std::vector<FrameIndex> range(std::uint32_t first, std::uint32_t last) {
  std::vector<FrameIndex> v;
  for (std::uint32_t f = first; f <= last; ++f) v.push_back(FrameIndex(f));
  return v;
}

void append(std::vector<FrameIndex>& v, const std::vector<FrameIndex>& w) {
  v.insert(v.end(), w.begin(), w.end());
}

// Ten repetitions of A(5) X_k(1) B(30) C(30), then A(5), at 25 fps: every occurrence of the
// dictionary holds a one-frame transition X_k found nowhere else.
std::vector<int> repetitions_with_transitions() {
  std::vector<std::pair<int, int>> blocks;
  for (int k = 0; k < 10; ++k) blocks.insert(blocks.end(), {{0, 5}, {10 + k, 1}, {1, 30}, {2, 30}});
  blocks.push_back({0, 5});
  return from_blocks(blocks);
}

TEST(SkimLevel3, CutsRepetitionsThroughTransitionalClasses) {
  const auto shape = repetitions_with_transitions();
  ASSERT_EQ(shape.size(), 665u);
  Fixed f = fixed(shape, 25.0);
  SkimOptions o;
  auto t = compute_skims(f.dict, o, {}, f.oracle.get());
  ASSERT_TRUE(t.ok()) << t.status().to_string();
  // Level 2: the short occurrences (B and C junctions, 38 frames) all hold an X_k: none is cut.
  EXPECT_EQ(t->level2_cut_count, 0u);
  EXPECT_EQ(t->levels[2].timeline.size(), 665u);
  // Level 3, round 1 (occurrences of 63 frames first): the A junctions of repetitions 0..7 are
  // cut (61 frames each; the 9th would keep fewer than 665 / 5 = 133), then the B junction of
  // repetitions 8 -> 9 (C8 A9 X9, 36 frames). Round 2 has one occurrence (A, holding all of B):
  // not cut. What stays: A of repetitions 0..8, X8, B8, B9, C9 and the last A.
  std::vector<FrameIndex> want;
  for (std::uint32_t r = 0; r <= 8; ++r) append(want, range(66 * r, 66 * r + 4));
  append(want, range(533, 563));  // X8, B8
  append(want, range(600, 664));  // B9, C9, A
  EXPECT_EQ(t->levels[3].timeline, want);
  EXPECT_EQ(t->levels[3].timeline.size(), 141u);
  EXPECT_LE(t->levels[3].timeline.size() * 4, shape.size());  // <= 1/4 on repetitions
  ASSERT_EQ(t->cuts.size(), 9u);
  for (std::uint32_t k = 0; k < 8; ++k) {
    EXPECT_EQ(t->cuts[k].first, FrameIndex(66 * k + 4));
    EXPECT_EQ(t->cuts[k].last, FrameIndex(66 * (k + 1)));
    EXPECT_EQ(t->cuts[k].removed, 61u);
  }
  EXPECT_EQ(t->cuts[8].first, FrameIndex(563));
  EXPECT_EQ(t->cuts[8].last, FrameIndex(600));
  EXPECT_EQ(t->cuts[8].removed, 36u);
  EXPECT_FALSE(t->level3_truncated);
  // The stored set of level 3 covers its timeline (stored, or two stored anchors in its run).
  const auto& s1 = t->levels[1].stored;
  const auto& s3 = t->levels[3].stored;
  for (FrameIndex x : t->levels[3].timeline) {
    if (std::binary_search(s3.begin(), s3.end(), x)) continue;
    auto it = std::lower_bound(s1.begin(), s1.end(), x);
    ASSERT_TRUE(it != s1.begin() && it != s1.end());
    EXPECT_TRUE(std::binary_search(s3.begin(), s3.end(), *(it - 1)));
    EXPECT_TRUE(std::binary_search(s3.begin(), s3.end(), *it));
  }

  // Keeping every class (the level-2 rule) blocks every cut: level 3 is the full timeline.
  SkimOptions keep_all;
  keep_all.level3_min_class_seconds = 0;
  auto k = compute_skims(f.dict, keep_all, {}, f.oracle.get());
  ASSERT_TRUE(k.ok());
  EXPECT_EQ(k->levels[3].timeline.size(), 665u);
  EXPECT_TRUE(k->cuts.empty());
}

TEST(SkimLevel3, TargetRatioReplaysTheLevel3Cuts) {
  Fixed f = fixed(repetitions_with_transitions(), 25.0);
  auto t = compute_skims(f.dict, {}, {}, f.oracle.get());
  ASSERT_TRUE(t.ok());
  const std::uint32_t n = f.dict.frame_count();
  // Every cut: level 3 (the replay removes classes level 3 removed, X_0..X_7, X_9).
  auto all = skim_for_target_ratio(f.dict, *t, 100.0);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->level, 3u);
  EXPECT_EQ(all->timeline, t->levels[3].timeline);
  EXPECT_EQ(all->stored, t->levels[3].stored);
  // 2:1 -> the prefix of 5 cuts (665 - 305 = 360 frames, 1.85:1; 6 cuts give 2.22:1).
  auto two = skim_for_target_ratio(f.dict, *t, 2.0);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->timeline.size(), 360u);
  EXPECT_NEAR(two->ratio(n), 665.0 / 360.0, 1e-12);
}

TEST(SkimLevel3, CutsOccurrencesOfTheSplicedTimeline) {
  // J L L J L*15 J*15 L L J J L*15 at 10 fps (short cycles: < 20 frames). Level 2 cuts the L
  // excursion [2, 4] (removing the J at 3) and the J excursion [33, 36] (removing L at 34, 35);
  // every other occurrence of the dictionary then lacks a junction frame. On the spliced
  // timeline J(0) L(1..18) J(19..37) L(38..52) the J visits 0 and 19 are consecutive: level 3
  // cuts [0, 19] (L keeps its last run).
  const auto shape =
      from_blocks({{0, 1}, {1, 2}, {0, 1}, {1, 15}, {0, 15}, {1, 2}, {0, 2}, {1, 15}});
  ASSERT_EQ(shape.size(), 53u);
  Fixed f = fixed(shape, 10.0);
  auto t = compute_skims(f.dict, {}, {}, f.oracle.get());
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->level2_cut_count, 2u);
  EXPECT_EQ(t->levels[2].timeline.size(), 50u);
  ASSERT_EQ(t->cuts.size(), 3u);
  EXPECT_EQ(t->cuts[2].first, FrameIndex(0));
  EXPECT_EQ(t->cuts[2].last, FrameIndex(19));
  EXPECT_EQ(t->cuts[2].removed, 17u);
  std::vector<FrameIndex> want{FrameIndex(0)};
  append(want, range(19, 33));
  append(want, range(36, 52));
  EXPECT_EQ(t->levels[3].timeline, want);
  // Both classes are long: keeping every class changes nothing here.
  SkimOptions keep_all;
  keep_all.level3_min_class_seconds = 0;
  auto k = compute_skims(f.dict, keep_all, {}, f.oracle.get());
  ASSERT_TRUE(k.ok());
  EXPECT_EQ(k->levels[3].timeline, want);
}

TEST(SkimLevel3, KeepsClassesOfHalfASecond) {
  // A(30) B(30) C(30) A(30) at 25 fps: the only occurrence holds all of B and C (30 frames
  // each >= 12.5): nothing is cut, a capture without repetitions stays whole.
  Fixed f = fixed(from_blocks({{0, 30}, {1, 30}, {2, 30}, {0, 30}}), 25.0);
  auto t = compute_skims(f.dict, {}, {}, f.oracle.get());
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->levels[3].timeline.size(), 120u);
  // A(30) B(12) A(30): B is under 0.5 s (12 < 12.5 frames), level 2 keeps it (every class),
  // level 3 cuts it away; at 13 frames it stays.
  for (int b : {12, 13}) {
    Fixed g = fixed(from_blocks({{0, 30}, {1, b}, {0, 30}}), 25.0);
    auto u = compute_skims(g.dict, {}, {}, g.oracle.get());
    ASSERT_TRUE(u.ok());
    EXPECT_EQ(u->levels[2].timeline.size(), std::size_t(60 + b));
    EXPECT_EQ(u->levels[3].timeline.size(), b == 12 ? 60u : 73u) << b;
  }
  // The threshold is in seconds: at 10 fps 0.5 s is 5 frames, so 12 frames are kept.
  Fixed h = fixed(from_blocks({{0, 30}, {1, 12}, {0, 30}}), 10.0);
  auto v = compute_skims(h.dict, {}, {}, h.oracle.get());
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->levels[3].timeline.size(), 72u);
}

TEST(SkimLevel3, WorkCapStopsTheSearch) {
  Fixed f = fixed(repetitions_with_transitions(), 25.0);
  SkimOptions o;
  o.max_level3_work = 1;
  auto t = compute_skims(f.dict, o, {}, f.oracle.get());
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->level3_truncated);
  EXPECT_EQ(t->levels[3].timeline, t->levels[2].timeline);
  SkimOptions bad;
  bad.level3_min_class_seconds = -1;
  EXPECT_FALSE(compute_skims(f.dict, bad, {}, f.oracle.get()).ok());
  bad.level3_min_class_seconds = NAN;
  EXPECT_FALSE(compute_skims(f.dict, bad, {}, f.oracle.get()).ok());
}

TEST(SkimLevel1, BoundHoldsWithinInterpolationRuns) {
  // A(40) B(3) A(20); the codec's interpolation runs split A's first run at frame 25 (a keyframe
  // change). err(f; a, b) = 0.01 (b - a) with max_error 0.1: at most 9 frames dropped per gap.
  Fixed f = fixed(from_blocks({{0, 40}, {1, 3}, {0, 20}}), 25.0);
  std::vector<ClusterIndex> runs(63);
  for (std::uint32_t t = 0; t < 63; ++t)
    runs[t] = ClusterIndex(t < 25 ? 0 : t < 40 ? 1 : t < 43 ? 2 : 3);
  SkimOptions o;
  o.max_error = 0.1;
  o.interpolation_runs = &runs;
  InterpolationError err = [](FrameIndex, FrameIndex a, FrameIndex b) {
    return 0.01 * double(b.value() - a.value());
  };
  auto t = compute_skims(f.dict, o, err);
  ASSERT_TRUE(t.ok()) << t.status().to_string();
  const std::vector<std::uint32_t> want{0, 10, 20, 24, 25, 35, 39, 40, 42, 43, 53, 62};
  std::vector<std::uint32_t> got;
  for (FrameIndex x : t->levels[1].stored) got.push_back(x.value());
  EXPECT_EQ(got, want);
  // The bound, with the final anchors, which lie in the dropped frame's interpolation run.
  const auto& s1 = t->levels[1].stored;
  for (std::uint32_t x = 0; x < 63; ++x) {
    auto it = std::lower_bound(s1.begin(), s1.end(), FrameIndex(x));
    if (*it == FrameIndex(x)) continue;
    const FrameIndex a = *(it - 1), b = *it;
    EXPECT_EQ(runs[a.value()], runs[x]);
    EXPECT_EQ(runs[b.value()], runs[x]);
    EXPECT_LE(err(FrameIndex(x), a, b), o.max_error) << x;
  }
}

TEST(SkimLevel1, FirstFailingGapEndsTheSearch) {
  // A non-monotone error: only gaps of exactly 3 fail. The search from a stops at a + 3 (spec
  // §7: candidates in increasing order, stop at the first failing one), so every second frame
  // is stored though longer gaps would pass.
  Fixed f = fixed(std::vector<int>(40, 0), 25.0);
  SkimOptions o;
  o.max_error = 0.5;
  auto t = compute_skims(f.dict, o, [](FrameIndex, FrameIndex a, FrameIndex b) {
    return b.value() - a.value() == 3 ? 1.0 : 0.0;
  });
  ASSERT_TRUE(t.ok());
  std::vector<FrameIndex> want;
  for (std::uint32_t x = 0; x < 40; x += 2) want.push_back(FrameIndex(x));
  want.push_back(FrameIndex(39));
  EXPECT_EQ(t->levels[1].stored, want);
}

}  // namespace
}  // namespace t3dv
