// t3dv describe on a small .t3da built from procedural shapes: text, the JSON keys of README's
// `t3dv describe`, Graphviz, and bad input (labels with the wrong frame count, missing files,
// bad usage).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <unistd.h>

#include "shapes.h"
#include "t3dv/internal/analysis_file.h"
#include "tool_run.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

using ::t3dv::test::run_tool;
using ::t3dv::test::ToolRun;

// 8 spheres, 8 tori, 8 spheres, 4 tori.
class DescribeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() / ("t3dv_dict_cli_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    auto sphere = analyze_mesh(test::make_sphere(24, 32, 0.5f));
    auto torus = analyze_mesh(test::make_torus(32, 16, 0.5f, 0.15f));
    ASSERT_TRUE(sphere.ok() && torus.ok());
    AnalysisFile file;
    const int counts[4] = {8, 8, 8, 4};
    std::string labels = "{\"fps\": 25, \"frames\": [\n";
    int t = 0;
    for (int block = 0; block < 4; ++block) {
      for (int i = 0; i < counts[block]; ++i, ++t) {
        FrameAnalysis f;
        f.name = "frame_" + std::to_string(t) + ".obj";
        f.graph = block % 2 == 0 ? *sphere : *torus;
        file.frames.push_back(std::move(f));
        labels += std::string(t ? ",\n" : "") + "{\"label\": \"" +
                  (block % 2 == 0 ? "ball" : "ring") + "\"}";
      }
    }
    labels += "]}\n";
    ASSERT_TRUE(write_analysis(file, (*dir_ / "shapes.t3da").string()).ok());
    std::ofstream(*dir_ / "labels.json") << labels;
    // The same labels minus the last frame.
    std::string short_labels = labels.substr(0, labels.rfind(",\n")) + "]}\n";
    std::ofstream(*dir_ / "short_labels.json") << short_labels;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
  }
  static std::string path(const char* name) {
    std::string quoted = "\"";
    quoted += (*dir_ / name).string();
    quoted += '"';
    return quoted;
  }
  static fs::path* dir_;
};
fs::path* DescribeCli::dir_ = nullptr;

TEST_F(DescribeCli, JsonHasTheContractKeys) {
  ToolRun r =
      run_tool("describe " + path("shapes.t3da") + " --labels " + path("labels.json") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["classes"].size(), 2u);
  for (const char* k : {"id", "label", "frames", "keyframe", "probability"})
    EXPECT_TRUE(j["classes"][0].contains(k)) << k;
  EXPECT_EQ(j["classes"][0]["label"], "ball");
  EXPECT_EQ(j["classes"][1]["label"], "ring");
  EXPECT_EQ(j["classes"][0]["frames"], 16);
  EXPECT_DOUBLE_EQ(j["classes"][1]["probability"].get<double>(), 12.0 / 28.0);
  ASSERT_EQ(j["transitions"].size(), 2u);  // 0 -> 1 and 1 -> 0 (self transitions: stay)
  for (const auto& e : j["transitions"]) {
    for (const char* k : {"from", "to", "probability"}) EXPECT_TRUE(e.contains(k)) << k;
    EXPECT_DOUBLE_EQ(e["probability"].get<double>(), 1.0);
  }
  ASSERT_EQ(j["cycles"].size(), 2u);
  for (const char* k : {"classes", "size", "relevance"})
    EXPECT_TRUE(j["cycles"][0].contains(k)) << k;
  EXPECT_EQ(j["cycles"][0]["classes"], nlohmann::json({0, 1, 0}));
  EXPECT_EQ(j["cycles"][0]["size"], 10.0);  // [7, 16]
  ASSERT_EQ(j["frames"].size(), 28u);
  EXPECT_EQ(j["frames"][8]["class"], 1);
  EXPECT_EQ(j["frames"][8]["label"], "ring");
  EXPECT_TRUE(j["frames"][8]["stored"].get<bool>());
  ASSERT_EQ(j["actions"].size(), 4u);
  EXPECT_EQ(j["actions"][1], nlohmann::json({{"label", "ring"}, {"first", 8}, {"last", 15}}));
  ASSERT_EQ(j["skim"].size(), 4u);
  for (const char* k : {"level", "stored_frames", "kept_frames", "ratio"})
    EXPECT_TRUE(j["skim"][2].contains(k)) << k;
  EXPECT_LT(j["skim"][1]["stored_frames"].get<int>(), 28);
  EXPECT_LT(j["skim"][2]["kept_frames"].get<int>(), 28);  // the 8-frame torus excursion is cut
}

TEST_F(DescribeCli, TextAndDot) {
  ToolRun r = run_tool("describe " + path("shapes.t3da") + " --labels " + path("labels.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 classes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ring: 8..15"), std::string::npos) << r.out;
  ToolRun d = run_tool("describe " + path("shapes.t3da") + " --dot");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(d.out.rfind("digraph", 0), 0u);
  EXPECT_NE(d.out.find("c0 -> c1"), std::string::npos);
}

TEST_F(DescribeCli, BadInput) {
  ToolRun r =
      run_tool("describe " + path("shapes.t3da") + " --labels " + path("short_labels.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("27 frames"), std::string::npos) << r.err;
  EXPECT_EQ(run_tool("describe " + path("missing.t3da")).code, 1);
  EXPECT_EQ(run_tool("describe " + path("labels.json")).code, 1);  // not a .t3da
  EXPECT_EQ(run_tool("describe").code, 2);
  EXPECT_EQ(run_tool("describe " + path("shapes.t3da") + " --json --dot").code, 2);
  EXPECT_EQ(run_tool("describe " + path("shapes.t3da") + " --tau 0").code, 2);
}

}  // namespace
}  // namespace t3dv
