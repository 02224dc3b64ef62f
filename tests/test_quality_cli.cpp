// `t3dv metric` end to end: files and frame directories, JSON keys and nulls, exit codes.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "shapes.h"
#include "t3dv/io.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int exit_code = -1;
  std::string out;
};

ToolRun run_tool(const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(T3DV_TOOL) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Mesh plane_x(float x, float half) {
  Mesh m;
  m.positions = {{x, -half, -half}, {x, half, -half}, {x, half, half}, {x, -half, half}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

/// Two squares normal to x at voxel centres of the reference's grid (see test_quality.cpp).
Mesh planes(float shift) {
  Mesh m = plane_x(-0.0525f + shift, 0.3025f);
  test::append_mesh(m, plane_x(0.0525f + shift, 0.3025f));
  return m;
}

class QualityCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("t3dv_metric_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const Mesh& m, const std::string& name) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    EXPECT_TRUE(write_mesh(m, p.string()).ok());
    return p.string();
  }
  fs::path dir_;
};

TEST_F(QualityCli, TwoMeshesAsJson) {
  const std::string ref = write(planes(0), "ref.obj");
  const std::string test = write(planes(0.005f), "test.ply");
  const ToolRun r = run_tool("metric " + ref + " " + test + " --json");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["frames"].size(), 1u);
  const auto& f = j["frames"][0];
  EXPECT_EQ(f["mse"].get<double>(), 1.0);
  EXPECT_NEAR(f["psnr_db"].get<double>(), 52.0412, 1e-4);
  EXPECT_DOUBLE_EQ(f["rms_mm"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(f["hausdorff_mm"].get<double>(), 5.0);
  EXPECT_FALSE(f["identical"].get<bool>());
  EXPECT_NEAR(j["mean_psnr_db"].get<double>(), 52.0412, 1e-4);
  EXPECT_NEAR(j["min_psnr_db"].get<double>(), 52.0412, 1e-4);
  EXPECT_NEAR(j["psnr_of_mean_mse_db"].get<double>(), 52.0412, 1e-4);
  EXPECT_EQ(j["identical_frames"].get<int>(), 0);
}

TEST_F(QualityCli, FrameDirectoriesWithAnIdenticalFrame) {
  write(planes(0), "ref/frame_00000.obj");
  write(planes(0), "ref/frame_00001.obj");
  write(planes(0), "ref/frame_00002.obj");
  write(planes(0), "test/frame_0.obj");  // padding differs: frames match by order
  write(planes(0.005f), "test/frame_1.obj");
  write(planes(0.005f), "test/frame_2.obj");
  const ToolRun r = run_tool("metric " + (dir_ / "ref").string() + " " + (dir_ / "test").string() +
                             " --json -j 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_TRUE(j["frames"][0]["psnr_db"].is_null());
  EXPECT_TRUE(j["frames"][0]["identical"].get<bool>());
  EXPECT_EQ(j["frames"][0]["mse"].get<double>(), 0.0);
  EXPECT_EQ(j["frames"][1]["mse"].get<double>(), 1.0);
  EXPECT_EQ(j["identical_frames"].get<int>(), 1);
  // The mean is over the two finite frames; the PSNR of the mean MSE (2/3) is higher.
  EXPECT_NEAR(j["mean_psnr_db"].get<double>(), 52.0412, 1e-4);
  EXPECT_NEAR(j["psnr_of_mean_mse_db"].get<double>(), 52.0412 + 10 * std::log10(1.5), 1e-4);

  // All frames identical: the top-level PSNRs are null too.
  const ToolRun same =
      run_tool("metric " + (dir_ / "ref").string() + " " + (dir_ / "ref").string() + " --json");
  ASSERT_EQ(same.exit_code, 0);
  const auto k = nlohmann::json::parse(same.out);
  EXPECT_TRUE(k["mean_psnr_db"].is_null());
  EXPECT_TRUE(k["min_psnr_db"].is_null());
  EXPECT_EQ(k["identical_frames"].get<int>(), 3);

  // Text output: one row per frame and the summary lines.
  const ToolRun text =
      run_tool("metric " + (dir_ / "ref").string() + " " + (dir_ / "test").string());
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("identical"), std::string::npos);
  EXPECT_NE(text.out.find("mean_psnr_db"), std::string::npos);
  EXPECT_NE(text.out.find("min_psnr_db"), std::string::npos);
}

TEST_F(QualityCli, ErrorsAndUsage) {
  write(planes(0), "ref/frame_00000.obj");
  write(planes(0), "ref/frame_00001.obj");
  const std::string one = write(planes(0), "one/frame_00000.obj");
  EXPECT_EQ(run_tool("metric " + (dir_ / "ref").string() + " " + (dir_ / "one").string()).exit_code,
            1);  // frame counts differ
  EXPECT_EQ(run_tool("metric " + one + " " + (dir_ / "missing.obj").string()).exit_code, 1);
  EXPECT_EQ(run_tool("metric " + one).exit_code, 2);
  EXPECT_EQ(run_tool("metric --help").exit_code, 0);
}

}  // namespace
}  // namespace t3dv
