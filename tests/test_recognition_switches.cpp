// Learned label switches (spec/dictionary.md §10 "Label switches") on hand-built timelines: what
// training learns per transition and per class, and exactly which recognised frames are
// relabelled (and that nothing is when training shows no switch).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "t3dv/dictionary.h"
#include "t3dv/internal/recognition.h"

namespace t3dv {
namespace {

/// A dictionary with the given per-frame classes (leaders: first frames), annotated.
Dictionary make_dictionary(const std::vector<std::uint32_t>& frame_class,
                           const std::vector<std::string>& labels) {
  Dictionary d;
  const std::uint32_t k = *std::max_element(frame_class.begin(), frame_class.end()) + 1;
  d.classes.resize(k);
  std::vector<bool> seen(k, false);
  for (std::uint32_t t = 0; t < frame_class.size(); ++t) {
    d.frame_class.push_back(ClusterIndex(frame_class[t]));
    if (!seen[frame_class[t]]) d.classes[frame_class[t]].leader = FrameIndex(t);
    seen[frame_class[t]] = true;
  }
  EXPECT_TRUE(rebuild_derived(d).ok());
  EXPECT_TRUE(annotate_classes(d, labels).ok());
  return d;
}

/// Appends `n` copies of `v`.
template <class T>
void add(std::vector<T>& out, std::size_t n, const T& v) {
  out.insert(out.end(), n, v);
}

/// The training timeline: three classes (A, B, C) whose runs end with frames the labels
/// already give to the next action, except before the return 1 -> 0.
struct Training {
  std::vector<std::uint32_t> classes;
  std::vector<std::string> labels;
};
Training training() {
  Training tr;
  auto run = [&](std::uint32_t c, std::vector<std::pair<std::string, std::size_t>> parts) {
    for (const auto& [l, n] : parts) {
      add(tr.classes, n, c);
      add(tr.labels, n, l);
    }
  };
  run(0, {{"A", 7}, {"B", 3}});  // 0 -> 1: 3 trailing frames switched
  run(1, {{"B", 10}});           // 1 -> 0: none
  run(0, {{"A", 8}, {"B", 2}});  // 0 -> 1: 2
  run(1, {{"B", 6}, {"C", 4}});  // 1 -> 2: 4
  run(2, {{"C", 10}});
  return tr;
}

TEST(LabelSwitches, LearnedPerTransitionAndPerClass) {
  const Training tr = training();
  const Dictionary d = make_dictionary(tr.classes, tr.labels);
  ASSERT_EQ(d.classes[0].label, "A");
  ASSERT_EQ(d.classes[1].label, "B");
  ASSERT_EQ(d.classes[2].label, "C");
  auto m = learn_label_switches(d, tr.labels);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->switches.size(), 3u);
  const LabelSwitch* s01 = m->find(0, 1);
  ASSERT_NE(s01, nullptr);
  EXPECT_EQ(s01->frames, 2u);  // lower median of {3, 2}
  EXPECT_EQ(s01->occurrences, 2u);
  EXPECT_EQ(s01->switched, 2u);
  const LabelSwitch* s10 = m->find(1, 0);
  ASSERT_NE(s10, nullptr);
  EXPECT_EQ(s10->frames, 0u);
  EXPECT_EQ(s10->switched, 0u);
  const LabelSwitch* s12 = m->find(1, 2);
  ASSERT_NE(s12, nullptr);
  EXPECT_EQ(s12->frames, 4u);
  EXPECT_EQ(m->find(0, 2), nullptr);
  EXPECT_EQ(m->find(2, 0), nullptr);
  // Per class: 0 switches by {3, 2} -> 2; 1 by {0, 4} -> 0 (lower median); 2 is never left.
  EXPECT_EQ(m->class_frames, (std::vector<std::uint32_t>{2, 0, 0}));
}

TEST(LabelSwitches, SwitchesThatCostTrainingLabelsAreDropped) {
  // Runs of class 0 end with a frame labelled X, the label of the transient class 1 that
  // follows; the next stable run is class 2 (C). Applied to training, the switch would give
  // the transient's frames C where the labels say X: it is dropped.
  Training tr;
  for (std::uint32_t rep = 0; rep < 2; ++rep) {
    add(tr.classes, 10, 0u);
    add(tr.labels, 9, std::string("A"));
    add(tr.labels, 1, std::string("X"));
    add(tr.classes, 2, 1u);
    add(tr.labels, 2, std::string("X"));
    add(tr.classes, 10, 2u);
    add(tr.labels, 10, std::string("C"));
  }
  const Dictionary d = make_dictionary(tr.classes, tr.labels);
  ASSERT_EQ(d.classes[1].label, "X");
  auto m = learn_label_switches(d, tr.labels, 2);
  ASSERT_TRUE(m.ok());
  const LabelSwitch* s01 = m->find(0, 1);
  ASSERT_NE(s01, nullptr);
  EXPECT_EQ(s01->switched, 2u);  // training shows the switch ...
  EXPECT_EQ(s01->frames, 0u);    // ... but applying it costs labels
  EXPECT_EQ(m->class_frames[0], 0u);
  // With transients of at most 0 frames (every run stable) the same switch is kept: it then
  // relabels the trailing frame only, which gains.
  auto kept = learn_label_switches(d, tr.labels, 0);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->find(0, 1)->frames, 1u);
  EXPECT_EQ(kept->class_frames[0], 1u);
}

TEST(LabelSwitches, LearningRejectsLabelsOfAnotherLength) {
  const Training tr = training();
  const Dictionary d = make_dictionary(tr.classes, tr.labels);
  std::vector<std::string> short_labels(tr.labels.begin(), tr.labels.end() - 1);
  auto m = learn_label_switches(d, short_labels);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
}

/// Recognises `poses` (per new frame: a training class id, or an id >= class count for a pose
/// the dictionary does not know) with a comparator that is 0 for the same pose, 1 otherwise.
std::vector<RecognizedFrame> recognise(const Dictionary& d, const std::vector<std::uint32_t>& poses,
                                       const RecognitionOptions& o) {
  const LeaderComparator cmp = [&](FrameIndex f, const ClassLeader& l) {
    const std::uint32_t other =
        l.provisional ? poses[l.frame.value()] : d.frame_class[l.frame.value()].value();
    return poses[f.value()] == other ? 0.0 : 1.0;
  };
  auto r = recognize_sequence(d, std::uint32_t(poses.size()), cmp, o);
  EXPECT_TRUE(r.ok()) << r.status().to_string();
  return r.ok() ? *r : std::vector<RecognizedFrame>{};
}

std::string label(const Dictionary& d, const RecognizedFrame& f) {
  return f.label_class == kNoLabelClass ? "-" : d.classes[f.label_class].label;
}

TEST(LabelSwitches, RelabelsExactlyTheLearnedTrailingFrames) {
  const Training tr = training();
  const Dictionary d = make_dictionary(tr.classes, tr.labels);
  auto m = learn_label_switches(d, tr.labels);
  ASSERT_TRUE(m.ok());
  std::vector<std::uint32_t> poses;
  add(poses, 8, 0u);  //  0..7: 0 -> 1 (seen, 2 frames): 6, 7 take B
  add(poses, 6, 1u);  //  8..13: 1 -> 0 (seen, no switch)
  add(poses, 5, 0u);  // 14..18: 0 -> 2 (never seen: class 0's 2 frames): 17, 18 take C
  add(poses, 6, 2u);  // 19..24: 2 -> 0 (never seen, class 2 has no switch)
  add(poses, 6, 0u);  // 25..30: 0 -> 1 (2 frames), but 1 is a transient: 29..32 take C
  add(poses, 2, 1u);  // 31..32: the transient (<= max_run frames)
  add(poses, 6, 2u);  // 33..38: the next stable run; 2 -> unknown pose (provisional): nothing
  add(poses, 4, 9u);  // 39..42: provisional, no label
  add(poses, 5, 0u);  // 43..47
  RecognitionOptions o;
  o.smooth_labels = false;  // isolate the switches (the smoothing is tested elsewhere)
  const auto plain = recognise(d, poses, o);
  o.label_switches = &*m;
  const auto r = recognise(d, poses, o);
  ASSERT_EQ(r.size(), poses.size());
  ASSERT_EQ(plain.size(), poses.size());
  const std::vector<std::uint32_t> switched{6, 7, 17, 18, 29, 30, 31, 32};
  std::string expected;
  for (const auto& [l, n] : std::vector<std::pair<char, int>>{{'A', 6},
                                                              {'B', 2},
                                                              {'B', 6},
                                                              {'A', 3},
                                                              {'C', 2},
                                                              {'C', 6},
                                                              {'A', 4},
                                                              {'C', 4},
                                                              {'C', 6},
                                                              {'-', 4},
                                                              {'A', 5}})
    expected.append(std::size_t(n), l);
  std::string got, got_plain;
  for (std::uint32_t t = 0; t < r.size(); ++t) {
    // Classes never change; only labels do.
    EXPECT_EQ(r[t].provisional, plain[t].provisional) << t;
    EXPECT_EQ(r[t].id, plain[t].id) << t;
    EXPECT_EQ(r[t].sim_calls, plain[t].sim_calls) << t;
    EXPECT_EQ(r[t].label_switched, std::find(switched.begin(), switched.end(), t) != switched.end())
        << t;
    EXPECT_FALSE(plain[t].label_switched);
    got += label(d, r[t]);
    got_plain += label(d, plain[t]);
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got_plain, "AAAAAAAABBBBBBAAAAACCCCCCAAAAAABBCCCCCC----AAAAA");
}

TEST(LabelSwitches, NoRelabellingWhenTrainingShowsNoSwitch) {
  // Labels that change exactly where the classes do.
  Training tr;
  for (std::uint32_t rep = 0; rep < 2; ++rep)
    for (std::uint32_t c = 0; c < 3; ++c) {
      add(tr.classes, 8, c);
      add(tr.labels, 8, std::string(1, char('A' + c)));
    }
  const Dictionary d = make_dictionary(tr.classes, tr.labels);
  auto m = learn_label_switches(d, tr.labels);
  ASSERT_TRUE(m.ok());
  for (const LabelSwitch& s : m->switches) EXPECT_EQ(s.frames, 0u) << s.from << "->" << s.to;
  EXPECT_EQ(m->class_frames, (std::vector<std::uint32_t>{0, 0, 0}));
  std::vector<std::uint32_t> poses;
  for (std::uint32_t c : {0u, 2u, 1u, 0u, 1u, 2u}) add(poses, 5, c);  // incl. unseen transitions
  RecognitionOptions o;
  const auto plain = recognise(d, poses, o);
  o.label_switches = &*m;
  const auto r = recognise(d, poses, o);
  ASSERT_EQ(r.size(), plain.size());
  for (std::uint32_t t = 0; t < r.size(); ++t) {
    EXPECT_FALSE(r[t].label_switched) << t;
    EXPECT_EQ(r[t].label_class, plain[t].label_class) << t;
  }
}

}  // namespace
}  // namespace t3dv
