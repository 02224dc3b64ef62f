// The encoder's rate-distortion keyframe merge, with a stand-in fit whose PSNRs are chosen, so
// each decision rule is tested on its own.
#include <gtest/gtest.h>

#include <map>

#include "keyframe_merge.h"

namespace t3dv::encoder_detail {
namespace {

struct Scene {
  Dictionary dict;
  std::vector<EncodedKeyframe> keyframes;
  std::vector<std::uint32_t> key_of;
  std::vector<FrameResult> frames;
};

// Frames of classes `classes` (one keyframe per class, 60 kB each), every frame at 60 dB.
Scene make(const std::vector<std::uint32_t>& classes) {
  Scene s;
  std::uint32_t nk = 0;
  for (std::uint32_t c : classes) {
    s.dict.frame_class.push_back(ClusterIndex(c));
    s.key_of.push_back(c);
    nk = std::max(nk, c + 1);
    FrameResult r;
    r.psnr_db = r.psnr_without_residual_db = 60.0;
    s.frames.push_back(r);
  }
  s.keyframes.resize(nk);
  for (auto& k : s.keyframes) k.kfrm.assign(50000, 0), k.skin_payload.assign(10000, 0);
  return s;
}

// A fit where frames served by keyframe k score psnr[k] (default 60 dB) and the calls are
// counted.
FitSegments fake_fit(std::map<std::uint32_t, double> psnr, int* calls) {
  return [psnr, calls](const std::vector<Segment>& segs, std::vector<FrameResult>& out, Coding) {
    ++*calls;
    for (const Segment& s : segs)
      for (std::uint32_t f = s.first; f <= s.last; ++f) {
        const auto it = psnr.find(s.key);
        out[f].psnr_db = out[f].psnr_without_residual_db = it == psnr.end() ? 60.0 : it->second;
      }
    return Status();
  };
}

MergeOptions lambda(double bytes_per_db) {
  MergeOptions o;
  o.bytes_per_db_frame = bytes_per_db;
  o.min_psnr_db = 50;
  o.rounds = 2;
  return o;
}

TEST(KeyframeMerge, ACheapLossFreesTheShortClassKeyframe) {
  // Class 1 lives for 2 frames between two runs of class 0.
  Scene s = make({0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0});
  int calls = 0;
  // Serving class 1 with keyframe 0 loses 1 dB on its 2 frames: 2 dB·frames × 2000 B < 60 kB.
  // Class 0's 11 frames served by keyframe 1 would lose 20 dB each.
  auto fit = fake_fit({{0, 59.0}, {1, 40.0}}, &calls);
  auto merged = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, lambda(2000));
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged, 1u);
  for (std::uint32_t f = 0; f < s.key_of.size(); ++f) EXPECT_EQ(s.key_of[f], 0u) << f;
  EXPECT_DOUBLE_EQ(s.frames[6].psnr_db, 59.0);
  EXPECT_DOUBLE_EQ(s.frames[0].psnr_db, 60.0);  // untouched
  // The classes stay as they are.
  EXPECT_EQ(s.dict.frame_class[6], ClusterIndex(1));
}

TEST(KeyframeMerge, AnExpensiveLossKeepsTheKeyframe) {
  Scene s = make({0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  int calls = 0;
  // 2 frames × 20 dB × 2000 B = 80 kB > 60 kB saved.
  auto fit = fake_fit({{0, 40.0}, {1, 40.0}}, &calls);
  const auto before = s.key_of;
  MergeOptions o = lambda(2000);
  o.min_psnr_db = 30;  // the bound is not what decides here
  auto merged = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, o);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged, 0u);
  EXPECT_EQ(s.key_of, before);
  EXPECT_EQ(calls, 1);  // rejected trials are not fitted again in the second round
  // A smaller λ (bytes matter more) takes the same trade.
  o.bytes_per_db_frame = 1000;
  auto cheap = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, o);
  ASSERT_TRUE(cheap.ok());
  EXPECT_EQ(*cheap, 1u);
}

TEST(KeyframeMerge, NoFrameFallsBelowTheBound) {
  Scene s = make({0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  int calls = 0;
  // A tiny mean loss, but below the 50 dB bound: refused whatever the bytes.
  auto fit = fake_fit({{0, 49.9}, {1, 40.0}}, &calls);
  auto merged = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, lambda(1));
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged, 0u);
  EXPECT_EQ(s.key_of[4], 1u);
}

TEST(KeyframeMerge, AFrameAlreadyBelowTheBoundLosesNothing) {
  Scene s = make({0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  s.frames[5].psnr_db = 45.0;  // already under the 50 dB bound with its own keyframe
  int calls = 0;
  auto fit = fake_fit({{0, 44.9}, {1, 40.0}}, &calls);
  MergeOptions o = lambda(1);
  auto merged = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, o);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged, 0u);
  // At 45 dB or better it may go (the other frame stays above the bound).
  Scene t = make({0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  t.frames[4].psnr_db = t.frames[5].psnr_db = 45.0;
  auto fit2 = fake_fit({{0, 45.0}, {1, 40.0}}, &calls);
  auto merged2 = merge_keyframes(t.dict, t.keyframes, t.key_of, t.frames, fit2, o);
  ASSERT_TRUE(merged2.ok());
  EXPECT_EQ(*merged2, 1u);
}

TEST(KeyframeMerge, TwoKeyframesNeverSwapTheirFrames) {
  // Two classes of equal size that each fit perfectly with the other's keyframe: one merge
  // only (the other keyframe must stay to serve the frames).
  Scene s = make({0, 0, 0, 1, 1, 1});
  int calls = 0;
  auto fit = fake_fit({}, &calls);
  auto merged = merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, lambda(2000));
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(*merged, 1u);
  for (std::uint32_t f = 1; f < s.key_of.size(); ++f) EXPECT_EQ(s.key_of[f], s.key_of[0]);
}

TEST(KeyframeMerge, RejectsABadLambda) {
  Scene s = make({0, 1});
  int calls = 0;
  auto fit = fake_fit({}, &calls);
  EXPECT_FALSE(merge_keyframes(s.dict, s.keyframes, s.key_of, s.frames, fit, lambda(0)).ok());
}

}  // namespace
}  // namespace t3dv::encoder_detail
