// Recognition: the cascade reproduces the training classes, the depth limit saves SIM calls,
// provisional classes are created and matched later.
#include <gtest/gtest.h>

#include "t3dv/internal/recognition.h"
#include "test_dictionary_oracles.h"

namespace t3dv {
namespace {

using testing::LabelOracle;
using testing::PoseOracle;
using testing::scripted_sequence;

TEST(Recognition, TrainingSequenceReproducesItsClasses) {
  for (std::uint32_t seed : {1u, 2u}) {
    const auto seq = scripted_sequence(2000, seed);
    PoseOracle oracle(seq.poses);
    auto d = learn_dictionary(oracle, {});
    ASSERT_TRUE(d.ok());
    LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
      return oracle.dissimilarity(f, l.frame);  // new frames are the training frames
    };
    RecognitionOptions o;
    o.tau = d->tau;
    auto r = recognize_sequence(*d, d->frame_count(), cmp, o);
    ASSERT_TRUE(r.ok());
    std::uint32_t same = 0;
    std::uint64_t calls = 0;
    for (std::uint32_t t = 0; t < d->frame_count(); ++t) {
      same += !(*r)[t].provisional && (*r)[t].id == d->frame_class[t].value();
      calls += (*r)[t].sim_calls;
    }
    EXPECT_GE(double(same), 0.99 * d->frame_count()) << same << " of " << d->frame_count();
    // The cascade costs far fewer calls than comparing with every class.
    EXPECT_LT(double(calls) / d->frame_count(), 0.25 * d->class_count());
  }
}

TEST(Recognition, NewPerformanceLabelsAndDepthLimit) {
  const auto train = scripted_sequence(3000, 1);
  const auto test = scripted_sequence(2000, 2);  // same poses, another script
  PoseOracle oracle(train.poses);
  auto d = learn_dictionary(oracle, {});
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(annotate_classes(*d, train.labels).ok());
  PoseOracle test_oracle(test.poses);
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    if (l.provisional) return test_oracle.dissimilarity(f, l.frame);
    return oracle.against(test.poses[f.value()], l.frame);
  };
  // Accuracy on held poses (moves between pose pairs never seen in training have no label).
  // The reference: the label of the class the exhaustive leader rule gives each frame.
  std::uint32_t holds = 0, exhaustive_right = 0;
  for (std::uint32_t t = 0; t < test.poses.size(); ++t) {
    if (test.labels[t].rfind("pose", 0) != 0) continue;
    ++holds;
    for (std::uint32_t c = 0; c < d->class_count(); ++c)
      if (oracle.against(test.poses[t], d->classes[c].leader) < d->tau) {
        exhaustive_right += d->classes[c].label == test.labels[t];
        break;
      }
  }
  auto run = [&](RecognitionOptions o, double* accuracy) {
    o.tau = d->tau;
    auto r = recognize_sequence(*d, std::uint32_t(test.poses.size()), cmp, o);
    EXPECT_TRUE(r.ok());
    std::uint64_t calls = 0, right = 0;
    for (std::uint32_t t = 0; t < r->size(); ++t) {
      const auto& x = (*r)[t];
      calls += x.sim_calls;
      if (test.labels[t].rfind("pose", 0) != 0) continue;
      if (!x.provisional && d->classes[x.id].label == test.labels[t]) ++right;
    }
    *accuracy = double(right) / double(holds);
    return calls;
  };
  RecognitionOptions unlimited;
  unlimited.depth = RecognitionOptions::kUnlimited;
  RecognitionOptions literal;  // the cascade with none of the refinements
  literal.refine_earliest = false;
  literal.global_fallback = false;
  double acc2 = 0, acc_all = 0, acc_lit = 0;
  const auto calls2 = run({}, &acc2);
  const auto calls_all = run(unlimited, &acc_all);
  const auto calls_lit = run(literal, &acc_lit);
  const double exhaustive_acc = double(exhaustive_right) / holds;
  EXPECT_LT(calls2, calls_all);  // the depth limit saves calls
  EXPECT_GE(acc2, 0.98 * exhaustive_acc) << "depth 2 vs the exhaustive leader rule";
  EXPECT_LE(double(calls2) / test.poses.size(), 0.25 * d->class_count());
  std::printf(
      "recognition (%u classes): held-pose label accuracy: exhaustive %.3f; depth 2 %.3f "
      "with %.2f calls/frame; unlimited %.3f, %.2f calls/frame; literal cascade %.3f, "
      "%.2f calls/frame\n",
      d->class_count(), exhaustive_acc, acc2, double(calls2) / test.poses.size(), acc_all,
      double(calls_all) / test.poses.size(), acc_lit, double(calls_lit) / test.poses.size());
}

TEST(Recognition, ProvisionalClassesAreCreatedAndMatched) {
  // Training: A A B B. New: A A C C A C: C is unknown -> new-1, then matched again.
  LabelOracle train({0, 0, 1, 1});
  auto d = learn_dictionary(train, {});
  ASSERT_TRUE(d.ok());
  const std::vector<int> train_shape{0, 0, 1, 1}, shape{0, 0, 2, 2, 0, 2};
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    const int other = l.provisional ? shape[l.frame.value()] : train_shape[l.frame.value()];
    return shape[f.value()] == other ? 0.0 : 1.0;
  };
  auto r = recognize_sequence(*d, 6, cmp, {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[0].name(), "0");
  EXPECT_EQ((*r)[1].name(), "0");
  EXPECT_EQ((*r)[1].sim_calls, 1u);  // the previous class matches first
  EXPECT_EQ((*r)[2].name(), "new-1");
  EXPECT_EQ((*r)[3].name(), "new-1");
  EXPECT_EQ((*r)[4].name(), "0");
  EXPECT_EQ((*r)[5].name(), "new-1");
  // From class 0 the provisional class (linked to it) is in ring 1: found after 0 itself, B.
  EXPECT_LE((*r)[5].sim_calls, 3u);
  // Depth 0 without the global fallback never leaves the previous class: every change of shape
  // creates a class.
  RecognitionOptions o0;
  o0.depth = 0;
  o0.global_fallback = false;
  auto r0 = recognize_sequence(*d, 6, cmp, o0);
  ASSERT_TRUE(r0.ok());
  EXPECT_EQ((*r0)[4].name(), "new-2");
}

TEST(Recognition, IsolatedPatternsOfTheResultAreReclassified) {
  // Training {A, A, B, A, A} with d(A, B) = 0.15: B joins A (relaxed threshold 0.2). Recognising
  // the same frames: B matches nothing within tau (a provisional class founded by it), and the
  // post-pass moves it to A as training did; the emptied provisional class disappears.
  const std::vector<int> shape{0, 0, 1, 0, 0};
  const std::vector<std::vector<double>> table{{0, 0.15}, {0.15, 0}};
  LabelOracle oracle(shape, table);
  auto d = learn_dictionary(oracle, {});
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->class_count(), 1u);
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    return oracle.dissimilarity(f, l.frame);
  };
  auto r = recognize_sequence(*d, 5, cmp, {});
  ASSERT_TRUE(r.ok());
  for (const auto& x : *r) EXPECT_EQ(x.name(), "0");
  EXPECT_GE((*r)[2].sim_calls, 2u);  // the cascade's call and the post-pass's
  RecognitionOptions off;
  off.isolated.enabled = false;
  auto r2 = recognize_sequence(*d, 5, cmp, off);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ((*r2)[2].name(), "new-1");
}

TEST(Recognition, ResultPassKeepsTrainingsRuleTwo) {
  // Training A A B A A B B A B B with d(A, B) = 0.15 (< 2 tau): the lone B run (-> A) and the
  // lone A run (-> B) are both candidates, but each target class is itself the class of a
  // candidate, so training moves nothing (spec §4 rule 2). Recognising the same frames must not
  // move them either, or the training sequence would not reproduce its own classes.
  const std::vector<int> shape{0, 0, 1, 0, 0, 1, 1, 0, 1, 1};
  LabelOracle oracle(shape, {{0, 0.15}, {0.15, 0}});
  auto d = learn_dictionary(oracle, {});
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->class_count(), 2u);
  for (std::uint32_t t = 0; t < shape.size(); ++t)
    ASSERT_EQ(d->frame_class[t].value(), std::uint32_t(shape[t])) << t;
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    return oracle.dissimilarity(f, l.frame);
  };
  RecognitionOptions o;
  o.smooth_labels = false;
  auto r = recognize_sequence(*d, std::uint32_t(shape.size()), cmp, o);
  ASSERT_TRUE(r.ok());
  for (std::uint32_t t = 0; t < shape.size(); ++t)
    EXPECT_EQ((*r)[t].name(), std::to_string(shape[t])) << t;
}

TEST(Recognition, ProvisionalClassesTakeTheNearestLabelWithinTheRelaxedThreshold) {
  // Training A A B B labelled "a", "b". New: A A C C D D, with d(C, B) = 0.15, d(C, A) = 0.5:
  // C founds new-1 and carries B's label (0.15 < 2 tau); D is 0.5 from everything: new-2, no
  // label.
  const std::vector<int> train_shape{0, 0, 1, 1}, shape{0, 0, 2, 2, 3, 3};
  const std::vector<std::vector<double>> table{
      {0, 0.5, 0.5, 0.5}, {0.5, 0, 0.15, 0.5}, {0.5, 0.15, 0, 0.5}, {0.5, 0.5, 0.5, 0}};
  LabelOracle train(train_shape, table);
  auto d = learn_dictionary(train, {});
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(annotate_classes(*d, {"a", "a", "b", "b"}).ok());
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    const int other = l.provisional ? shape[l.frame.value()] : train_shape[l.frame.value()];
    const int self = shape[f.value()];
    return self == other ? 0.0 : table[self][other];
  };
  RecognitionOptions o;
  o.smooth_labels = false;  // the transfer alone
  auto r = recognize_sequence(*d, 6, cmp, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[0].label_class, 0u);
  EXPECT_EQ((*r)[2].name(), "new-1");
  EXPECT_EQ((*r)[3].name(), "new-1");
  EXPECT_EQ((*r)[2].label_class, 1u);
  EXPECT_EQ((*r)[3].label_class, 1u);
  EXPECT_DOUBLE_EQ((*r)[3].label_dissimilarity, 0.15);
  EXPECT_EQ((*r)[4].name(), "new-2");
  EXPECT_EQ((*r)[4].label_class, kNoLabelClass);
  EXPECT_EQ((*r)[5].label_class, kNoLabelClass);
  // A tighter relaxed threshold (1.2 tau = 0.12 <= 0.15) or none: no label.
  for (double factor : {1.2, 0.0}) {
    o.label_transfer_factor = factor;
    auto r2 = recognize_sequence(*d, 6, cmp, o);
    ASSERT_TRUE(r2.ok());
    EXPECT_EQ((*r2)[2].name(), "new-1");
    EXPECT_EQ((*r2)[2].label_class, kNoLabelClass) << factor;
  }
  // A factor in (0, 1) is an error.
  o.label_transfer_factor = 0.5;
  EXPECT_FALSE(recognize_sequence(*d, 6, cmp, o).ok());
}

TEST(Recognition, IsolatedLabelsAreSmoothed) {
  // Training A x4 "a", B x4 "b". New: A A A X A A A, where X matches B only (d(X, A) = 0.5, too
  // far for the class pass): X stays in class B, but its label is the flanks' "a".
  const std::vector<int> train_shape{0, 0, 0, 0, 1, 1, 1, 1}, shape{0, 0, 0, 1, 0, 0, 0};
  LabelOracle train(train_shape);
  auto d = learn_dictionary(train, {});
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(annotate_classes(*d, {"a", "a", "a", "a", "b", "b", "b", "b"}).ok());
  LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    const int other = l.provisional ? shape[l.frame.value()] : train_shape[l.frame.value()];
    return shape[f.value()] == other ? 0.0 : 0.5;
  };
  auto r = recognize_sequence(*d, 7, cmp, {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[3].name(), "1");
  EXPECT_EQ((*r)[3].label_class, 0u);
  EXPECT_TRUE((*r)[3].label_smoothed);
  EXPECT_FALSE((*r)[2].label_smoothed);
  RecognitionOptions off;
  off.smooth_labels = false;
  auto r2 = recognize_sequence(*d, 7, cmp, off);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ((*r2)[3].label_class, 1u);
  EXPECT_FALSE((*r2)[3].label_smoothed);
}

TEST(Recognition, BadComparatorAndOptions) {
  LabelOracle train({0, 1});
  auto d = learn_dictionary(train, {});
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(
      recognize_sequence(*d, 2, [](FrameIndex, const ClassLeader&) { return NAN; }, {}).ok());
  RecognitionOptions o;
  o.tau = 2;
  EXPECT_FALSE(recognize_sequence(
                   *d, 2, [](FrameIndex, const ClassLeader&) { return 0.0; }, o)
                   .ok());
  // An empty new sequence is an empty result.
  auto e = recognize_sequence(*d, 0, [](FrameIndex, const ClassLeader&) { return 0.0; }, {});
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e->empty());
}

}  // namespace
}  // namespace t3dv
