// The fast scripts of bench/scripts (issue 23) and the statistics that show they are fast:
// no hold over 0.3 s and no exact repeat, for several seeds; the sample is the contrast.
#include <gtest/gtest.h>

#include <thread>

#include "t3dv/internal/synth.h"

namespace t3dv {
namespace {

const char* const kFastScripts[] = {"fast_dance.txt", "run_jump.txt", "fight.txt"};
constexpr std::uint64_t kSeeds[] = {1, 2, 3, 7};

std::string script_path(const std::string& name) {
  return std::string(T3DV_SOURCE_DIR) + "/bench/scripts/" + name;
}

Result<SynthCapture> capture(const std::string& script, std::uint64_t seed, std::uint32_t frames) {
  SynthOptions o;
  o.script_path = script.empty() ? std::string() : script_path(script);
  o.seed = seed;
  o.frames = frames;
  o.triangles = 3000;
  return SynthCapture::create(o);
}

TEST(SynthMotion, StatisticsOfKnownMotion) {
  // Still for 10 frames, then moving 1 m/s, then still again at another place.
  std::vector<std::vector<Vec3f>> joints;
  std::vector<Vec3f> pose(21, Vec3f::Zero());
  pose[13] = Vec3f(0.1f, 0, 0);   // left hip
  pose[17] = Vec3f(-0.1f, 0, 0);  // right hip
  pose[4] = Vec3f(0, 0.7f, 0);    // head
  for (int f = 0; f < 10; ++f) joints.push_back(pose);
  for (int f = 0; f < 40; ++f) {
    for (Vec3f& j : pose) j.x() += 0.04f;  // 1 m/s at 25 fps: the body moves, the pose does not
    joints.push_back(pose);
  }
  for (int f = 0; f < 5; ++f) joints.push_back(pose);
  auto s = motion_stats(joints, 25.0);
  ASSERT_TRUE(s.ok()) << s.status().to_string();
  EXPECT_DOUBLE_EQ(s->longest_hold_seconds, 9 / 25.0);
  EXPECT_EQ(s->longest_hold_first, 1u);
  // The pose is the same in every frame (the body frame removes the translation), and every
  // frame has another more than 1 s away.
  EXPECT_EQ(s->exact_repeat_frames, 55u);
  EXPECT_DOUBLE_EQ(s->recurring_fraction, 1.0);
  EXPECT_FALSE(motion_stats(joints, 0.0).ok());
  joints[3].resize(5);
  EXPECT_EQ(motion_stats(joints, 25.0).status().code(), StatusCode::kInvalidArgument);
}

TEST(SynthMotion, NewActionsAreKnownAndMesh) {
  const auto names = synth_action_names();
  for (const char* a : {"run", "dance", "jump", "crouch", "punch", "spin"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), a), names.end()) << a;
  }
  // One frame of each fast script meshes to a closed surface.
  for (const char* script : kFastScripts) {
    auto c = capture(script, 1, 120);
    ASSERT_TRUE(c.ok()) << c.status().to_string();
    auto fr = c->frame(FrameIndex(97));
    ASSERT_TRUE(fr.ok()) << fr.status().to_string();
    EXPECT_GT(fr->mesh.triangles.size(), 1000u) << script;
    for (const Vec3f& j : fr->joints) {
      EXPECT_GT(j.y(), -0.01f) << script;  // nothing below the floor
      EXPECT_LT(j.y(), 2.6f) << script;
    }
  }
}

TEST(SynthMotion, JointsAreDeterministicAcrossThreads) {
  auto c = capture("fight.txt", 2, 200);
  ASSERT_TRUE(c.ok());
  std::vector<std::vector<Vec3f>> a(200), b(200);
  std::thread t([&] {
    for (std::uint32_t f = 0; f < 200; ++f) a[f] = *c->joints(FrameIndex(f));
  });
  for (std::uint32_t f = 200; f-- > 0;) b[f] = *c->joints(FrameIndex(f));
  t.join();
  for (std::uint32_t f = 0; f < 200; ++f) ASSERT_EQ(a[f], b[f]) << f;
}

TEST(SynthMotion, FastScriptsHaveNoHoldsAndNoExactRepeats) {
  for (const char* script : kFastScripts) {
    for (std::uint64_t seed : kSeeds) {
      auto c = capture(script, seed, 300);  // 12 s at 25 fps, the bench's length
      ASSERT_TRUE(c.ok()) << c.status().to_string();
      auto s = motion_stats(*c);
      ASSERT_TRUE(s.ok());
      SCOPED_TRACE(std::string(script) + " seed " + std::to_string(seed) + ": " +
                   format_motion_stats(*s));
      EXPECT_LE(s->longest_hold_seconds, 0.3);
      EXPECT_EQ(s->exact_repeat_frames, 0u);
      EXPECT_GT(s->mean_joint_speed, 0.4);
      std::printf("%-15s seed %llu: %s\n", script, (unsigned long long)seed,
                  format_motion_stats(*s).c_str());
    }
  }
}

TEST(SynthMotion, TheSampleHoldsAndRepeats) {
  // The contrast the statistics must show: the built-in script holds and repeats poses.
  auto c = capture("", 1, 300);
  ASSERT_TRUE(c.ok());
  auto s = motion_stats(*c);
  ASSERT_TRUE(s.ok());
  std::printf("sample          seed 1: %s\n", format_motion_stats(*s).c_str());
  EXPECT_GT(s->longest_hold_seconds, 1.0);
  EXPECT_GT(s->exact_repeat_frames, 0u);
}

}  // namespace
}  // namespace t3dv
