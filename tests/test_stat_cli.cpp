// `t3dv stat` end to end: runs the built tool on a tiny capture and checks its JSON and its
// failure on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "test_io_util.h"

namespace t3dv::test {
namespace {

struct ToolRun {
  int exit_code = -1;
  std::string out;  ///< stdout and stderr together
};

ToolRun run_tool(const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(T3DV_TOOL) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

ToolRun run_tool_stdout(const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(T3DV_TOOL) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// frame_1.obj: a textured box; frame_02.ply: a torus; frame_003.obj: box + torus (the
/// numbering is consecutive with mixed padding).
void make_capture(const TempDir& dir) {
  write_tiny_png(dir.file("skin.png"), 8, 5);
  Mesh box = make_box(Vec3f(-1, 0, -0.5f), Vec3f(1, 2, 0.5f));
  box.materials = {Material{"skin", "skin.png", Vec3f(1, 1, 1)}};
  box.submeshes = {Submesh{0, 12, MaterialIndex(0)}};
  ASSERT_TRUE(write_obj(box, dir.file("frame_1.obj")).ok());
  const Mesh torus = make_torus(16, 8, 1.0f, 0.25f);
  ASSERT_TRUE(write_ply(torus, dir.file("frame_02.ply"), PlyEncoding::kBinaryBigEndian).ok());
  Mesh both = make_box(Vec3f(3, 3, 3), Vec3f(4, 4, 4));
  append_mesh(both, torus);
  ASSERT_TRUE(write_obj(both, dir.file("frame_003.obj")).ok());
  write_text(dir.file("labels.json"), R"({"fps": 10})");
}

TEST(StatCli, JsonOnTinyCapture) {
  TempDir dir;
  make_capture(dir);
  const ToolRun r = run_tool_stdout("stat " + dir.path().string() + " --json -q");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  const auto& f = j["frames"];
  ASSERT_EQ(f.size(), 3u);
  EXPECT_NE(f[0]["path"].get<std::string>().find("frame_1.obj"), std::string::npos);
  EXPECT_NE(f[1]["path"].get<std::string>().find("frame_02.ply"), std::string::npos);
  EXPECT_NE(f[2]["path"].get<std::string>().find("frame_003.obj"), std::string::npos);
  EXPECT_EQ(f[0]["vertices"], 8);
  EXPECT_EQ(f[0]["triangles"], 12);
  EXPECT_EQ(f[0]["components"], 1);
  EXPECT_EQ(f[0]["genus"], 0);
  EXPECT_EQ(f[0]["closed"], true);
  EXPECT_EQ(f[0]["manifold"], true);
  EXPECT_EQ(f[0]["bbox_min"], nlohmann::json({-1.0, 0.0, -0.5}));
  EXPECT_EQ(f[0]["bbox_max"], nlohmann::json({1.0, 2.0, 0.5}));
  ASSERT_EQ(f[0]["textures"].size(), 1u);
  EXPECT_EQ(f[0]["textures"][0]["path"], "skin.png");
  EXPECT_EQ(f[0]["textures"][0]["width"], 8);
  EXPECT_EQ(f[0]["textures"][0]["height"], 5);
  EXPECT_EQ(f[1]["triangles"], 256);
  EXPECT_EQ(f[1]["genus"], 1);
  EXPECT_EQ(f[1]["textures"].size(), 0u);
  EXPECT_EQ(f[2]["components"], 2);
  EXPECT_EQ(f[2]["genus"], 1);
  EXPECT_EQ(f[2]["vertices"], 8 + 128);
  const auto& s = j["summary"];
  EXPECT_EQ(s["frames"], 3);
  EXPECT_EQ(s["fps"], 10.0);
  EXPECT_EQ(s["genus"]["max"], 1);
  EXPECT_EQ(s["closed_manifold_frames"], 3);

  // Text mode: one line per frame and the summary; -j 1 gives the same JSON.
  const ToolRun text = run_tool_stdout("stat " + dir.path().string() + " -q");
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("frame_02.ply: 128 vertices, 256 triangles, 1 component, genus 1"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("summary: 3 frames at 10 fps"), std::string::npos) << text.out;
  EXPECT_EQ(run_tool_stdout("stat " + dir.path().string() + " --json -q -j 1").out, r.out);
  // A single mesh file.
  const ToolRun one = run_tool_stdout("stat " + dir.file("frame_02.ply") + " --json -q");
  ASSERT_EQ(one.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(one.out)["frames"].size(), 1u);
}

TEST(StatCli, BadInputExitsOneWithReaderMessage) {
  TempDir dir;
  make_capture(dir);
  write_text(dir.file("frame_4.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  const ToolRun r = run_tool("stat " + dir.path().string() + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("frame_4.obj:4:"), std::string::npos) << r.out;
  const ToolRun missing = run_tool("stat " + dir.file("nothing") + " -q");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find("nothing"), std::string::npos);
  const ToolRun usage = run_tool("stat -q");
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
}

}  // namespace
}  // namespace t3dv::test
