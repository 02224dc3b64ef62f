// The `t3dv analyze` and `t3dv sim` command lines: JSON contract, exit codes, files written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "t3dv/io.h"
#include "test_topology_shapes.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using test::Pose;

struct ToolRun {
  int exit_code;
  std::string out;
};

ToolRun run(const std::string& args) {
  const std::string cmd = std::string(T3DV_TOOL) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

class TopologyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("t3dv_topology_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cap");
    int i = 0;
    for (Pose p : {Pose::kStand, Pose::kArmsUp, Pose::kSquat, Pose::kStand}) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.obj", i);
      ASSERT_TRUE(write_obj(test::figure_mesh(p, 0.06f, Vec3f(0.1f * float(i), 0, 0)),
                            (dir_ / "cap" / name).string())
                      .ok());
      ++i;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string path(const std::string& p) { return (dir_ / p).string(); }
  static fs::path dir_;
};
fs::path TopologyCli::dir_;

TEST_F(TopologyCli, SimJsonIsSymmetricWithTheContractKeys) {
  const std::string a = path("cap/frame_00000.obj"), b = path("cap/frame_00001.obj");
  const ToolRun ab = run("sim " + a + " " + b + " --json");
  const ToolRun ba = run("sim " + b + " " + a + " --json");
  ASSERT_EQ(ab.exit_code, 0);
  ASSERT_EQ(ba.exit_code, 0);
  const auto j = nlohmann::json::parse(ab.out);
  const auto k = nlohmann::json::parse(ba.out);
  ASSERT_TRUE(j.contains("dissimilarity") && j.contains("levels") && j.contains("pairs"));
  EXPECT_EQ(j["dissimilarity"].get<double>(), k["dissimilarity"].get<double>());
  EXPECT_GT(j["dissimilarity"].get<double>(), 0.1);
  EXPECT_EQ(j["levels"].size(), 5u);
  ASSERT_FALSE(j["pairs"].empty());
  for (const auto& p : j["pairs"]) {
    EXPECT_TRUE(p.contains("a") && p.contains("b") && p.contains("similarity"));
  }
  const ToolRun same = run("sim " + a + " " + a + " --json");
  EXPECT_EQ(nlohmann::json::parse(same.out)["dissimilarity"].get<double>(), 0.0);
}

TEST_F(TopologyCli, AnalyzeThenMatrix) {
  ASSERT_EQ(
      run("analyze " + path("cap") + " -o " + path("a.t3da") + " --levels 5 -j 2 -q").exit_code, 0);
  ASSERT_TRUE(fs::exists(path("a.t3da")));
  ASSERT_EQ(run("sim --matrix " + path("a.t3da") + " -o " + path("m.png") + " -q").exit_code, 0);
  auto img = read_image(path("m.png"));
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->width, 4);
  // Frames 0 and 3 are the same pose: their cell is dark (similar), the diagonal black.
  const auto px = [&](int x, int y) {
    return int(img->pixels[std::size_t(y * img->width + x) * img->channels]);
  };
  EXPECT_EQ(px(0, 0), 0);
  EXPECT_LT(px(3, 0), px(1, 0));
  ASSERT_EQ(
      run("sim --matrix " + path("cap") + " -o " + path("m2.png") + " --max-frames 2 -q").exit_code,
      0);
  EXPECT_EQ(read_image(path("m2.png"))->width, 2);
}

TEST_F(TopologyCli, ErrorsAndUsage) {
  EXPECT_EQ(run("sim").exit_code, 2);
  EXPECT_EQ(run("sim --matrix " + path("cap")).exit_code, 2);
  EXPECT_EQ(run("analyze " + path("cap") + " -o " + path("x.t3da") + " --levels 9").exit_code, 2);
  EXPECT_EQ(run("sim " + path("missing.obj") + " " + path("cap/frame_00000.obj")).exit_code, 1);
  std::ofstream(path("bad.t3da")) << "T3DA garbage";
  EXPECT_EQ(run("sim --matrix " + path("bad.t3da") + " -o " + path("b.png")).exit_code, 1);
}

}  // namespace
}  // namespace t3dv
