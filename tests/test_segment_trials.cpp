// The encoder's segment trials (refinement and the tail guard), with a stand-in fit whose PSNRs
// are chosen, so each decision rule is tested on its own.
#include <gtest/gtest.h>

#include <map>

#include "segment_trials.h"

namespace t3dv::encoder_detail {
namespace {

struct Scene {
  Dictionary dict;
  std::vector<std::uint32_t> key_of;
  std::vector<FrameResult> frames;
  std::uint32_t keyframes = 0;
  Assignment assignment() { return Assignment{dict, key_of, frames}; }
};

// One class and keyframe per entry of `classes`; frames score `psnr` (per frame).
Scene make(const std::vector<std::uint32_t>& classes, const std::vector<double>& psnr) {
  Scene s;
  for (std::size_t f = 0; f < classes.size(); ++f) {
    s.dict.frame_class.push_back(ClusterIndex(classes[f]));
    s.key_of.push_back(classes[f]);
    s.keyframes = std::max(s.keyframes, classes[f] + 1);
    FrameResult r;
    r.psnr_db = r.psnr_without_residual_db = psnr[f];
    s.frames.push_back(r);
  }
  return s;
}

// A fit where frames served by keyframe k score score[k] (default: 40 dB, a bad keyframe);
// the calls are counted.
FitSegments fake_fit(const std::map<std::uint32_t, double>* score, int* calls) {
  return [score, calls](const std::vector<Segment>& segs, std::vector<FrameResult>& out, Coding) {
    ++*calls;
    for (const Segment& s : segs)
      for (std::uint32_t f = s.first; f <= s.last; ++f) {
        const auto it = score->find(s.key);
        out[f].psnr_db = out[f].psnr_without_residual_db = it == score->end() ? 40.0 : it->second;
      }
    return Status();
  };
}

// New keyframes score `psnr`; their frames are recorded.
NewKeyframe new_keyframes(Scene& s, std::map<std::uint32_t, double>& score, double psnr,
                          std::vector<std::uint32_t>* made) {
  return [&s, &score, psnr, made](FrameIndex f) -> Result<std::uint32_t> {
    made->push_back(f.value());
    score[s.keyframes] = psnr;
    return s.keyframes++;
  };
}

TEST(SegmentTrials, FramesBelowSplitsRunsAtClassAndKeyframeChanges) {
  Scene s = make({0, 0, 0, 1, 1, 0}, {40, 40, 60, 40, 40, 40});
  const auto bad = frames_below(s.assignment(), 50, Measure::kOutput);
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_EQ(bad[0].first, 0u);
  EXPECT_EQ(bad[0].last, 1u);
  EXPECT_EQ(bad[1].first, 3u);
  EXPECT_EQ(bad[1].last, 4u);
  EXPECT_EQ(bad[2].first, 5u);
  EXPECT_EQ(frames_in(bad), 5u);
}

TEST(SegmentTrials, MeasureChoosesFitOrOutput) {
  Scene s = make({0, 0}, {60, 60});
  s.frames[1].psnr_without_residual_db = 45;  // the residual rescues it
  EXPECT_EQ(frames_in(frames_below(s.assignment(), 50, Measure::kFit)), 1u);
  EXPECT_EQ(frames_in(frames_below(s.assignment(), 50, Measure::kOutput)), 0u);
  s.frames[0].psnr_db = 1e9;  // exact frames are capped
  EXPECT_DOUBLE_EQ(frame_psnr(s.frames[0], Measure::kOutput), 100.0);
}

TEST(SegmentTrials, ATrialIsAdoptedOnlyWhenItGainsHalfADecibel) {
  Scene s = make({0, 0, 1, 1}, {50, 50, 50, 50});
  std::map<std::uint32_t, double> score = {{5, 50.4}, {6, 50.6}};
  int calls = 0;
  Assignment a = s.assignment();
  auto adopted =
      try_segments(a, {{0, 1, 5}, {2, 3, 6}}, fake_fit(&score, &calls), Measure::kOutput);
  ASSERT_TRUE(adopted.ok());
  EXPECT_EQ(*adopted, 1u);
  EXPECT_EQ(calls, 1);  // one fit call for all trials
  EXPECT_EQ(s.key_of, (std::vector<std::uint32_t>{0, 0, 6, 6}));
  EXPECT_DOUBLE_EQ(s.frames[2].psnr_db, 50.6);
  EXPECT_DOUBLE_EQ(s.frames[0].psnr_db, 50.0);
}

TEST(SegmentTrials, TrialsJudgedByTheFitFinishOnlyTheAdoptedRuns) {
  // A fit-judged trial is coded without its residual layer; the runs adopted are then finished
  // (with the keyframe they adopted), the others never are.
  Scene s = make({0, 0, 1, 1, 2}, {50, 50, 50, 50, 50});
  std::vector<std::pair<Coding, std::vector<Segment>>> seen;
  FitSegments fit = [&](const std::vector<Segment>& segs, std::vector<FrameResult>& out,
                        Coding coding) {
    seen.push_back({coding, segs});
    for (const Segment& g : segs)
      for (std::uint32_t f = g.first; f <= g.last; ++f) {
        if (coding == Coding::kFinish) {
          out[f].residual = {int(g.key)};  // what finishing adds
          continue;
        }
        out[f].psnr_db = out[f].psnr_without_residual_db = g.key == 6 ? 55.0 : 50.2;
      }
    return Status();
  };
  Assignment a = s.assignment();
  auto adopted = try_segments(a, {{0, 1, 5}, {2, 3, 6}, {4, 4, 7}}, fit, Measure::kFit);
  ASSERT_TRUE(adopted.ok());
  EXPECT_EQ(*adopted, 1u);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].first, Coding::kFitOnly);
  EXPECT_EQ(seen[0].second.size(), 3u);
  EXPECT_EQ(seen[1].first, Coding::kFinish);
  ASSERT_EQ(seen[1].second.size(), 1u);
  EXPECT_EQ(seen[1].second[0].first, 2u);
  EXPECT_EQ(seen[1].second[0].key, 6u);
  EXPECT_EQ(s.frames[2].residual, (std::vector<std::int32_t>{6}));
  EXPECT_EQ(s.frames[3].residual, (std::vector<std::int32_t>{6}));
  EXPECT_TRUE(s.frames[0].residual.empty());
  // Judged by the output, a trial is coded in full at once and nothing is finished later.
  seen.clear();
  Scene t = make({0, 0, 1, 1}, {50, 50, 50, 50});
  Assignment b = t.assignment();
  ASSERT_TRUE(try_segments(b, {{2, 3, 6}}, fit, Measure::kOutput).ok());
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].first, Coding::kFull);
}

std::vector<std::uint32_t> centres(const std::vector<TailGroup>& groups) {
  std::vector<std::uint32_t> c;
  for (const TailGroup& g : groups) c.push_back(g.centre.value());
  return c;
}

TEST(SegmentTrials, WithoutShapesTheLongestRunsAreLiftedUntilTheExcessIsCovered) {
  const std::vector<Segment> bad = {{0, 0, 0}, {5, 9, 1}, {20, 21, 2}, {30, 33, 3}, {40, 41, 4}};
  // 14 frames bad, 3 allowed: runs of 5 and 4 hold 9, then a run of 2 (the earliest) makes 11.
  const auto groups = cover_tail_runs(bad, 3);
  EXPECT_EQ(centres(groups), (std::vector<std::uint32_t>{7, 20, 31}));  // in frame order
  for (const TailGroup& g : groups) {
    ASSERT_EQ(g.runs.size(), 1u);
    EXPECT_EQ((g.runs[0].first + g.runs[0].last) / 2, g.centre.value());
  }
  EXPECT_TRUE(cover_tail_runs(bad, 14).empty());
  EXPECT_EQ(cover_tail_runs(bad, 0).size(), bad.size());
}

TEST(SegmentTrials, OneKeyframeCoversTheRunsOfASimilarShape) {
  // Single bad frames 10, 30, 50, 70 of one shape (a gait's hard pose each cycle) and a
  // two-frame run 90-91 of another: one keyframe for the first four.
  const std::vector<Segment> bad = {
      {10, 10, 0}, {30, 30, 1}, {50, 50, 2}, {70, 70, 3}, {90, 91, 4}};
  ShapeDistance d;
  d.radius = 0.1;
  d.dissimilarity = [](FrameIndex a, FrameIndex b) {
    const bool gait_a = a.value() < 80, gait_b = b.value() < 80;
    return gait_a == gait_b ? 0.05 : 0.5;
  };
  const auto groups = cover_tail_runs(bad, 2, d);
  ASSERT_EQ(groups.size(), 1u);              // 4 frames covered, 6 - 2 allowed
  EXPECT_EQ(groups[0].centre.value(), 10u);  // ties: the earliest
  EXPECT_EQ(groups[0].runs.size(), 4u);
  const auto all = cover_tail_runs(bad, 0, d);
  EXPECT_EQ(centres(all), (std::vector<std::uint32_t>{10, 90}));
  // Beyond the radius nothing is shared.
  d.radius = 0.01;
  EXPECT_EQ(cover_tail_runs(bad, 0, d).size(), 5u);
}

TEST(SegmentTrials, TheTailGuardLiftsTheLongRunAndLeavesTheAllowedShare) {
  // 100 frames at 60 dB of class 0, with a 6-frame run of class 1 at 45 dB and two single
  // frames of class 2 and 3 at 45 dB: 8 frames more than 4.5 dB under the mean, 4 allowed.
  std::vector<std::uint32_t> classes(100, 0);
  std::vector<double> psnr(100, 60.0);
  for (int f = 40; f < 46; ++f) classes[f] = 1, psnr[f] = 45;
  classes[70] = 2, psnr[70] = 45;
  classes[80] = 3, psnr[80] = 45;
  Scene s = make(classes, psnr);
  std::map<std::uint32_t, double> score;  // neighbours' keyframes score 40 dB: no help
  std::vector<std::uint32_t> made;
  int calls = 0;
  Assignment a = s.assignment();
  TailOptions o;
  auto rounds = lift_tail(a, o, new_keyframes(s, score, 58.0, &made), fake_fit(&score, &calls), {});
  ASSERT_TRUE(rounds.ok());
  // Only the run got a keyframe (its middle frame), which lifted it; the single frames stay.
  EXPECT_EQ(made, (std::vector<std::uint32_t>{42}));
  for (int f = 40; f < 46; ++f) EXPECT_DOUBLE_EQ(s.frames[f].psnr_db, 58.0) << f;
  EXPECT_DOUBLE_EQ(s.frames[70].psnr_db, 45.0);
  EXPECT_EQ(s.key_of[42], 4u);
  EXPECT_EQ(s.key_of[39], 0u);
  EXPECT_EQ(*rounds, 1);  // the second round finds 2 frames in the tail, within the share
}

TEST(SegmentTrials, TheTailGuardPrefersANeighboursKeyframe) {
  std::vector<std::uint32_t> classes(100, 0);
  std::vector<double> psnr(100, 60.0);
  for (int f = 40; f < 50; ++f) classes[f] = 1, psnr[f] = 45;
  Scene s = make(classes, psnr);
  std::map<std::uint32_t, double> score = {{0, 57.0}};  // keyframe 0 serves class 1 well
  std::vector<std::uint32_t> made;
  int calls = 0;
  Assignment a = s.assignment();
  auto rounds = lift_tail(a, TailOptions{}, new_keyframes(s, score, 58.0, &made),
                          fake_fit(&score, &calls), {});
  ASSERT_TRUE(rounds.ok());
  EXPECT_TRUE(made.empty());
  for (int f = 40; f < 50; ++f) EXPECT_EQ(s.key_of[f], 0u) << f;
  EXPECT_EQ(s.dict.frame_class[45], ClusterIndex(1));  // classes stay as they are
}

TEST(SegmentTrials, TheTailGuardTriesOneNewKeyframeOnRunsOfTheSameShape) {
  std::vector<std::uint32_t> classes(100, 0);
  std::vector<double> psnr(100, 60.0);
  for (int f : {10, 30, 50, 70, 90}) classes[f] = 1, psnr[f] = 45;
  Scene s = make(classes, psnr);
  std::map<std::uint32_t, double> score;
  std::vector<std::uint32_t> made;
  int calls = 0;
  Assignment a = s.assignment();
  ShapeDistance d{[](FrameIndex, FrameIndex) { return 0.0; }, 0.1};
  auto rounds = lift_tail(a, TailOptions{}, new_keyframes(s, score, 58.0, &made),
                          fake_fit(&score, &calls), d);
  ASSERT_TRUE(rounds.ok());
  EXPECT_EQ(made, (std::vector<std::uint32_t>{10}));
  for (int f : {10, 30, 50, 70, 90}) {
    EXPECT_EQ(s.key_of[f], 2u) << f;
    EXPECT_DOUBLE_EQ(s.frames[f].psnr_db, 58.0);
  }
}

TEST(SegmentTrials, TheTailGuardStopsWhenNothingHelps) {
  std::vector<std::uint32_t> classes(50, 0);
  std::vector<double> psnr(50, 60.0);
  for (int f = 10; f < 30; ++f) classes[f] = 1, psnr[f] = 40;
  Scene s = make(classes, psnr);
  std::map<std::uint32_t, double> score;
  std::vector<std::uint32_t> made;
  int calls = 0;
  Assignment a = s.assignment();
  TailOptions o;
  o.rounds = 5;
  // New keyframes are no better (a pose no keyframe can serve): one trial, then stop.
  auto rounds = lift_tail(a, o, new_keyframes(s, score, 40.0, &made), fake_fit(&score, &calls), {});
  ASSERT_TRUE(rounds.ok());
  EXPECT_EQ(made.size(), 1u);
  EXPECT_EQ(*rounds, 0);
  for (int f = 10; f < 30; ++f) EXPECT_EQ(s.key_of[f], 1u);
}

TEST(SegmentTrials, FitErrorsPropagate) {
  Scene s = make({0, 0, 1, 1}, {60, 60, 30, 30});
  Assignment a = s.assignment();
  FitSegments failing = [](const std::vector<Segment>&, std::vector<FrameResult>&, Coding) {
    return Status(io_error("frame_00002.obj: unreadable"));
  };
  std::map<std::uint32_t, double> score;
  std::vector<std::uint32_t> made;
  TailOptions o;
  o.share = 0;
  auto r = lift_tail(a, o, new_keyframes(s, score, 60, &made), failing, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame_00002.obj"), std::string::npos);
}

}  // namespace
}  // namespace t3dv::encoder_detail
