// Slow sweep: every 5th frame of the default capture at the default size is a closed
// 2-manifold, and the capture shows the topology changes it promises.
#include <gtest/gtest.h>

#include "t3dv/internal/synth.h"

namespace t3dv {
namespace {

TEST(SynthSweep, DefaultCaptureIsClosedManifoldWithVaryingTopology) {
  auto c = SynthCapture::create(SynthOptions{});
  ASSERT_TRUE(c.ok());
  int genus_frames = 0, two_component_frames = 0;
  std::size_t prev_vertices = 0;
  int same_count = 0;
  for (std::uint32_t f = 0; f < c->frame_count(); f += 5) {
    auto fr = c->frame(FrameIndex(f));
    ASSERT_TRUE(fr.ok());
    const MeshTopology t = analyse_topology(fr->mesh);
    ASSERT_TRUE(t.closed_manifold()) << "frame " << f;
    EXPECT_GE(fr->mesh.triangle_count(), 22500u) << f;
    EXPECT_LE(fr->mesh.triangle_count(), 37500u) << f;
    genus_frames += t.total_genus() > 0;
    two_component_frames += t.components.size() == 2;
    same_count += fr->mesh.vertex_count() == prev_vertices;
    prev_vertices = fr->mesh.vertex_count();
  }
  EXPECT_GE(genus_frames, 10);
  EXPECT_GE(two_component_frames, 3);
  EXPECT_LE(same_count, 3);
}

}  // namespace
}  // namespace t3dv
