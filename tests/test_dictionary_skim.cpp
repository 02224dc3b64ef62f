// Skim levels 0–3 on synthetic timelines with holds and repeated cycles.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "t3dv/skim.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using testing::LabelOracle;
using testing::PoseOracle;
using testing::scripted_sequence;

struct Learned {
  std::unique_ptr<PoseOracle> oracle;
  Dictionary dict;
};

Learned learn(std::uint32_t frames, std::uint32_t seed) {
  Learned l;
  l.oracle = std::make_unique<PoseOracle>(scripted_sequence(frames, seed).poses);
  auto d = learn_dictionary(*l.oracle, {});
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  l.dict = std::move(d).value();
  return l;
}

bool contains(const std::vector<FrameIndex>& v, FrameIndex f) {
  return std::binary_search(v.begin(), v.end(), f);
}

void check_common_invariants(const Dictionary& d, const SkimTables& t, const SkimOptions& o = {}) {
  ASSERT_EQ(t.levels.size(), 4u);
  const std::uint32_t n = d.frame_count();
  EXPECT_EQ(t.levels[0].stored.size(), n);
  EXPECT_EQ(t.levels[0].timeline.size(), n);
  EXPECT_EQ(t.levels[1].timeline.size(), n);
  std::set<std::uint32_t> all_classes, kept_at_level3;
  std::vector<std::uint32_t> size(d.class_count(), 0);
  for (auto c : d.frame_class) {
    all_classes.insert(c.value());
    ++size[c.value()];
  }
  for (std::uint32_t c : all_classes)
    if (size[c] >= o.level3_min_class_seconds * d.fps) kept_at_level3.insert(c);
  for (const auto& lv : t.levels) {
    // Never removes a class's last output frame (level 3: of a class of at least
    // level3_min_class_seconds; smaller ones may vanish).
    std::set<std::uint32_t> seen;
    for (FrameIndex f : lv.timeline) seen.insert(d.frame_class[f.value()].value());
    if (lv.level == 3) {
      for (std::uint32_t c : kept_at_level3) EXPECT_TRUE(seen.count(c)) << "class " << c;
    } else {
      EXPECT_EQ(seen, all_classes) << "level " << lv.level;
    }
    EXPECT_TRUE(std::is_sorted(lv.timeline.begin(), lv.timeline.end()));
    EXPECT_TRUE(std::is_sorted(lv.stored.begin(), lv.stored.end()));
    // Every timeline frame is stored or has stored anchors in its class run.
    for (FrameIndex f : lv.timeline) {
      if (contains(lv.stored, f)) continue;
      auto it = std::lower_bound(lv.stored.begin(), lv.stored.end(), f);
      ASSERT_TRUE(it != lv.stored.begin() && it != lv.stored.end());
      const FrameIndex a = *(it - 1), b = *it;
      for (std::uint32_t x = a.value(); x <= b.value(); ++x)
        EXPECT_EQ(d.frame_class[x], d.frame_class[f.value()]) << "anchor outside the class run";
    }
  }
  // Cuts splice at junctions: both ends on the timeline after the cut, same class.
  for (const auto& c : t.cuts) {
    EXPECT_EQ(d.frame_class[c.first.value()], d.frame_class[c.last.value()]);
    EXPECT_GT(c.removed, 0u);
  }
}

TEST(Skim, LevelsOnHoldHeavySequence) {
  Learned l = learn(3000, 11);
  const Dictionary& d = l.dict;
  SkimOptions o;
  auto t = compute_skims(d, o, {}, l.oracle.get());
  ASSERT_TRUE(t.ok()) << t.status().to_string();
  check_common_invariants(d, *t);
  const std::uint32_t n = d.frame_count();
  // Level 1 stores at most half the frames of a hold-heavy sequence.
  EXPECT_LE(t->levels[1].stored.size() * 2, n) << t->levels[1].stored.size() << " of " << n;
  // The level-1 drop rule is error-bounded: every dropped frame within max_error of its anchors.
  const auto& s1 = t->levels[1].stored;
  for (std::uint32_t f = 0; f < n; ++f) {
    if (contains(s1, FrameIndex(f))) continue;
    auto it = std::lower_bound(s1.begin(), s1.end(), FrameIndex(f));
    const FrameIndex a = *(it - 1), b = *it;
    EXPECT_LE(b.value() - a.value() - 1, o.max_gap);
    const double e = std::max(l.oracle->dissimilarity(a, FrameIndex(f)),
                              l.oracle->dissimilarity(FrameIndex(f), b));
    EXPECT_LE(e, o.max_error);
  }
  // Level 2 removes short cycles only: its timeline is the full one minus the interiors of its
  // cuts, each an occurrence shorter than 2 s.
  std::set<std::pair<std::uint32_t, std::uint32_t>> occ;
  for (const auto& x : d.cycles.occurrences) occ.insert({x.first.value(), x.last.value()});
  std::vector<std::uint8_t> on(n, 1);
  for (std::uint32_t i = 0; i < t->level2_cut_count; ++i) {
    const auto& c = t->cuts[i];
    ASSERT_TRUE(occ.count({c.first.value(), c.last.value()}));
    EXPECT_LT(c.last.value() - c.first.value() + 1, 2.0 * d.fps);
    for (std::uint32_t f = c.first.value() + 1; f < c.last.value(); ++f) on[f] = 0;
  }
  std::vector<FrameIndex> want;
  for (std::uint32_t f = 0; f < n; ++f)
    if (on[f]) want.push_back(FrameIndex(f));
  EXPECT_EQ(t->levels[2].timeline, want);
  EXPECT_GT(t->level2_cut_count, 0u);
  EXPECT_LT(t->levels[2].timeline.size(), n);
  EXPECT_LE(t->levels[3].timeline.size(), t->levels[2].timeline.size());
  std::printf("scripted %u frames, %u classes: level 1 stores %zu, ratios L2 %.2f L3 %.2f\n", n,
              d.class_count(), t->levels[1].stored.size(), t->levels[2].ratio(n),
              t->levels[3].ratio(n));
}

TEST(Skim, Level3ReachesTheTargetOnRepetitions) {
  // A short junction pose then three 30-frame poses, ten times (no cycle shorter than 2 s):
  // every cycle can be cut except one (its classes must keep an output frame).
  std::string s;
  for (int rep = 0; rep < 10; ++rep)
    s += std::string(5, 'A') + std::string(30, 'B') + std::string(30, 'C') + std::string(30, 'D');
  std::vector<int> shape;
  for (char c : s) shape.push_back(c - 'A');
  LabelOracle oracle(shape);
  DictionaryOptions o;
  auto d = learn_dictionary(oracle, o);
  ASSERT_TRUE(d.ok());
  SkimOptions so;
  auto t = compute_skims(*d, so, {}, &oracle);
  ASSERT_TRUE(t.ok());
  check_common_invariants(*d, *t);
  const std::uint32_t n = d->frame_count();
  EXPECT_EQ(t->level2_cut_count, 0u);  // every occurrence is >= 67 frames > 2 s
  EXPECT_GE(t->levels[3].ratio(n), so.target_ratio);
  EXPECT_LT(t->levels[3].ratio(n), 2 * so.target_ratio);  // greedily near it, not far beyond
  EXPECT_EQ(t->levels[3].timeline.size(), 140u);  // 8 cuts of 90 frames keep 230 > 190, a 9th 140
  // Level 1 on identical frames: run ends plus one frame per max_gap + 1.
  EXPECT_LE(t->levels[1].stored.size() * 4, n);
  // The target-ratio skim at 3 stops at the nearest cut prefix.
  auto s3 = skim_for_target_ratio(*d, *t, 3.0);
  ASSERT_TRUE(s3.ok());
  EXPECT_EQ(s3->level, 3u);
  EXPECT_NEAR(s3->ratio(n), 3.0, 0.5);
}

TEST(Skim, CallerSuppliedErrorBoundsTheDrop) {
  Learned l = learn(1500, 3);
  // A geometric-like error: the gap length in frames times 0.01.
  InterpolationError err = [](FrameIndex f, FrameIndex a, FrameIndex b) {
    return 0.01 * double(std::min(f.value() - a.value(), b.value() - f.value()));
  };
  SkimOptions o;
  o.max_error = 0.025;  // at most 2 frames from an anchor: gaps of <= 5 frames
  auto t = compute_skims(l.dict, o, err);
  ASSERT_TRUE(t.ok());
  const auto& s1 = t->levels[1].stored;
  for (std::size_t i = 1; i < s1.size(); ++i) {
    if (l.dict.frame_class[s1[i - 1].value()] != l.dict.frame_class[s1[i].value()]) continue;
    EXPECT_LE(s1[i].value() - s1[i - 1].value() - 1, 5u);
  }
  SkimOptions strict;
  strict.max_error = 0.0;
  auto t0 = compute_skims(l.dict, strict, [](FrameIndex, FrameIndex, FrameIndex) { return 0.5; });
  ASSERT_TRUE(t0.ok());
  EXPECT_EQ(t0->levels[1].stored.size(), l.dict.frame_count());  // nothing within error: all stored
  EXPECT_FALSE(
      compute_skims(l.dict, o, [](FrameIndex, FrameIndex, FrameIndex) { return NAN; }).ok());
}

TEST(Skim, GoldenShortCycleCut) {
  // 50 A, 10 B, 50 A, 100 C, 50 A at 25 fps: the B excursion [49, 60] (12 frames < 50) is cut at
  // level 2; the C excursion [109, 210] (102 frames) is not.
  std::string s = std::string(50, 'A') + std::string(10, 'B') + std::string(50, 'A') +
                  std::string(100, 'C') + std::string(50, 'A') + std::string(10, 'B');
  std::vector<int> shape;
  for (char c : s) shape.push_back(c - 'A');
  LabelOracle oracle(shape);
  DictionaryOptions o;
  o.isolated.enabled = false;
  auto d = learn_dictionary(oracle, o);
  ASSERT_TRUE(d.ok());
  auto t = compute_skims(*d, {}, {}, &oracle);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->level2_cut_count, 1u);
  EXPECT_EQ(t->cuts[0].first, FrameIndex(49));
  EXPECT_EQ(t->cuts[0].last, FrameIndex(60));
  EXPECT_EQ(t->cuts[0].removed, 10u);
  EXPECT_EQ(t->levels[2].timeline.size(), s.size() - 10);
  // Identical frames: level 1 stores the run ends and one frame per max_gap + 1.
  EXPECT_LT(t->levels[1].stored.size(), s.size() / 8);
  // B keeps its last output frames (the final run), C cannot be cut away entirely.
  check_common_invariants(*d, *t);
}

TEST(Skim, NeverRemovesTheLastFrameOfAClass) {
  // A B A: the only B frames lie inside the only occurrence: it must not be cut (level 3 keeps
  // every class here; by default it may drop a class of fewer than 0.5 s, test_skim_levels).
  std::vector<int> shape{0, 0, 0, 1, 1, 0, 0, 0};
  LabelOracle oracle(shape);
  DictionaryOptions o;
  o.isolated.enabled = false;
  auto d = learn_dictionary(oracle, o);
  ASSERT_TRUE(d.ok());
  SkimOptions keep_all;
  keep_all.level3_min_class_seconds = 0;
  auto t = compute_skims(*d, keep_all, {}, &oracle);
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->cuts.empty());
  EXPECT_EQ(t->levels[3].timeline.size(), shape.size());
}

TEST(Skim, TargetRatioPicksTheNearestPrefix) {
  Learned l = learn(3000, 11);
  auto t = compute_skims(l.dict, {}, {}, l.oracle.get());
  ASSERT_TRUE(t.ok());
  const std::uint32_t n = l.dict.frame_count();
  for (double x : {1.0, 1.5, 2.0, 3.0, 4.0, 5.0}) {
    auto s = skim_for_target_ratio(l.dict, *t, x);
    ASSERT_TRUE(s.ok());
    // No prefix of the cuts is nearer.
    std::uint64_t kept = n;
    double best = std::abs(1.0 - x);
    for (const auto& c : t->cuts) {
      kept -= c.removed;
      best = std::min(best, std::abs(double(n) / double(kept) - x));
    }
    EXPECT_NEAR(std::abs(s->ratio(n) - x), best, 1e-12) << x;
  }
  EXPECT_EQ(skim_for_target_ratio(l.dict, *t, 1.0)->timeline.size(), n);
  EXPECT_FALSE(skim_for_target_ratio(l.dict, *t, 0.5).ok());
  EXPECT_FALSE(skim_for_target_ratio(l.dict, *t, NAN).ok());
}

TEST(Skim, DegenerateInputs) {
  LabelOracle one({0});
  auto d1 = learn_dictionary(one, {});
  ASSERT_TRUE(d1.ok());
  auto t1 = compute_skims(*d1, {}, {}, &one);
  ASSERT_TRUE(t1.ok());
  for (const auto& lv : t1->levels) {
    EXPECT_EQ(lv.stored.size(), 1u);
    EXPECT_EQ(lv.timeline.size(), 1u);
  }
  std::vector<int> all(200);
  for (int i = 0; i < 200; ++i) all[i] = i;
  LabelOracle diff(all);
  auto d2 = learn_dictionary(diff, {});
  ASSERT_TRUE(d2.ok());
  auto t2 = compute_skims(*d2, {}, {}, &diff);
  ASSERT_TRUE(t2.ok());
  EXPECT_EQ(t2->levels[1].stored.size(), 200u);
  EXPECT_EQ(t2->levels[3].timeline.size(), 200u);
  Dictionary empty;
  EXPECT_FALSE(compute_skims(empty, {}, {}, &one).ok());
  EXPECT_FALSE(compute_skims(*d1, {}, {}, nullptr).ok());
  SkimOptions bad;
  bad.target_ratio = 0.5;
  EXPECT_FALSE(compute_skims(*d1, bad, {}, &one).ok());
}

}  // namespace
}  // namespace t3dv
