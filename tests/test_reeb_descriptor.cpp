// Leader descriptors (t3dv/internal/reeb_descriptor.h): SIM on parsed descriptors equals SIM on the
// original graphs exactly (so a SIM field missing from the layout is caught), the bytes are
// canonical and small, and damaged bytes give errors, never crashes.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "shapes.h"
#include "t3dv/internal/reeb_descriptor.h"
#include "t3dv/internal/synth.h"

namespace t3dv {
namespace {

// Frames of a small synth capture spread over its actions, plus a two-component shape.
const std::vector<ReebGraph>& graphs() {
  static const std::vector<ReebGraph> g = [] {
    std::vector<ReebGraph> out;
    SynthOptions o;
    o.frames = 300;
    o.triangles = 6000;
    auto cap = SynthCapture::create(o);
    EXPECT_TRUE(cap.ok());
    for (std::uint32_t f = 0; f < o.frames; f += 23) {
      auto frame = cap->frame(FrameIndex(f));
      EXPECT_TRUE(frame.ok());
      out.push_back(analyze_mesh(frame->mesh).value());
    }
    Mesh two = test::make_sphere(16, 24, 0.4f);
    test::append_mesh(two, test::make_torus(24, 12, 0.5f, 0.15f, Vec3f(2, 0, 0)));
    out.push_back(analyze_mesh(two).value());
    out.push_back(analyze_mesh(test::make_box(Vec3f(0, 0, 0), Vec3f(1, 2, 0.5f))).value());
    return out;
  }();
  return g;
}

TEST(ReebDescriptor, SimOnParsedDescriptorsIsExact) {
  const auto& gs = graphs();
  std::vector<ReebGraph> parsed;
  for (const ReebGraph& g : gs) {
    auto bytes = serialize_reeb_descriptor(g);
    ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
    auto p = parse_reeb_descriptor(*bytes);
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    EXPECT_TRUE(p->vertex_node.empty());
    EXPECT_EQ(p->nodes.size(), g.nodes.size());
    parsed.push_back(std::move(p).value());
  }
  for (std::size_t i = 0; i < gs.size(); ++i) {
    for (std::size_t j = 0; j < gs.size(); ++j) {
      EXPECT_EQ(reeb_dissimilarity(parsed[i], parsed[j]), reeb_dissimilarity(gs[i], gs[j]))
          << i << " " << j;
      // Mixed: a parsed descriptor against an analysed frame (what recognition does).
      EXPECT_EQ(reeb_dissimilarity(parsed[i], gs[j]), reeb_dissimilarity(gs[i], gs[j]));
      const SimResult a = compare_reeb_graphs(parsed[i], parsed[j]);
      const SimResult b = compare_reeb_graphs(gs[i], gs[j]);
      ASSERT_EQ(a.levels, b.levels);
      ASSERT_EQ(a.pairs.size(), b.pairs.size());
      for (std::size_t k = 0; k < a.pairs.size(); ++k) {
        EXPECT_EQ(a.pairs[k].a, b.pairs[k].a);
        EXPECT_EQ(a.pairs[k].b, b.pairs[k].b);
        EXPECT_EQ(a.pairs[k].similarity, b.pairs[k].similarity);
      }
    }
  }
}

TEST(ReebDescriptor, CanonicalAndSmall) {
  std::size_t max_bytes = 0, sum = 0;
  for (const ReebGraph& g : graphs()) {
    auto bytes = serialize_reeb_descriptor(g).value();
    auto again = serialize_reeb_descriptor(parse_reeb_descriptor(bytes).value()).value();
    EXPECT_EQ(again, bytes);
    max_bytes = std::max(max_bytes, bytes.size());
    sum += bytes.size();
  }
  std::printf("leader descriptors: mean %zu bytes, max %zu bytes\n", sum / graphs().size(),
              max_bytes);
  EXPECT_LE(max_bytes, 3000u);
}

TEST(ReebDescriptor, RejectsInvalidGraphs) {
  ReebGraph bad;
  EXPECT_EQ(serialize_reeb_descriptor(bad).status().code(), StatusCode::kInvalidArgument);
  ReebGraph g = graphs()[0];
  g.nodes[3].area = -1.0f;
  EXPECT_EQ(serialize_reeb_descriptor(g).status().code(), StatusCode::kInvalidArgument);
}

TEST(ReebDescriptor, TruncationAndFlipsNeverCrash) {
  for (const ReebGraph& g : {graphs()[0], graphs()[graphs().size() - 2]}) {
    const auto bytes = serialize_reeb_descriptor(g).value();
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      auto p = parse_reeb_descriptor(std::span(bytes.data(), n));
      EXPECT_FALSE(p.ok()) << n;
    }
    auto longer = bytes;
    longer.push_back(0);
    EXPECT_FALSE(parse_reeb_descriptor(longer).ok());
    // Every single-bit flip: an error or a graph that passes validation (never a crash).
    int rejected = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        auto b = bytes;
        b[i] ^= std::uint8_t(1u << bit);
        auto p = parse_reeb_descriptor(b);
        if (!p.ok()) {
          ++rejected;
        } else {
          EXPECT_TRUE(validate_reeb_graph(*p).ok());
          (void)reeb_dissimilarity(*p, g);
        }
      }
    }
    EXPECT_GT(rejected, 0);
  }
}

TEST(ReebDescriptor, UncompressedBodyMutations) {
  // The raw layout (codec 0), built by hand: one component, R = 1, a root with one child.
  std::vector<std::uint8_t> b = {'T', 'R', 'G', 'D', 2, 1, 0, 0};
  std::vector<std::uint8_t> body = {1, 0, 0, 0x80, 0x3F,            // C = 1, area 1.0f
                                    1, 1,                           // one node per level
                                    2, 0,                           // root: one child; child: bit 0
                                    0, 0, 0, 0,    1,    1, 1, 1};  // un, dn, ue, de
  auto f32 = [&](float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int i = 0; i < 4; ++i) body.push_back(std::uint8_t(u >> (8 * i)));
  };
  // area, length, mu_min, mu_max, cord, axial, radial (layout version 2), two nodes each.
  for (float v :
       {1.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}) {
    f32(v);
  }
  for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(body.size() >> (8 * i)));
  b.insert(b.end(), body.begin(), body.end());
  auto p = parse_reeb_descriptor(b);
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_EQ(p->nodes.size(), 2u);
  EXPECT_EQ(p->nodes[1].parent, NodeIndex(0));
  EXPECT_EQ(reeb_dissimilarity(*p, *p), 0.0);
  auto wrong = b;
  wrong[8 + 4 + 5] = 2;  // level 0 with 2 nodes for 1 component
  EXPECT_EQ(parse_reeb_descriptor(wrong).status().code(), StatusCode::kCorrupt);
  wrong = b;
  wrong[4] = 9;
  EXPECT_EQ(parse_reeb_descriptor(wrong).status().code(), StatusCode::kUnsupported);
  wrong = b;
  wrong[11] = 0x7F;  // body size far above the limit
  EXPECT_EQ(parse_reeb_descriptor(wrong).status().code(), StatusCode::kLimitExceeded);
}

}  // namespace
}  // namespace t3dv
