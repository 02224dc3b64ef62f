// The .t3da analysis file: round trip, damage detection, stale-hash detection, and capture
// analysis that does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "scratch_dir.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/io.h"
#include "test_topology_shapes.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using test::Pose;

fs::path temp_dir(const std::string& name) {
  return test::scratch_dir("t3dv_topology_" + name);
}

AnalysisFile small_analysis() {
  AnalysisFile f;
  f.fps = 30;
  int i = 0;
  for (Pose p : {Pose::kStand, Pose::kArmsUp, Pose::kHandsOnHips}) {
    FrameAnalysis fa;
    fa.name = "frame_" + std::to_string(i++) + ".obj";
    fa.content_hash = 0x1234567890abcdefull + std::uint64_t(i);
    fa.graph = analyze_mesh(test::figure_mesh(p, 0.06f)).value();
    f.frames.push_back(std::move(fa));
  }
  return f;
}

void expect_same_graph(const ReebGraph& a, const ReebGraph& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  ASSERT_EQ(a.vertex_node.size(), b.vertex_node.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].area, b.nodes[i].area);
    EXPECT_EQ(a.nodes[i].cord, b.nodes[i].cord);
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent);
    EXPECT_EQ(a.nodes[i].centroid, b.nodes[i].centroid);
    EXPECT_EQ(a.nodes[i].axes[0], b.nodes[i].axes[0]);
  }
  for (std::size_t v = 0; v < a.vertex_node.size(); ++v) {
    EXPECT_EQ(a.vertex_node[v], b.vertex_node[v]);
    EXPECT_NEAR(a.vertex_mu[v], b.vertex_mu[v], 1.0f / 65534);
  }
}

TEST(AnalysisFile, RoundTrip) {
  const AnalysisFile f = small_analysis();
  auto bytes = serialize_analysis(f);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  auto back = parse_analysis(bytes->data(), bytes->size(), "mem.t3da");
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->fps, 30);
  EXPECT_EQ(back->levels, f.levels);
  ASSERT_EQ(back->frames.size(), f.frames.size());
  for (std::size_t i = 0; i < f.frames.size(); ++i) {
    EXPECT_EQ(back->frames[i].content_hash, f.frames[i].content_hash);
    EXPECT_EQ(back->frames[i].name, f.frames[i].name);
    expect_same_graph(back->frames[i].graph, f.frames[i].graph);
    // SIM on the file's graphs equals SIM on the originals.
    for (std::size_t j = 0; j < f.frames.size(); ++j) {
      EXPECT_EQ(reeb_dissimilarity(back->frames[i].graph, back->frames[j].graph),
                reeb_dissimilarity(f.frames[i].graph, f.frames[j].graph));
    }
  }
}

TEST(AnalysisFile, EveryTruncationIsAnError) {
  auto bytes = serialize_analysis(small_analysis()).value();
  for (std::size_t n = 0; n < bytes.size(); n += 1 + n / 64) {
    auto r = parse_analysis(bytes.data(), n, "cut.t3da");
    EXPECT_FALSE(r.ok()) << n;
  }
}

TEST(AnalysisFile, DamageIsDetected) {
  const auto good = serialize_analysis(small_analysis()).value();
  for (std::size_t at = 0; at < good.size(); at += 97) {
    auto bad = good;
    bad[at] ^= 0x5a;
    auto r = parse_analysis(bad.data(), bad.size(), "bad.t3da");
    ASSERT_FALSE(r.ok()) << at;
    EXPECT_NE(r.status().message().find("bad.t3da"), std::string::npos);
  }
}

TEST(AnalysisFile, DamagedContentWithAValidChecksumIsRejected) {
  // Rewrite a node count to a huge value and fix the checksum: validation, not the checksum,
  // must catch it (bounded: no giant allocation).
  auto bytes = serialize_analysis(small_analysis()).value();
  const std::size_t first_record = 24 + 4;
  const std::size_t node_count_at = first_record + 8 + 2 + 11 + 1 + 4;
  const std::uint32_t huge = 0xfffffff0u;
  std::memcpy(&bytes[node_count_at], &huge, 4);
  const std::uint64_t sum = content_hash(bytes.data(), bytes.size() - 12);
  std::memcpy(&bytes[bytes.size() - 8], &sum, 8);
  auto r = parse_analysis(bytes.data(), bytes.size(), "forged.t3da");
  ASSERT_FALSE(r.ok());
  // A forged level offset is caught by validate_reeb_graph.
  bytes = serialize_analysis(small_analysis()).value();
  const std::size_t offsets_at = first_record + 8 + 2 + 11 + 1 + 16 + 20 + 8;  // level_offset[2]
  const std::uint32_t off = 0xffff;
  std::memcpy(&bytes[offsets_at], &off, 4);
  const std::uint64_t sum2 = content_hash(bytes.data(), bytes.size() - 12);
  std::memcpy(&bytes[bytes.size() - 8], &sum2, 8);
  EXPECT_FALSE(parse_analysis(bytes.data(), bytes.size(), "forged.t3da").ok());
}

TEST(AnalysisFile, NotAnAnalysisFile) {
  const std::uint8_t junk[40] = {'N', 'O', 'P', 'E'};
  auto r = parse_analysis(junk, sizeof junk, "junk.t3da");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
}

TEST(AnalysisFile, CaptureAnalysisIsThreadIndependentAndDetectsStaleFrames) {
  const fs::path dir = temp_dir("capture");
  int i = 0;
  for (Pose p : {Pose::kStand, Pose::kArmsUp, Pose::kSquat, Pose::kBow}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.obj", i++);
    ASSERT_TRUE(write_obj(test::figure_mesh(p, 0.06f), (dir / name).string()).ok());
  }
  auto capture = open_capture(dir.string());
  ASSERT_TRUE(capture.ok()) << capture.status().to_string();
  CaptureAnalysisOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  auto a = analyze_capture(*capture, o1);
  auto b = analyze_capture(*capture, o2);
  ASSERT_TRUE(a.ok() && b.ok());
  const auto ba = serialize_analysis(*a).value();
  const auto bb = serialize_analysis(*b).value();
  EXPECT_EQ(ba, bb);
  const std::string path = (dir / "a.t3da").string();
  ASSERT_TRUE(write_analysis(*a, path).ok());
  auto back = read_analysis(path);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(check_analysis_matches(*back, *capture).ok());
  // Change one frame: the analysis is now stale.
  ASSERT_TRUE(
      write_obj(test::figure_mesh(Pose::kHandsOnHips, 0.06f), capture->frame_paths[2]).ok());
  const Status stale = check_analysis_matches(*back, *capture);
  EXPECT_FALSE(stale.ok());
  EXPECT_NE(stale.message().find("frame 2"), std::string::npos);
  fs::remove_all(dir);
}

TEST(AnalysisFile, AnAnalysisInMemoryEqualsItsFile) {
  // The file stores vertex μ in 16 bits; analyze_capture leaves its frames at that precision,
  // so whatever reads an analysis (the encoder's skin binding reads μ) sees the same values
  // whether it was computed now or read back from a .t3da.
  const fs::path dir = temp_dir("in_memory");
  int i = 0;
  for (Pose p : {Pose::kStand, Pose::kArmsUp, Pose::kSquat}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.obj", i++);
    ASSERT_TRUE(write_obj(test::figure_mesh(p, 0.06f), (dir / name).string()).ok());
  }
  auto capture = open_capture(dir.string());
  ASSERT_TRUE(capture.ok());
  auto a = analyze_capture(*capture, {});
  ASSERT_TRUE(a.ok());
  const std::string path = (dir / "a.t3da").string();
  ASSERT_TRUE(write_analysis(*a, path).ok());
  auto back = read_analysis(path);
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->frames.size(), a->frames.size());
  std::size_t finite = 0;
  for (std::size_t f = 0; f < a->frames.size(); ++f) {
    const auto& m = a->frames[f].graph.vertex_mu;
    const auto& r = back->frames[f].graph.vertex_mu;
    ASSERT_EQ(m.size(), r.size());
    for (std::size_t v = 0; v < m.size(); ++v) {
      if (std::isnan(m[v])) {
        EXPECT_TRUE(std::isnan(r[v])) << f << " " << v;
        continue;
      }
      ++finite;
      ASSERT_EQ(std::memcmp(&m[v], &r[v], sizeof(float)), 0) << "frame " << f << " vertex " << v;
    }
  }
  EXPECT_GT(finite, 1000u);
  // Rounding again changes nothing.
  ReebGraph g = a->frames[0].graph;
  round_vertex_mu_to_stored(g);
  EXPECT_EQ(std::memcmp(g.vertex_mu.data(), a->frames[0].graph.vertex_mu.data(),
                        g.vertex_mu.size() * sizeof(float)),
            0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace t3dv
