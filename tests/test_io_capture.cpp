// Capture input: numeric frame order with any zero padding, list files, labels.json fps.
#include <gtest/gtest.h>

#include "test_io_util.h"

namespace t3dv::test {
namespace {

void touch(const std::string& path) {
  write_text(path, "x");
}

std::string name_of(const std::string& p) {
  return std::filesystem::path(p).filename().string();
}

TEST(Capture, DirectorySortsNumericallyWithMixedPadding) {
  TempDir dir;
  for (const char* n :
       {"frame_12.obj", "frame_9.obj", "frame_00011.ply", "frame_0010.OBJ", "frame_8.obj",
        "texture.png", "frame_x.obj", "frame_5.txt", "labels.json.bak"}) {
    touch(dir.file(n));
  }
  auto c = open_capture(dir.path().string());
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  std::vector<std::string> names;
  for (const auto& p : c->frame_paths) names.push_back(name_of(p));
  EXPECT_EQ(names, (std::vector<std::string>{"frame_8.obj", "frame_9.obj", "frame_0010.OBJ",
                                             "frame_00011.ply", "frame_12.obj"}));
  EXPECT_EQ(c->fps, 25.0);
  EXPECT_TRUE(c->labels_path.empty());
}

TEST(Capture, FpsFromArgumentThenLabels) {
  TempDir dir;
  touch(dir.file("frame_0.obj"));
  write_text(dir.file("labels.json"), R"({"fps": 30, "frames": []})");
  auto c = open_capture(dir.path().string());
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  EXPECT_EQ(c->fps, 30.0);
  EXPECT_EQ(name_of(c->labels_path), "labels.json");
  c = open_capture(dir.path().string(), 12.5);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->fps, 12.5);
  EXPECT_EQ(open_capture(dir.path().string(), 0.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(open_capture(dir.path().string(), 5000.0).status().code(),
            StatusCode::kInvalidArgument);
  write_text(dir.file("labels.json"), R"({"fps": "fast"})");
  EXPECT_EQ(open_capture(dir.path().string()).status().code(), StatusCode::kParseError);
  write_text(dir.file("labels.json"), R"({"fps": 30,)");
  EXPECT_EQ(open_capture(dir.path().string()).status().code(), StatusCode::kParseError);
  write_text(dir.file("labels.json"), R"({"fps": -3})");
  EXPECT_EQ(open_capture(dir.path().string()).status().code(), StatusCode::kInvalidArgument);
  write_text(dir.file("labels.json"), R"({"frames": []})");
  EXPECT_EQ(open_capture(dir.path().string())->fps, 25.0);
}

TEST(Capture, DirectoryErrors) {
  TempDir dir;
  auto c = open_capture(dir.path().string());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  touch(dir.file("frame_7.obj"));
  touch(dir.file("frame_007.ply"));
  c = open_capture(dir.path().string());
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("frame 7"), std::string::npos) << c.status().message();
  EXPECT_EQ(open_capture(dir.file("nothing")).status().code(), StatusCode::kNotFound);
}

TEST(Capture, AGapInTheNumberingIsAnErrorNamingTheMissingFrames) {
  TempDir dir;
  for (const char* n : {"frame_000.obj", "frame_001.obj", "frame_003.obj"}) touch(dir.file(n));
  auto c = open_capture(dir.path().string());
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("frame 2 missing between frame_001.obj and frame_003.obj"),
            std::string::npos)
      << c.status().message();
  touch(dir.file("frame_009.obj"));
  std::filesystem::remove(dir.file("frame_003.obj"));
  c = open_capture(dir.path().string());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("frame 2 (and 6 more) missing"), std::string::npos)
      << c.status().message();
  // A capture may start at any number; a list file gives an explicit order with gaps.
  std::filesystem::remove(dir.file("frame_000.obj"));
  std::filesystem::remove(dir.file("frame_009.obj"));
  touch(dir.file("frame_002.obj"));
  EXPECT_TRUE(open_capture(dir.path().string()).ok());
  write_text(dir.file("list.txt"), "frame_001.obj\nframe_009.obj\n");
  touch(dir.file("frame_009.obj"));
  EXPECT_TRUE(open_capture(dir.file("list.txt")).ok());
}

TEST(Capture, LabelsFpsErrorsNameTheFileKeyAndPosition) {
  TempDir dir;
  touch(dir.file("frame_0.obj"));
  write_text(dir.file("labels.json"), R"({"fps": 1e-300})");
  auto c = open_capture(dir.path().string());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("labels.json: \"fps\": fps 1e-300 outside [0.001, 1000]"),
            std::string::npos)
      << c.status().message();
  write_text(dir.file("labels.json"), "{\"fps\": 30,\n \"frames\": [}\n");
  c = open_capture(dir.path().string());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("labels.json:2:13: malformed JSON"), std::string::npos)
      << c.status().message();
  auto l = read_capture_labels(dir.file("labels.json"));
  EXPECT_EQ(l.status().code(), StatusCode::kParseError);
  EXPECT_NE(l.status().message().find("labels.json:2:13:"), std::string::npos)
      << l.status().message();
}

TEST(Capture, ListFileAndSingleMesh) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "sub");
  touch(dir.file("sub/b.obj"));
  touch(dir.file("a.ply"));
  write_text(dir.file("frames.txt"), "# my capture\n\n  sub/b.obj  \n" + dir.file("a.ply") + "\n");
  auto c = open_capture(dir.file("frames.txt"));
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  ASSERT_EQ(c->frame_paths.size(), 2u);
  EXPECT_EQ(c->frame_paths[0], (dir.path() / "sub/b.obj").string());
  EXPECT_EQ(c->frame_paths[1], dir.file("a.ply"));
  EXPECT_EQ(c->source, dir.file("frames.txt"));

  write_text(dir.file("bad.txt"), "sub/b.obj\nreadme.md\n");
  c = open_capture(dir.file("bad.txt"));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kParseError);
  EXPECT_NE(c.status().message().find("bad.txt:2:"), std::string::npos) << c.status().message();
  write_text(dir.file("missing.txt"), "sub/b.obj\n\nsub/zz.obj\n");
  c = open_capture(dir.file("missing.txt"));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kNotFound);
  EXPECT_NE(c.status().message().find("missing.txt:3:"), std::string::npos);
  write_text(dir.file("empty.txt"), "# nothing\n");
  EXPECT_EQ(open_capture(dir.file("empty.txt")).status().code(), StatusCode::kInvalidArgument);

  c = open_capture(dir.file("a.ply"));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->frame_paths, std::vector<std::string>{dir.file("a.ply")});
}

}  // namespace
}  // namespace t3dv::test
