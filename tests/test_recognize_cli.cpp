// t3dv recognize / find / describe on models given as a .t3da (learned on the fly) and as a
// .t3dv (stored dictionary with leader descriptors, written here with ContainerWriter), with
// captures given as a .t3da or as a directory of OBJ frames; and bad input (empty capture, one
// frame, labels of the wrong frame count, a .t3dv without dictionary, bad usage).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "shapes.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/reeb_descriptor.h"
#include "t3dv/io.h"
#include "t3dv/stored_dictionary.h"
#include "test_container_util.h"
#include "tool_run.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

using ::t3dv::test::run_tool;
using ::t3dv::test::ToolRun;

nlohmann::json json_of(const ToolRun& r) {
  auto j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  return j;
}

class SimOracle : public ShapeOracle {
 public:
  explicit SimOracle(const AnalysisFile& f) : f_(f) {}
  std::uint32_t frame_count() const override { return std::uint32_t(f_.frames.size()); }
  double dissimilarity(FrameIndex a, FrameIndex b) const override {
    return a == b ? 0.0
                  : reeb_dissimilarity(f_.frames[a.value()].graph, f_.frames[b.value()].graph);
  }

 private:
  const AnalysisFile& f_;
};

// Training: 8 spheres, 8 tori, 8 spheres, 4 tori (labels ball / ring). New capture: 3 tori,
// 5 spheres, 2 boxes (a shape the model does not know).
class RecognizeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() / ("t3dv_recog_cli_" + std::to_string(::getpid())));
    fs::create_directories(*dir_ / "capture");
    fs::create_directories(*dir_ / "empty");
    fs::create_directories(*dir_ / "one");
    const Mesh sphere = test::make_sphere(24, 32, 0.5f);
    const Mesh torus = test::make_torus(32, 16, 0.5f, 0.15f);
    const Mesh box = test::make_box(Vec3f(0, 0, 0), Vec3f(0.3f, 1.2f, 0.6f));
    const auto gs = analyze_mesh(sphere).value();
    const auto gt = analyze_mesh(torus).value();
    const auto gb = analyze_mesh(box).value();
    AnalysisFile train;
    std::string labels = "{\"fps\": 25, \"frames\": [\n";
    const int counts[4] = {8, 8, 8, 4};
    int t = 0;
    for (int block = 0; block < 4; ++block) {
      for (int i = 0; i < counts[block]; ++i, ++t) {
        FrameAnalysis f;
        f.name = "frame_" + std::to_string(t) + ".obj";
        f.graph = block % 2 == 0 ? gs : gt;
        train.frames.push_back(std::move(f));
        labels += std::string(t ? ",\n" : "") + "{\"label\": \"" +
                  (block % 2 == 0 ? "ball" : "ring") + "\"}";
      }
    }
    labels += "]}\n";
    ASSERT_TRUE(write_analysis(train, (*dir_ / "train.t3da").string()).ok());
    std::ofstream(*dir_ / "labels.json") << labels;
    std::ofstream(*dir_ / "short_labels.json") << labels.substr(0, labels.rfind(",\n")) + "]}\n";

    AnalysisFile capture;
    std::vector<const Mesh*> meshes;
    for (int i = 0; i < 10; ++i) {
      const Mesh* m = i < 3 ? &torus : i < 8 ? &sphere : &box;
      FrameAnalysis f;
      f.graph = i < 3 ? gt : i < 8 ? gs : gb;
      capture.frames.push_back(std::move(f));
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.obj", i);
      ASSERT_TRUE(write_obj(*m, (*dir_ / "capture" / name).string()).ok());
    }
    ASSERT_TRUE(write_analysis(capture, (*dir_ / "capture.t3da").string()).ok());
    // Degenerate models: one frame, all frames identical, all frames different, no frames.
    AnalysisFile single, same, different, none;
    single.frames.push_back(capture.frames[0]);
    for (int i = 0; i < 6; ++i) same.frames.push_back(capture.frames[3]);
    for (const ReebGraph* g : {&gs, &gt, &gb}) {
      FrameAnalysis f;
      f.graph = *g;
      different.frames.push_back(std::move(f));
    }
    ASSERT_TRUE(write_analysis(single, (*dir_ / "single.t3da").string()).ok());
    ASSERT_TRUE(write_analysis(same, (*dir_ / "same.t3da").string()).ok());
    ASSERT_TRUE(write_analysis(different, (*dir_ / "different.t3da").string()).ok());
    ASSERT_TRUE(write_analysis(none, (*dir_ / "none.t3da").string()).ok());
    ASSERT_TRUE(write_obj(torus, (*dir_ / "one" / "frame_00000.obj").string()).ok());
    ASSERT_TRUE(write_obj(torus, (*dir_ / "torus.obj").string()).ok());
    ASSERT_TRUE(write_obj(box, (*dir_ / "box.obj").string()).ok());

    // The stored model: the same dictionary, annotated, with leader descriptors and skims.
    SimOracle oracle(train);
    auto dict = learn_dictionary(oracle, {}).value();
    std::vector<std::string> per_frame;
    for (int i = 0; i < t; ++i) per_frame.push_back(i < 8 || (i >= 16 && i < 24) ? "ball" : "ring");
    ASSERT_TRUE(annotate_classes(dict, per_frame).ok());
    for (auto& c : dict.classes) {
      c.leader_descriptor = serialize_reeb_descriptor(train.frames[c.leader.value()].graph).value();
    }
    const auto skims = compute_skims(dict, {}, {}, &oracle).value().levels;
    const auto dict_chunk = encode_dictionary_chunk(dict).value();
    const auto skim_chunk = encode_skim_chunk(skims).value();
    write_t3dv((*dir_ / "model.t3dv").string(), dict.frame_count(), &dict_chunk, &skim_chunk);
    write_t3dv((*dir_ / "nodict.t3dv").string(), dict.frame_count(), nullptr, nullptr);
  }
  static void write_t3dv(const std::string& path, std::uint32_t frames,
                         const std::vector<std::uint8_t>* dict,
                         const std::vector<std::uint8_t>* skim) {
    WriterOptions o;
    o.frame_count = frames;
    auto w = ContainerWriter::create(path, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkTexture, test::sample_texture(0)).ok());
    ASSERT_TRUE(w->add_chunk(format::kChunkKeyframe, test::sample_keyframe(0)).ok());
    for (std::uint32_t i = 0; i < frames; ++i) {
      FrameRecordSpec fr;
      fr.keyframe = KeyframeIndex(0);
      ASSERT_TRUE(w->add_frame(fr).ok());
    }
    if (dict) {
      ASSERT_TRUE(w->add_chunk(format::kChunkDictionary, *dict).ok());
    }
    if (skim) {
      ASSERT_TRUE(w->add_chunk(format::kChunkSkim, *skim).ok());
    }
    ASSERT_TRUE(w->finish().ok());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
  }
  // Built with += (GCC 12 warns falsely, -Wrestrict, on "\"" + std::string).
  static std::string path(const char* name) {
    std::string q = "\"";
    q += (*dir_ / name).string();
    q += '"';
    return q;
  }
  static fs::path* dir_;
};
fs::path* RecognizeCli::dir_ = nullptr;

void expect_capture_recognised(const nlohmann::json& j) {
  ASSERT_EQ(j["frames"].size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const auto& f = j["frames"][i];
    for (const char* k : {"class", "label", "sim_calls"}) EXPECT_TRUE(f.contains(k)) << k;
    if (i < 3) {
      EXPECT_EQ(f["class"], 1) << i;
      EXPECT_EQ(f["label"], "ring") << i;
    } else if (i < 8) {
      EXPECT_EQ(f["class"], 0) << i;
      EXPECT_EQ(f["label"], "ball") << i;
    } else {
      EXPECT_EQ(f["class"], "new-1") << i;
      EXPECT_TRUE(f["label"].is_null()) << i;
    }
    EXPECT_GE(f["sim_calls"].get<int>(), 1);
    // Where a label comes from; the box is beyond the relaxed threshold of every class, so
    // its provisional class gets no transferred label.
    if (i < 8)
      EXPECT_EQ(f["label_source"], "class") << i;
    else
      EXPECT_FALSE(f.contains("label_source")) << i;
  }
  EXPECT_EQ(j["transferred_label_frames"], 0);
  EXPECT_EQ(j["provisional_classes"], 1);
  EXPECT_GT(j["mean_sim_calls"].get<double>(), 0.0);
}

TEST_F(RecognizeCli, LearnedModelAndAnalysedCapture) {
  ToolRun r = run_tool("recognize " + path("train.t3da") + " " + path("capture.t3da") +
                       " --labels " + path("labels.json") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_capture_recognised(json_of(r));
}

TEST_F(RecognizeCli, StoredModelAndCaptureDirectory) {
  ToolRun r =
      run_tool("recognize " + path("model.t3dv") + " " + path("capture") + " --json --quiet -j 2");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_capture_recognised(json_of(r));
  ToolRun u = run_tool("recognize " + path("model.t3dv") + " " + path("capture.t3da") +
                       " --depth unlimited");
  ASSERT_EQ(u.code, 0) << u.err;
  EXPECT_NE(u.out.find("depth unlimited"), std::string::npos) << u.out;
  EXPECT_NE(u.out.find("new-1"), std::string::npos) << u.out;
  EXPECT_NE(u.out.find("ring"), std::string::npos) << u.out;
}

TEST_F(RecognizeCli, DescribeStoredModel) {
  ToolRun r = run_tool("describe " + path("model.t3dv") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = json_of(r);
  ASSERT_EQ(j["classes"].size(), 2u);
  EXPECT_EQ(j["classes"][1]["label"], "ring");
  EXPECT_EQ(j["classes"][0]["frames"], 16);
  EXPECT_EQ(j["frames"].size(), 28u);
  EXPECT_EQ(j["skim"].size(), 4u);
  EXPECT_EQ(j["actions"].size(), 4u);
  // The same as learning it from the .t3da.
  ToolRun l =
      run_tool("describe " + path("train.t3da") + " --labels " + path("labels.json") + " --json");
  ASSERT_EQ(l.code, 0) << l.err;
  auto k = json_of(l);
  EXPECT_EQ(j["transitions"], k["transitions"]);
  EXPECT_EQ(j["cycles"], k["cycles"]);
  EXPECT_EQ(j["skim"], k["skim"]);
  EXPECT_EQ(j["actions"], k["actions"]);
  ToolRun t = run_tool("describe " + path("model.t3dv"));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("stored dictionary"), std::string::npos) << t.out;
  ToolRun d = run_tool("describe " + path("model.t3dv") + " --dot");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("c0 -> c1"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("ring"), std::string::npos) << d.out;
}

TEST_F(RecognizeCli, FindByLabelAndByShape) {
  for (const char* model : {"train.t3da", "model.t3dv"}) {
    const std::string labels =
        std::string(model) == "train.t3da" ? " --labels " + path("labels.json") : std::string();
    ToolRun r = run_tool("find " + path(model) + " --label ring --json" + labels);
    ASSERT_EQ(r.code, 0) << r.err;
    auto j = json_of(r);
    EXPECT_EQ(j["ranges"],
              nlohmann::json::parse(R"([{"first":8,"last":15},{"first":24,"last":27}])"));
    EXPECT_EQ(j["frames"], 12);
    ToolRun s =
        run_tool("find " + path(model) + " --like " + path("torus.obj") + " --json" + labels);
    ASSERT_EQ(s.code, 0) << s.err;
    auto k = json_of(s);
    EXPECT_EQ(k["class"], 1);
    EXPECT_EQ(k["ranges"], j["ranges"]);
    ToolRun b = run_tool("find " + path(model) + " --like " + path("box.obj") + " --json" + labels);
    ASSERT_EQ(b.code, 0) << b.err;
    auto n = json_of(b);
    EXPECT_TRUE(n["class"].is_null());
    EXPECT_TRUE(n["ranges"].empty());
    ToolRun text = run_tool("find " + path(model) + " --label ball" + labels);
    ASSERT_EQ(text.code, 0) << text.err;
    EXPECT_NE(text.out.find("16..23"), std::string::npos) << text.out;
  }
}

TEST_F(RecognizeCli, EmptyAndOneFrameCaptures) {
  ToolRun e = run_tool("recognize " + path("train.t3da") + " " + path("empty"));
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.err.find("empty"), std::string::npos) << e.err;
  ToolRun one = run_tool("recognize " + path("model.t3dv") + " " + path("one") + " --json");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(json_of(one)["frames"].size(), 1u);
}

TEST_F(RecognizeCli, LabelsOfTheWrongFrameCount) {
  for (const char* cmd : {"recognize", "find"}) {
    const std::string extra =
        std::string(cmd) == "find" ? " --label ring" : " " + path("capture.t3da");
    ToolRun l = run_tool(std::string(cmd) + " " + path("train.t3da") + extra + " --labels " +
                         path("short_labels.json"));
    EXPECT_EQ(l.code, 1) << cmd;
    EXPECT_NE(l.err.find("27 frames"), std::string::npos) << l.err;
  }
}

TEST_F(RecognizeCli, T3dvWithoutDictionary) {
  for (const char* cmd : {"describe", "recognize", "find"}) {
    std::string args = std::string(cmd) + " " + path("nodict.t3dv");
    if (std::string(cmd) == "recognize") args += " " + path("capture.t3da");
    if (std::string(cmd) == "find") args += " --label ring";
    ToolRun n = run_tool(args);
    EXPECT_EQ(n.code, 1) << cmd;
    EXPECT_NE(n.err.find("nodict.t3dv has no dictionary (dict) chunk"), std::string::npos) << n.err;
  }
}

TEST_F(RecognizeCli, UnknownLabelsAndMissingFiles) {
  ToolRun u = run_tool("find " + path("model.t3dv") + " --label jump");
  EXPECT_EQ(u.code, 1);
  EXPECT_NE(u.err.find("ball, ring"), std::string::npos) << u.err;
  ToolRun nl = run_tool("find " + path("train.t3da") + " --label ring");
  EXPECT_EQ(nl.code, 1);
  EXPECT_NE(nl.err.find("no labels"), std::string::npos) << nl.err;
  EXPECT_EQ(run_tool("find " + path("model.t3dv") + " --like " + path("missing.obj")).code, 1);
  EXPECT_EQ(run_tool("recognize " + path("missing.t3dv") + " " + path("capture")).code, 1);
  EXPECT_EQ(run_tool("recognize " + path("model.t3dv") + " " + path("missing")).code, 1);
}

TEST_F(RecognizeCli, DegenerateModels) {
  // Defined results, or a clear error for no frames.
  struct Case {
    const char* file;
    int classes;
  };
  for (const Case c : {Case{"single.t3da", 1}, Case{"same.t3da", 1}, Case{"different.t3da", 3}}) {
    ToolRun d = run_tool("describe " + path(c.file) + " --json");
    ASSERT_EQ(d.code, 0) << c.file << d.err;
    EXPECT_EQ(json_of(d)["classes"].size(), std::size_t(c.classes)) << c.file;
    ToolRun r = run_tool("recognize " + path(c.file) + " " + path("capture.t3da") + " --json");
    ASSERT_EQ(r.code, 0) << c.file << r.err;
    EXPECT_EQ(json_of(r)["frames"].size(), 10u);
  }
  for (const char* cmd : {"describe", "find"}) {
    const std::string extra = std::string(cmd) == "find" ? " --like " + path("box.obj") : "";
    ToolRun z = run_tool(std::string(cmd) + " " + path("none.t3da") + extra);
    EXPECT_EQ(z.code, 1) << cmd;
    EXPECT_NE(z.err.find("empty sequence"), std::string::npos) << z.err;
  }
  ToolRun z = run_tool("recognize " + path("train.t3da") + " " + path("none.t3da"));
  EXPECT_EQ(z.code, 1);
  EXPECT_NE(z.err.find("no frames"), std::string::npos) << z.err;
}

TEST_F(RecognizeCli, BadUsage) {
  EXPECT_EQ(run_tool("find " + path("model.t3dv")).code, 2);
  EXPECT_EQ(run_tool("find " + path("model.t3dv") + " --label a --like " + path("box.obj")).code,
            2);
  EXPECT_EQ(run_tool("recognize " + path("model.t3dv")).code, 2);
  EXPECT_EQ(run_tool("recognize " + path("model.t3dv") + " " + path("capture") + " --depth x").code,
            2);
  EXPECT_EQ(run_tool("recognize " + path("model.t3dv") + " " + path("capture") + " --tau 2").code,
            2);
}

}  // namespace
}  // namespace t3dv
