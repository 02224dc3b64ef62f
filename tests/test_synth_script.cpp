// Custom motion scripts: format, errors naming file and line, looping.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

#include "scratch_dir.h"
#include "t3dv/internal/synth.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

std::string write_script(const std::string& name, const std::string& text) {
  static const fs::path dir = test::scratch_dir("t3dv_synth_script");
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

Result<SynthCapture> with_script(const std::string& path, std::uint32_t frames = 100,
                                 std::uint64_t seed = 1) {
  SynthOptions o;
  o.script_path = path;
  o.frames = frames;
  o.seed = seed;
  o.triangles = 3000;
  return SynthCapture::create(o);
}

TEST(SynthScript, ParsesActionsDurationsAndKeys) {
  const std::string p = write_script("ok.txt",
                                     "# a custom script\n"
                                     "\n"
                                     "walk 1.0 speed=1.5   # trailing comment\n"
                                     "  squat 0.5 amplitude=0.5 blend=0.2\n"
                                     "hands_on_hips 1\n");
  auto c = with_script(p, 63);
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  const auto& s = c->segments();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].action, "walk");
  EXPECT_EQ(s[0].first, 0u);
  EXPECT_EQ(s[0].last, 24u);
  EXPECT_EQ(s[1].action, "squat");
  EXPECT_EQ(s[1].first, 25u);
  EXPECT_EQ(s[1].last, 37u);  // 0.5 s = frames 25 ... 37 (rounded at 1.5 s)
  EXPECT_EQ(s[2].action, "hands_on_hips");
  EXPECT_TRUE(s[2].hold);
  EXPECT_EQ(s[2].last, 62u);
  EXPECT_EQ(c->label(FrameIndex(30)), "squat");
  auto fr = c->frame(FrameIndex(40));
  ASSERT_TRUE(fr.ok());
  EXPECT_EQ(fr->label, "hands_on_hips");
}

TEST(SynthScript, LoopsWhenShorterThanTheCapture) {
  const std::string p = write_script("loop.txt", "stand 1\nwave 1\n");
  auto c = with_script(p, 130);
  ASSERT_TRUE(c.ok());
  const auto& s = c->segments();
  ASSERT_EQ(s.size(), 6u);
  EXPECT_EQ(s[2].action, "stand");
  EXPECT_EQ(s[2].first, 50u);
  EXPECT_EQ(s[5].action, "wave");
  EXPECT_EQ(s[5].last, 129u);  // the last repetition is cut at the capture's end
}

TEST(SynthScript, ErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    int line;
    const char* says;
  };
  const Case cases[] = {
      {"stand 1\nmoonwalk 2\n", 2, "unknown action 'moonwalk'"},
      {"stand\n", 1, "missing duration"},
      {"# c\nstand -1\n", 2, "duration"},
      {"stand 1e9\n", 1, "duration"},
      {"stand two\n", 1, "duration"},
      {"walk 1 speed=fast\n", 1, "key=number"},
      {"walk 1 speed=100\n", 1, "speed"},
      {"walk 1 colour=3\n", 1, "unknown key 'colour'"},
  };
  for (const Case& c : cases) {
    const std::string p = write_script("bad.txt", c.text);
    auto r = with_script(p);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.status().code(), StatusCode::kParseError) << c.text;
    const std::string msg = r.status().message();
    EXPECT_NE(msg.find(p + ":" + std::to_string(c.line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.says), std::string::npos) << msg;
  }
  // Unknown actions list the known ones.
  auto r = with_script(write_script("bad2.txt", "cartwheel 1\n"));
  ASSERT_FALSE(r.ok());
  for (const std::string& a : synth_action_names()) {
    EXPECT_NE(r.status().message().find(a), std::string::npos) << a;
  }
  EXPECT_EQ(with_script(write_script("empty.txt", "# nothing\n\n")).status().code(),
            StatusCode::kParseError);
  EXPECT_EQ(with_script("/nonexistent/script.txt").status().code(), StatusCode::kNotFound);
}

TEST(SynthScript, BuiltInScriptParsesAndHasEnoughActions) {
  const std::string p = write_script("builtin.txt", synth_default_script());
  auto c = with_script(p, 750);
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  SynthOptions o;
  o.triangles = 3000;
  auto d = SynthCapture::create(o);
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(c->segments().size(), d->segments().size());
  for (std::size_t i = 0; i < c->segments().size(); ++i) {
    EXPECT_EQ(c->segments()[i].action, d->segments()[i].action);
    EXPECT_EQ(c->segments()[i].last, d->segments()[i].last);
  }
  EXPECT_GE(synth_action_names().size(), 10u);
}

}  // namespace
}  // namespace t3dv
