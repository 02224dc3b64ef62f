// write_synth_capture and `t3dv synth`: files, byte-identical output for any thread count,
// labels.json, per-frame atlases, the tool's options and exit codes.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "t3dv/internal/synth.h"
#include "t3dv/io.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("t3dv_synth_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

std::vector<std::uint8_t> bytes(const fs::path& p) {
  auto b = read_file_bytes(p.string());
  EXPECT_TRUE(b.ok()) << p;
  return b.ok() ? *b : std::vector<std::uint8_t>{};
}

SynthOptions small_options() {
  SynthOptions o;
  o.frames = 6;
  o.triangles = 2500;
  o.seed = 7;
  return o;
}

TEST(SynthWrite, ByteIdenticalForAnyThreadCount) {
  const fs::path a = temp_dir("j1"), b = temp_dir("j2");
  std::size_t calls = 0, last_done = 0;
  Status s1;
  tbb::task_arena(1).execute([&] {
    s1 = write_synth_capture(small_options(), a.string(), [&](std::size_t done, std::size_t total) {
      ++calls;
      EXPECT_EQ(total, 6u);
      EXPECT_GT(done, last_done);
      last_done = done;
    });
  });
  ASSERT_TRUE(s1.ok()) << s1.to_string();
  EXPECT_EQ(calls, 6u);
  Status s2;
  SynthWriteSummary summary;
  tbb::task_arena(2).execute(
      [&] { s2 = write_synth_capture(small_options(), b.string(), {}, &summary); });
  ASSERT_TRUE(s2.ok()) << s2.to_string();
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    ++files;
    const fs::path name = e.path().filename();
    EXPECT_TRUE(bytes(e.path()) == bytes(b / name)) << name;
  }
  EXPECT_EQ(files, 6u + 3u);  // frames, capture.mtl, texture.png, labels.json
  EXPECT_EQ(summary.files_written, files);
  ASSERT_EQ(summary.frames.size(), 6u);
  std::uint64_t total = 0;
  for (const auto& e : fs::directory_iterator(b)) total += fs::file_size(e.path());
  EXPECT_EQ(summary.bytes_written, total);
  for (const auto& f : summary.frames) EXPECT_TRUE(f.closed_manifold);

  // The frames read back as textured meshes referencing the shared atlas.
  auto mesh = read_obj((a / "frame_00003.obj").string());
  ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
  EXPECT_TRUE(mesh->has_uvs());
  ASSERT_EQ(mesh->materials.size(), 1u);
  EXPECT_EQ(fs::path(mesh->materials[0].texture).filename(), "texture.png");
  auto atlas = read_image((a / "texture.png").string());
  ASSERT_TRUE(atlas.ok());
  EXPECT_EQ(atlas->width, 1024);
  auto capture = open_capture(a.string());
  ASSERT_TRUE(capture.ok()) << capture.status().to_string();
  EXPECT_EQ(capture->frame_paths.size(), 6u);
  EXPECT_DOUBLE_EQ(capture->fps, 25.0);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(SynthWrite, LabelsJsonFollowsTheDesign) {
  const fs::path d = temp_dir("labels");
  SynthOptions o = small_options();
  o.frames = 60;
  o.seed = 1;
  o.triangles = 1000;
  ASSERT_TRUE(write_synth_capture(o, d.string()).ok());
  auto text = bytes(d / "labels.json");
  const auto j = nlohmann::json::parse(text.begin(), text.end());
  EXPECT_EQ(j["fps"], 25);
  ASSERT_EQ(j["frames"].size(), 60u);
  auto c = SynthCapture::create(o);
  ASSERT_TRUE(c.ok());
  for (std::size_t f = 0; f < 60; ++f) {
    const auto& fr = j["frames"][f];
    EXPECT_EQ(fr["label"], c->label(FrameIndex(std::uint32_t(f))));
    ASSERT_EQ(fr["joints"].size(), c->joint_names().size());
    const auto& pelvis = fr["joints"]["pelvis"];
    ASSERT_EQ(pelvis.size(), 3u);
    EXPECT_GT(pelvis[1].get<double>(), 0.5);
  }
  EXPECT_EQ(j["frames"][55]["label"], "raise_arms");
  EXPECT_EQ(j["actions"][0]["label"], "stand");
  fs::remove_all(d);
}

TEST(SynthWrite, PerFrameAtlas) {
  const fs::path d = temp_dir("atlas");
  SynthOptions o = small_options();
  o.frames = 2;
  o.per_frame_atlas = true;
  ASSERT_TRUE(write_synth_capture(o, d.string()).ok());
  for (const char* f : {"frame_00000.obj", "frame_00000.mtl", "texture_00000.png",
                        "frame_00001.obj", "frame_00001.mtl", "texture_00001.png", "labels.json"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  EXPECT_FALSE(fs::exists(d / "texture.png"));
  EXPECT_FALSE(bytes(d / "texture_00000.png") == bytes(d / "texture_00001.png"));
  auto mesh = read_obj((d / "frame_00001.obj").string());
  ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
  EXPECT_EQ(fs::path(mesh->materials[0].texture).filename(), "texture_00001.png");
  fs::remove_all(d);
}

int run(const std::string& args) {
  const int rc =
      std::system((std::string(T3DV_TOOL) + " synth " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(SynthCli, OptionsAndExitCodes) {
  const fs::path d = temp_dir("cli");
  EXPECT_EQ(run("-o " + d.string() + " --frames 0"), 2);
  EXPECT_EQ(run("-o " + d.string() + " --frames 1000001"), 2);
  EXPECT_EQ(run("-o " + d.string() + " --triangles 499"), 2);
  EXPECT_EQ(run("-o " + d.string() + " --triangles 2000001"), 2);
  EXPECT_EQ(run("--frames 3"), 2);  // -o is required
  EXPECT_FALSE(fs::exists(d));
  EXPECT_EQ(run("-o " + d.string() + " --frames 2 --script /nonexistent.txt"), 1);
  EXPECT_EQ(run("-o " + d.string() + " --frames 3 --triangles 1500 --seed 5 -j 2 --json"), 0);
  EXPECT_TRUE(fs::exists(d / "frame_00002.obj"));
  EXPECT_TRUE(fs::exists(d / "labels.json"));
  const std::string cmd = std::string(T3DV_TOOL) + " synth -o " + d.string() +
                          " --frames 2 --triangles 1500 --json --quiet";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  EXPECT_EQ(::pclose(p), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["frame_count"], 2);
  EXPECT_EQ(j["closed_manifold_frames"], 2);
  EXPECT_GT(j["bytes_written"].get<double>(), 0);
  fs::remove_all(d);
}

}  // namespace
}  // namespace t3dv
