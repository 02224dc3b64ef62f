// Dictionary learning: the leader rule against the exhaustive rule, transition probabilities,
// cycles on hand-written timelines, isolated patterns, annotations, queries, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "t3dv/dictionary.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using testing::LabelOracle;
using testing::PoseOracle;
using testing::scripted_sequence;

std::vector<std::uint32_t> ids(const std::vector<ClusterIndex>& v) {
  std::vector<std::uint32_t> out;
  for (auto c : v) out.push_back(c.value());
  return out;
}

// Hand-written timelines: one letter per frame, 'A' is shape 0, 'B' shape 1, ...
std::vector<int> letters(const std::string& s) {
  std::vector<int> v;
  for (char c : s) v.push_back(c - 'A');
  return v;
}

Dictionary learn_letters(const std::string& s, bool isolated = false) {
  LabelOracle oracle(letters(s));
  DictionaryOptions o;
  o.isolated.enabled = isolated;
  auto d = learn_dictionary(oracle, o);
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  return std::move(d).value();
}

TEST(LeaderRule, MatchesExhaustivePartitionOnScriptedSequences) {
  for (std::uint32_t seed : {1u, 2u, 3u, 4u}) {
    const auto seq = scripted_sequence(1200, seed);
    PoseOracle oracle(seq.poses);
    for (double tau : {0.05, 0.1, 0.2}) {
      auto fast = cluster_leader_rule(oracle, {tau, true});
      auto slow = cluster_leader_rule_exhaustive(oracle, tau);
      ASSERT_TRUE(fast.ok() && slow.ok());
      EXPECT_EQ(ids(fast->frame_class), ids(slow->frame_class))
          << "seed " << seed << " tau " << tau;
      EXPECT_EQ(fast->leaders, slow->leaders);
      // The bound must actually prune: fewer SIM calls than the exhaustive run.
      EXPECT_LT(fast->stats.sim_calls, slow->stats.sim_calls);
      EXPECT_GT(fast->stats.pruned, 0u);
      EXPECT_GT(fast->class_count(), 1u);
    }
  }
}

TEST(LeaderRule, ImplementsTheRuleLiterally) {
  // Brute-force statement of the rule, independently of the implementation's loop.
  const auto seq = scripted_sequence(1000, 9);
  PoseOracle oracle(seq.poses);
  const double tau = 0.1;
  auto c = cluster_leader_rule(oracle, {tau, true});
  ASSERT_TRUE(c.ok());
  for (std::uint32_t t = 0; t < oracle.frame_count(); ++t) {
    const std::uint32_t k = c->frame_class[t].value();
    if (c->leaders[k] == FrameIndex(t)) {
      for (std::uint32_t j = 0; j < k; ++j)  // a founder matches no earlier leader
        EXPECT_GE(oracle.dissimilarity(c->leaders[j], FrameIndex(t)), tau);
    } else {
      EXPECT_LT(oracle.dissimilarity(c->leaders[k], FrameIndex(t)), tau);
      EXPECT_LT(c->leaders[k], FrameIndex(t));
      for (std::uint32_t j = 0; j < k; ++j)
        EXPECT_GE(oracle.dissimilarity(c->leaders[j], FrameIndex(t)), tau);
    }
  }
}

TEST(LeaderRule, RecurringPoseJoinsItsOldClass) {
  Dictionary d = learn_letters("AAAABBBBCCCCAAAA");
  EXPECT_EQ(d.class_count(), 3u);
  EXPECT_EQ(ids(d.frame_class),
            (std::vector<std::uint32_t>{0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 0, 0, 0, 0}));
}

TEST(Markov, TransitionProbabilitiesSumToOnePerClass) {
  const auto seq = scripted_sequence(1500, 5);
  PoseOracle oracle(seq.poses);
  auto d = learn_dictionary(oracle, {});
  ASSERT_TRUE(d.ok());
  const auto& g = d->graph;
  std::uint64_t total = 0;
  for (const auto& e : g.counts()) total += e.count;
  EXPECT_EQ(total, d->frame_count() - 1u);
  double occ = 0;
  for (std::uint32_t c = 0; c < d->class_count(); ++c) {
    const ClusterIndex ci(c);
    occ += g.occurrence(ci);
    double sum = 0;
    for (std::uint32_t j = 0; j < d->class_count(); ++j) sum += g.transition(ci, ClusterIndex(j));
    if (g.leave_count(ci) > 0)
      EXPECT_NEAR(sum, 1.0, 1e-12) << "class " << c;
    else
      EXPECT_EQ(sum, 0.0);
    EXPECT_EQ(g.transition(ci, ci), 0.0);
    EXPECT_GE(g.stay(ci), 0.0);
    EXPECT_LE(g.stay(ci), 1.0);
    // N+ ordered by decreasing probability.
    const auto succ = g.successors(ci);
    for (std::size_t i = 1; i < succ.size(); ++i)
      EXPECT_GE(g.transition(ci, succ[i - 1]), g.transition(ci, succ[i]));
  }
  EXPECT_NEAR(occ, 1.0, 1e-12);
}

TEST(Markov, GoldenCounts) {
  Dictionary d = learn_letters("AABBCAADDA");
  const auto& g = d.graph;
  EXPECT_EQ(g.count(ClusterIndex(0), ClusterIndex(0)), 2u);
  EXPECT_EQ(g.count(ClusterIndex(0), ClusterIndex(1)), 1u);
  EXPECT_EQ(g.count(ClusterIndex(0), ClusterIndex(3)), 1u);
  EXPECT_DOUBLE_EQ(g.transition(ClusterIndex(0), ClusterIndex(1)), 0.5);
  EXPECT_DOUBLE_EQ(g.transition(ClusterIndex(0), ClusterIndex(3)), 0.5);
  EXPECT_DOUBLE_EQ(g.stay(ClusterIndex(0)), 0.5);  // A->A 2 of A's 4 outgoing pairs
  EXPECT_DOUBLE_EQ(g.occurrence(ClusterIndex(0)), 0.5);
  EXPECT_DOUBLE_EQ(g.transition(ClusterIndex(2), ClusterIndex(0)), 1.0);
}

TEST(Cycles, GoldenOccurrences) {
  Dictionary d = learn_letters("AABBCAADDA");
  const auto& occ = d.cycles.occurrences;
  ASSERT_EQ(occ.size(), 2u);
  EXPECT_EQ(occ[0].first, FrameIndex(1));
  EXPECT_EQ(occ[0].last, FrameIndex(5));
  EXPECT_EQ(occ[0].junction, ClusterIndex(0));
  EXPECT_EQ(occ[0].size, 5u);
  EXPECT_EQ(occ[0].run_count, 4u);
  EXPECT_DOUBLE_EQ(occ[0].relevance, 0.5);  // P(B|A) P(C|B) P(A|C) = 0.5 * 1 * 1
  EXPECT_EQ(occ[1].first, FrameIndex(6));
  EXPECT_EQ(occ[1].last, FrameIndex(9));
  EXPECT_EQ(occ[1].size, 4u);
  EXPECT_DOUBLE_EQ(occ[1].relevance, 0.5);
  ASSERT_EQ(d.cycles.cycles.size(), 2u);
  EXPECT_EQ(ids(d.cycles.cycles[0].classes), (std::vector<std::uint32_t>{0, 1, 2, 0}));
  EXPECT_EQ(ids(d.cycles.cycles[1].classes), (std::vector<std::uint32_t>{0, 3, 0}));
}

TEST(Cycles, AlternationGroupsRepeatedOccurrences) {
  Dictionary d = learn_letters("ABABAB");
  const auto& occ = d.cycles.occurrences;
  ASSERT_EQ(occ.size(), 4u);
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> want{{0, 2}, {1, 3}, {2, 4}, {3, 5}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(occ[i].first.value(), want[i].first);
    EXPECT_EQ(occ[i].last.value(), want[i].second);
    EXPECT_DOUBLE_EQ(occ[i].relevance, 1.0);
  }
  ASSERT_EQ(d.cycles.cycles.size(), 2u);
  EXPECT_EQ(d.cycles.cycles[0].occurrences, (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(d.cycles.cycles[1].occurrences, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_DOUBLE_EQ(d.cycles.cycles[0].mean_size, 3.0);
}

TEST(Cycles, NoCycleWithoutRevisit) {
  EXPECT_TRUE(learn_letters("AAABBBCCC").cycles.occurrences.empty());
  EXPECT_TRUE(learn_letters("A").cycles.occurrences.empty());
}

TEST(Cycles, CapsBoundAdversarialTimelines) {
  // 1..n repeated: n occurrences each n runs long; with the caps only the first few are listed
  // and none is grouped, in linear time.
  std::vector<ClusterIndex> fc;
  const std::uint32_t n = 3000;
  for (int rep = 0; rep < 3; ++rep)
    for (std::uint32_t c = 0; c < n; ++c) fc.push_back(ClusterIndex(c));
  std::vector<std::uint32_t> sizes(n, 3);
  MarkovGraph g(sizes, count_transitions(fc));
  CycleOptions o;
  o.max_occurrences = 100;
  o.max_cycle_runs = 64;
  auto cs = find_cycles(fc, g, o);
  EXPECT_TRUE(cs.truncated);
  EXPECT_EQ(cs.occurrences.size(), 100u);
  EXPECT_TRUE(cs.cycles.empty());
  for (const auto& x : cs.occurrences) EXPECT_NEAR(x.relevance, 1.0, 1e-9);
}

TEST(IsolatedPatterns, PaperExampleIsReclassified) {
  // {ci, ci, cj, ci, ci}: cj within the relaxed threshold (2 tau = 0.2) of ci's leader.
  LabelOracle near(letters("AABAA"), {{0, 0.15}, {0.15, 0}});
  DictionaryOptions o;
  o.clustering.tau = 0.1;
  LearningReport rep;
  auto d = learn_dictionary(near, o, &rep);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(rep.classes_before_reclassification, 2u);
  EXPECT_EQ(rep.reclassification.frames_reclassified, 1u);
  EXPECT_EQ(rep.reclassification.classes_removed, 1u);
  EXPECT_EQ(d->class_count(), 1u);
  EXPECT_EQ(d->classes[0].size, 5u);
  EXPECT_EQ(d->graph.count(ClusterIndex(0), ClusterIndex(0)), 4u);

  // Beyond the relaxed threshold: kept.
  LabelOracle far(letters("AABAA"), {{0, 0.25}, {0.25, 0}});
  auto d2 = learn_dictionary(far, o);
  ASSERT_TRUE(d2.ok());
  EXPECT_EQ(d2->class_count(), 2u);
}

TEST(IsolatedPatterns, ShortFlanksLongRunsAndLeadersAreKept) {
  const std::vector<std::vector<double>> t{{0, 0.15, 0.15}, {0.15, 0, 0.15}, {0.15, 0.15, 0}};
  DictionaryOptions o;
  // Flank of one frame: not isolated.
  EXPECT_EQ(learn_dictionary(LabelOracle(letters("ABAA"), t), o)->class_count(), 2u);
  // A run of 3 > max_run 2: not isolated.
  EXPECT_EQ(learn_dictionary(LabelOracle(letters("AABBBAA"), t), o)->class_count(), 2u);
  // B's leader run is isolated but B has frames later: kept (moving a leader would redefine B);
  // B's second isolated run joins A; class B stays with its first run.
  auto d = learn_dictionary(LabelOracle(letters("AABAABBBB"), t), o);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(ids(d->frame_class), (std::vector<std::uint32_t>{0, 0, 1, 0, 0, 1, 1, 1, 1}));
  // Two isolated runs of a class without other frames: both reclassified, class gone, C renumbered.
  auto d3 = learn_dictionary(LabelOracle(letters("AABAABAACC"), t), o);
  ASSERT_TRUE(d3.ok());
  EXPECT_EQ(ids(d3->frame_class), (std::vector<std::uint32_t>{0, 0, 0, 0, 0, 0, 0, 0, 1, 1}));
  EXPECT_EQ(d3->classes[1].leader, FrameIndex(8));
}

TEST(Annotations, MajorityLabelAndActionSegments) {
  Dictionary d = learn_letters("AAAABBBAA");
  std::vector<std::string> labels{"stand", "stand", "stand", "wave", "wave",
                                  "wave",  "wave",  "stand", "stand"};
  ASSERT_TRUE(annotate_classes(d, labels).ok());
  EXPECT_EQ(d.classes[0].label, "stand");
  EXPECT_DOUBLE_EQ(d.classes[0].label_confidence, 5.0 / 6.0);
  EXPECT_EQ(d.classes[1].label, "wave");
  EXPECT_DOUBLE_EQ(d.classes[1].label_confidence, 1.0);
  const auto segs = action_segments(class_labels_per_frame(d));
  ASSERT_EQ(segs.size(), 3u);
  EXPECT_EQ(segs[0].label, "stand");
  EXPECT_EQ(segs[0].last, FrameIndex(3));
  EXPECT_EQ(segs[1].first, FrameIndex(4));
  EXPECT_EQ(segs[1].last, FrameIndex(6));
  EXPECT_EQ(segs[2].first, FrameIndex(7));
  // Ties go to the smallest label; empty labels do not vote.
  Dictionary t = learn_letters("AAAA");
  ASSERT_TRUE(annotate_classes(t, {"b", "a", "", ""}).ok());
  EXPECT_EQ(t.classes[0].label, "a");
  EXPECT_DOUBLE_EQ(t.classes[0].label_confidence, 0.25);
}

TEST(Annotations, WrongFrameCountIsAnError) {
  Dictionary d = learn_letters("AAB");
  const Status s = annotate_classes(d, {"x", "y"});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("2 frames"), std::string::npos) << s.message();
}

TEST(Queries, LabelAndShapeRanges) {
  Dictionary d = learn_letters("AABBBAACCA");
  ASSERT_TRUE(annotate_classes(d, {"s", "s", "w", "w", "w", "s", "s", "j", "j", "s"}).ok());
  const auto s = frames_with_label(d, "s");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[1], (FrameRange{FrameIndex(5), FrameIndex(6)}));
  EXPECT_TRUE(frames_with_label(d, "nothing").empty());
  auto r = frames_of_class(d, ClusterIndex(1));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0], (FrameRange{FrameIndex(2), FrameIndex(4)}));
  EXPECT_FALSE(frames_of_class(d, ClusterIndex(7)).ok());
  // A query shape identical to 'C' falls in class 2.
  const auto shape = letters("AABBBAACCA");
  auto c =
      class_of_shape(d, [&](FrameIndex leader) { return shape[leader.value()] == 2 ? 0.0 : 1.0; });
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c->has_value());
  EXPECT_EQ(**c, ClusterIndex(2));
  auto none = class_of_shape(d, [](FrameIndex) { return 1.0; });
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  EXPECT_FALSE(class_of_shape(d, [](FrameIndex) { return NAN; }).ok());
}

class BadOracle : public ShapeOracle {
 public:
  explicit BadOracle(double v) : v_(v) {}
  std::uint32_t frame_count() const override { return 3; }
  double dissimilarity(FrameIndex, FrameIndex) const override { return v_; }
  double v_;
};

TEST(BadInput, EmptyOneIdenticalDifferent) {
  LabelOracle empty({});
  auto e = learn_dictionary(empty, {});
  EXPECT_EQ(e.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(e.status().message().find("empty"), std::string::npos);

  Dictionary one = learn_letters("A");
  EXPECT_EQ(one.class_count(), 1u);
  EXPECT_TRUE(one.graph.counts().empty());
  EXPECT_EQ(one.graph.stay(ClusterIndex(0)), 0.0);

  Dictionary same = learn_letters(std::string(500, 'A'));
  EXPECT_EQ(same.class_count(), 1u);
  ASSERT_EQ(same.graph.counts().size(), 1u);
  EXPECT_EQ(same.graph.counts()[0].count, 499u);
  EXPECT_DOUBLE_EQ(same.graph.stay(ClusterIndex(0)), 1.0);

  std::vector<int> all(300);
  for (int i = 0; i < 300; ++i) all[i] = i;
  auto diff = learn_dictionary(LabelOracle(all), {});
  ASSERT_TRUE(diff.ok());
  EXPECT_EQ(diff->class_count(), 300u);
  EXPECT_EQ(diff->graph.counts().size(), 299u);
  EXPECT_TRUE(diff->cycles.occurrences.empty());

  for (double v : {double(NAN), -0.1, 1.5, double(INFINITY)}) {
    auto b = learn_dictionary(BadOracle(v), {});
    EXPECT_EQ(b.status().code(), StatusCode::kInvalidArgument) << v;
  }
  DictionaryOptions o;
  o.clustering.tau = 0;
  EXPECT_FALSE(learn_dictionary(LabelOracle(letters("AB")), o).ok());
  o.clustering.tau = 0.1;
  o.fps = 0;
  EXPECT_FALSE(learn_dictionary(LabelOracle(letters("AB")), o).ok());
}

}  // namespace
}  // namespace t3dv
