// The info and verify subcommands on the golden files (through the built tool, T3DV_TOOL).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "test_container_util.h"

namespace t3dv {
namespace {

const std::string kGoldenDir = std::string(T3DV_TEST_DATA_DIR) + "/container";

struct RunResult {
  int exit_code = -1;
  std::string out;
};

RunResult run(const std::string& args) {
  RunResult r;
  const std::string cmd = std::string(T3DV_TOOL) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ContainerTools, InfoJsonHasTheContractKeys) {
  const std::string file = kGoldenDir + "/valid.t3dv";
  const RunResult r = run("info " + file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"version", "fps", "frame_count", "file_bytes", "texture_bytes", "chunks",
                          "class_count", "keyframe_count"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["version"], "1.0");
  EXPECT_NEAR(j["fps"].get<double>(), 29.97, 1e-3);
  EXPECT_EQ(j["frame_count"], 24);
  EXPECT_EQ(j["file_bytes"], std::filesystem::file_size(file));
  EXPECT_EQ(j["keyframe_count"], 2);
  EXPECT_EQ(j["class_count"], test::kSampleClasses);
  std::uint64_t texture_bytes = 0, chunk_total = 0;
  for (const auto& c : j["chunks"]) {
    ASSERT_TRUE(c.contains("type") && c.contains("offset") && c.contains("bytes"));
    if (c["type"] == "TEXR") texture_bytes += c["bytes"].get<std::uint64_t>();
    chunk_total += c["chunk_bytes"].get<std::uint64_t>();
  }
  EXPECT_EQ(j["texture_bytes"], texture_bytes);
  EXPECT_EQ(texture_bytes, test::sample_texture(0).size() + test::sample_texture(1).size());
  EXPECT_EQ(chunk_total + format::kPreambleBytes, j["file_bytes"].get<std::uint64_t>());
  EXPECT_EQ(j["chunks"].front()["type"], "HEAD");
  EXPECT_EQ(j["chunks"].back()["type"], "TRLR");
}

TEST(ContainerTools, InfoTextShowsTheChunkTable) {
  const RunResult r = run("info " + kGoldenDir + "/unknown_ancillary.t3dv");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("24 frames at 30000/1001 fps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zanc"), std::string::npos);
  EXPECT_NE(r.out.find("(unknown, skipped)"), std::string::npos);
  EXPECT_NE(r.out.find("dictionary: 3 classes"), std::string::npos);
}

TEST(ContainerTools, VerifyExitCodes) {
  // The golden container files carry placeholder codec payloads: their framing is checked.
  RunResult r = run("verify --framing " + kGoldenDir + "/valid_faststart.t3dv");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("OK ", 0), 0u) << r.out;
  r = run("verify " + kGoldenDir + "/valid_faststart.t3dv");
  EXPECT_EQ(r.exit_code, 1) << r.out;  // its placeholder keyframe is not a Draco bitstream
  r = run("verify " + kGoldenDir + "/checksum_mismatch.t3dv");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("TEXR chunk: payload checksum mismatch"), std::string::npos) << r.out;
  r = run("verify " + kGoldenDir + "/keyframe_out_of_range.t3dv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("keyframe reference 2 out of range"), std::string::npos) << r.out;
  r = run("verify " + kGoldenDir + "/no_such_file.t3dv");
  EXPECT_EQ(r.exit_code, 1);
  r = run("verify");
  EXPECT_EQ(r.exit_code, 2);
  r = run("info " + kGoldenDir + "/truncated.t3dv --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
}

TEST(ContainerTools, VerifyRejectsAFlippedBitAnywhere) {
  // Through the tool, a sample of single-bit flips over the whole file (the library test flips
  // every bit of the structural chunks).
  const auto b = test::read_all(kGoldenDir + "/valid.t3dv");
  test::TempDir dir;
  const std::string p = dir.file("flipped.t3dv");
  for (std::size_t byte = 3; byte < b.size(); byte += b.size() / 23) {
    auto m = b;
    m[byte] ^= std::uint8_t(1u << (byte % 8));
    test::write_all(p, m);
    const RunResult r = run("verify " + p);
    EXPECT_EQ(r.exit_code, 1) << "byte " << byte << ": " << r.out;
  }
}

}  // namespace
}  // namespace t3dv
