// The sample capture generator: determinism, per-frame remeshing, body size, labels,
// topology of key poses, UVs, triangle budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "t3dv/internal/synth.h"
#include "t3dv/mesh.h"

namespace t3dv {
namespace {

SynthCapture make(std::uint32_t triangles, std::uint64_t seed = 1, std::uint32_t frames = 750) {
  SynthOptions o;
  o.triangles = triangles;
  o.seed = seed;
  o.frames = frames;
  auto c = SynthCapture::create(o);
  EXPECT_TRUE(c.ok()) << c.status().to_string();
  return std::move(c).value();
}

SynthFrame frame_of(const SynthCapture& c, std::uint32_t f) {
  auto fr = c.frame(FrameIndex(f));
  EXPECT_TRUE(fr.ok()) << fr.status().to_string();
  return std::move(fr).value();
}

const SynthSegment& first_segment(const SynthCapture& c, const std::string& action) {
  for (const SynthSegment& s : c.segments()) {
    if (s.action == action) return s;
  }
  ADD_FAILURE() << "no segment " << action;
  return c.segments().front();
}

TEST(Synth, TimelineCoversEveryFrameWithEnoughActions) {
  const SynthCapture c = make(5000);
  ASSERT_EQ(c.frame_count(), 750u);
  EXPECT_DOUBLE_EQ(c.fps(), 25.0);
  std::uint32_t next = 0;
  std::set<std::string> actions;
  std::map<std::string, int> visits;
  bool hold = false;
  for (const SynthSegment& s : c.segments()) {
    EXPECT_EQ(s.first, next);
    EXPECT_LE(s.first, s.last);
    next = s.last + 1;
    actions.insert(s.action);
    ++visits[s.action];
    hold |= s.hold && s.last - s.first + 1 >= 50;  // a hold of >= 2 s
  }
  EXPECT_EQ(next, 750u);
  EXPECT_GE(actions.size(), 8u);
  EXPECT_TRUE(hold);
  EXPECT_GE(visits["walk"], 2);  // revisited
  for (std::uint32_t f = 0; f < 750; ++f) EXPECT_FALSE(c.label(FrameIndex(f)).empty());
  // Cyclic walk: at least two strides, the legs passing each other (knee order swaps).
  const SynthSegment& walk = first_segment(c, "walk");
  int swaps = 0;
  double prev = 0;
  for (std::uint32_t f = walk.first + 10; f <= walk.last; ++f) {
    auto j = c.joints(FrameIndex(f));
    ASSERT_TRUE(j.ok());
    const auto names = c.joint_names();
    auto at = [&](const char* n) {
      return (*j)[std::size_t(std::find(names.begin(), names.end(), n) - names.begin())];
    };
    // Along the pelvis's forward direction (the walk turns slowly).
    const Vec3f fwd = (at("left_hip") - at("right_hip")).cross(Vec3f::UnitY()).normalized();
    const double d = double((at("left_ankle") - at("right_ankle")).dot(fwd));
    if (f > walk.first + 10 && (d > 0) != (prev > 0)) ++swaps;
    prev = d;
  }
  EXPECT_GE(swaps, 3);
}

TEST(Synth, JointsAreASkeleton) {
  const SynthCapture c = make(5000);
  const auto names = c.joint_names();
  EXPECT_GE(names.size(), 15u);
  for (const char* n : {"pelvis", "spine", "chest", "neck", "head", "left_shoulder", "right_elbow",
                        "left_wrist", "right_hip", "left_knee", "right_ankle"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  auto j = c.joints(FrameIndex(10));
  ASSERT_TRUE(j.ok());
  ASSERT_EQ(j->size(), names.size());
  EXPECT_FALSE(c.joints(FrameIndex(750)).ok());
  EXPECT_FALSE(c.frame(FrameIndex(750)).ok());
}

TEST(Synth, SameSeedSameMeshes) {
  const SynthCapture a = make(4000), b = make(4000);
  for (std::uint32_t f : {0u, 217u, 401u}) {
    const SynthFrame x = frame_of(a, f), y = frame_of(b, f);
    ASSERT_EQ(x.mesh.positions.size(), y.mesh.positions.size());
    EXPECT_TRUE(x.mesh.positions == y.mesh.positions) << f;
    EXPECT_TRUE(x.mesh.triangles == y.mesh.triangles) << f;
    EXPECT_TRUE(x.mesh.uvs == y.mesh.uvs) << f;
    EXPECT_TRUE(x.mesh.uv_triangles == y.mesh.uv_triangles) << f;
    EXPECT_TRUE(x.joints == y.joints) << f;
  }
}

TEST(Synth, SeedPermutesAndRetimesTheScript) {
  const SynthCapture a = make(4000, 1, 3000), b = make(4000, 2, 3000);
  // The first pass over the script: same actions, another order and timing.
  const std::size_t n = 13;  // lines of the built-in script
  ASSERT_GE(a.segments().size(), n);
  ASSERT_GE(b.segments().size(), n);
  std::vector<std::string> sa, sb;
  for (std::size_t i = 0; i < n; ++i) {
    sa.push_back(a.segments()[i].action);
    sb.push_back(b.segments()[i].action);
  }
  EXPECT_NE(sa, sb);
  bool retimed = false;
  for (std::size_t i = 0; i < n; ++i) {
    retimed |= a.segments()[i].last - a.segments()[i].first !=
               b.segments()[i].last - b.segments()[i].first;
  }
  EXPECT_TRUE(retimed);
  std::sort(sa.begin(), sa.end());
  std::sort(sb.begin(), sb.end());
  EXPECT_EQ(sa, sb);
  // Noise and grid offsets differ too.
  const SynthCapture c = make(4000, 3);
  EXPECT_FALSE(frame_of(a, 0).mesh.positions == frame_of(c, 0).mesh.positions);
}

TEST(Synth, EveryFrameIsRemeshed) {
  // Even in a hold the connectivity and vertex count change from frame to frame.
  const SynthCapture c = make(5000);
  const SynthSegment& stand = first_segment(c, "stand");
  ASSERT_TRUE(stand.hold);
  int differing_counts = 0;
  SynthFrame prev = frame_of(c, stand.first + 20);
  for (std::uint32_t f = stand.first + 21; f <= stand.first + 26; ++f) {
    SynthFrame cur = frame_of(c, f);
    differing_counts += cur.mesh.vertex_count() != prev.mesh.vertex_count();
    EXPECT_FALSE(cur.mesh.triangles == prev.mesh.triangles) << f;
    prev = std::move(cur);
  }
  EXPECT_GE(differing_counts, 5);
}

TEST(Synth, StandingBodyIsHumanSized) {
  const SynthCapture c = make(30000);
  const SynthFrame fr = frame_of(c, 10);
  EXPECT_EQ(fr.label, "stand");
  const Bounds b = bounding_box(fr.mesh);
  const Vec3f e = b.extent();
  EXPECT_GE(e.y(), 1.6f);
  EXPECT_LE(e.y(), 1.8f);
  EXPECT_NEAR(b.min.y(), 0.0f, 0.01f);  // feet on the floor
  EXPECT_LT(e.x(), 0.8f);
  EXPECT_LT(e.z(), 0.5f);
  // About the requested size (+-25 %).
  EXPECT_GE(fr.mesh.triangle_count(), 22500u);
  EXPECT_LE(fr.mesh.triangle_count(), 37500u);
  const MeshTopology t = analyse_topology(fr.mesh);
  EXPECT_TRUE(t.closed_manifold());
  EXPECT_EQ(t.components.size(), 1u);
  EXPECT_EQ(t.total_genus(), 0);
}

TEST(Synth, TopologyChangesWithThePose) {
  const SynthCapture c = make(30000);
  auto topo_at = [&](const std::string& action) {
    const SynthSegment& s = first_segment(c, action);
    const SynthFrame fr = frame_of(c, (s.first + s.last) / 2);
    EXPECT_EQ(fr.label, action);
    const MeshTopology t = analyse_topology(fr.mesh);
    EXPECT_TRUE(t.closed_manifold()) << action;
    return t;
  };
  // Hands on hips: each arm closes a loop with the torso.
  EXPECT_GE(topo_at("hands_on_hips").total_genus(), 1);
  // Hands joined over the head: one loop.
  EXPECT_GE(topo_at("hands_joined").total_genus(), 1);
  // The ball leaves the hand: a second component for some frames, one when it is held.
  const SynthSegment& ball = first_segment(c, "ball");
  int two = 0, one = 0;
  for (std::uint32_t f = ball.first; f <= ball.last; f += 3) {
    const MeshTopology t = analyse_topology(frame_of(c, f).mesh);
    EXPECT_TRUE(t.closed_manifold()) << f;
    two += t.components.size() == 2;
    one += t.components.size() == 1;
  }
  EXPECT_GE(two, 2);
  EXPECT_GE(one, 2);
}

TEST(Synth, UvsAreValidAndInsideTheAtlas) {
  const SynthCapture c = make(6000);
  for (std::uint32_t f : {5u, 380u, 640u}) {
    const SynthFrame fr = frame_of(c, f);
    const Mesh& m = fr.mesh;
    auto v = validate_mesh(m, "synth");
    ASSERT_TRUE(v.ok()) << v.status().to_string();
    ASSERT_TRUE(m.has_uvs());
    ASSERT_EQ(m.uv_triangles.size(), m.triangles.size());
    for (const Vec2f& uv : m.uvs) {
      ASSERT_TRUE(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1);
    }
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_EQ(m.materials[0].texture, "texture.png");
    ASSERT_EQ(m.submeshes.size(), 1u);
    EXPECT_EQ(m.submeshes[0].triangle_count, m.triangles.size());
    // Per-corner UVs: seams split vertices, so there are more UVs than vertices.
    EXPECT_GT(m.uvs.size(), m.positions.size());
  }
  auto atlas = c.atlas(FrameIndex(0));
  ASSERT_TRUE(atlas.ok());
  EXPECT_EQ(atlas->width, 1024);
  EXPECT_EQ(atlas->height, 1024);
  EXPECT_EQ(atlas->channels, 3);
  auto again = c.atlas(FrameIndex(700));
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(atlas->pixels == again->pixels);  // one atlas for the capture
}

TEST(Synth, PerFrameAtlasDiffersPerFrame) {
  SynthOptions o;
  o.triangles = 3000;
  o.frames = 10;
  o.per_frame_atlas = true;
  auto c = SynthCapture::create(o);
  ASSERT_TRUE(c.ok());
  auto a0 = c->atlas(FrameIndex(0)), a1 = c->atlas(FrameIndex(1));
  ASSERT_TRUE(a0.ok() && a1.ok());
  EXPECT_FALSE(a0->pixels == a1->pixels);
  auto f0 = c->frame(FrameIndex(0)), f1 = c->frame(FrameIndex(1));
  ASSERT_TRUE(f0.ok() && f1.ok());
  EXPECT_EQ(f0->mesh.materials[0].texture, "texture_00000.png");
  EXPECT_EQ(f1->mesh.materials[0].texture, "texture_00001.png");
  EXPECT_NE(f0->mesh.materials[0].name, f1->mesh.materials[0].name);
  // Same geometry, other layout and tint: the colour under each triangle follows the body.
  // Compare with the shared atlas of the same frame (correlation of the red channel).
  o.per_frame_atlas = false;
  auto shared = SynthCapture::create(o);
  ASSERT_TRUE(shared.ok());
  auto s0 = shared->frame(FrameIndex(0));
  auto sa = shared->atlas(FrameIndex(0));
  ASSERT_TRUE(s0.ok() && sa.ok());
  ASSERT_TRUE(s0->mesh.triangles == f0->mesh.triangles);
  auto red = [](const Image& img, const Mesh& m, std::size_t t) {
    Vec2f centre = Vec2f::Zero();
    for (std::uint32_t i : m.uv_triangles[t]) centre += m.uvs[i] / 3.0f;
    const int x = std::clamp(int(centre.x() * float(img.width)), 0, img.width - 1);
    const int y = std::clamp(int((1 - centre.y()) * float(img.height)), 0, img.height - 1);
    return double(img.pixels[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3]);
  };
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const std::size_t n = f0->mesh.triangles.size();
  for (std::size_t t = 0; t < n; ++t) {
    const double x = red(*sa, s0->mesh, t), y = red(*a0, f0->mesh, t);
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
  }
  const double cov = sxy / double(n) - sx * sy / double(n * n);
  const double vx = sxx / double(n) - sx * sx / double(n * n);
  const double vy = syy / double(n) - sy * sy / double(n * n);
  EXPECT_GT(cov / std::sqrt(vx * vy), 0.9);
}

TEST(Synth, BadOptionsAreRejected) {
  SynthOptions o;
  o.frames = 0;
  EXPECT_EQ(SynthCapture::create(o).status().code(), StatusCode::kInvalidArgument);
  o.frames = 1'000'001;
  EXPECT_EQ(SynthCapture::create(o).status().code(), StatusCode::kInvalidArgument);
  o.frames = 10;
  o.triangles = 499;
  EXPECT_EQ(SynthCapture::create(o).status().code(), StatusCode::kInvalidArgument);
  o.triangles = 2'000'001;
  EXPECT_EQ(SynthCapture::create(o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace t3dv
