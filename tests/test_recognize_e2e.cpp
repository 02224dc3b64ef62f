// End to end through the tool: synth -> analyze -> encode (which stores the dictionary, leader
// descriptors and skims through t3dv/stored_dictionary.h) -> describe / recognize / find on the
// .t3dv agree with the same commands on the .t3da the dictionary was learned from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tool_run.h"

namespace {

namespace fs = std::filesystem;

using ::t3dv::test::run_tool;
using ::t3dv::test::ToolRun;

// Built with += (GCC 12 warns falsely, -Wrestrict, on "\"" + std::string).
std::string quote(const fs::path& p) {
  std::string q = "\"";
  q += p.string();
  q += '"';
  return q;
}

nlohmann::json json_of(const ToolRun& r) {
  auto j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  return j;
}

TEST(RecognizeEndToEnd, StoredDictionaryMatchesTheLearnedOne) {
  const fs::path dir = fs::temp_directory_path() / ("t3dv_e2e_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cap = quote(dir / "cap");
  const std::string t3da = quote(dir / "cap.t3da");
  const std::string t3dv = quote(dir / "cap.t3dv");
  const std::string labels = quote(dir / "cap" / "labels.json");
  ASSERT_EQ(run_tool("synth -o " + cap + " --frames 16 --triangles 1500 --quiet").code, 0);
  ToolRun a = run_tool("analyze " + cap + " -o " + t3da + " --quiet");
  ASSERT_EQ(a.code, 0) << a.err;
  ToolRun e = run_tool("encode " + cap + " -o " + t3dv + " --analysis " + t3da + " --labels " +
                       labels + " --quiet");
  ASSERT_EQ(e.code, 0) << e.err;

  ToolRun stored = run_tool("describe " + t3dv + " --json");
  ToolRun learned = run_tool("describe " + t3da + " --labels " + labels + " --json");
  ASSERT_EQ(stored.code, 0) << stored.err;
  ASSERT_EQ(learned.code, 0) << learned.err;
  const auto s = json_of(stored), l = json_of(learned);
  EXPECT_EQ(s["class_count"], l["class_count"]);
  for (std::size_t t = 0; t < l["frames"].size(); ++t) {
    EXPECT_EQ(s["frames"][t]["class"], l["frames"][t]["class"]) << t;
    EXPECT_EQ(s["frames"][t]["label"], l["frames"][t]["label"]) << t;
  }
  EXPECT_EQ(s["transitions"], l["transitions"]);
  EXPECT_EQ(s["actions"], l["actions"]);
  ASSERT_EQ(s["skim"].size(), 4u);

  // Recognising the capture against either model gives the same frames (leader descriptors
  // compare exactly as the analysed graphs do).
  ToolRun rs = run_tool("recognize " + t3dv + " " + t3da + " --json");
  ToolRun rl = run_tool("recognize " + t3da + " " + t3da + " --labels " + labels + " --json");
  ASSERT_EQ(rs.code, 0) << rs.err;
  ASSERT_EQ(rl.code, 0) << rl.err;
  EXPECT_EQ(json_of(rs)["frames"], json_of(rl)["frames"]);

  const std::string frame0 = quote(dir / "cap" / "frame_00000.obj");
  ToolRun fs_ = run_tool("find " + t3dv + " --like " + frame0 + " --json");
  ToolRun fl = run_tool("find " + t3da + " --like " + frame0 + " --json");
  ASSERT_EQ(fs_.code, 0) << fs_.err;
  ASSERT_EQ(fl.code, 0) << fl.err;
  EXPECT_EQ(json_of(fs_)["class"], 0);
  EXPECT_EQ(json_of(fs_)["ranges"], json_of(fl)["ranges"]);
  fs::remove_all(dir);
}

}  // namespace
