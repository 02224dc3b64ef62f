// The report's software rasteriser (tools/report/raster.h) and its HTML/SVG helpers: a cube
// seen from the front covers exactly the fitted square with one flat shade, the z-buffer keeps
// the nearest surface whatever the draw order, textures are looked up the right way up, a
// sphere covers π/4 of its square, bad input is refused; base64, escaping, ticks and colours.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "report/html.h"
#include "report/raster.h"
#include "report/svg_plot.h"
#include "shapes.h"

namespace t3dv::report {
namespace {

const std::uint8_t* px(const Image& img, int x, int y) {
  return &img.pixels[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4];
}

TEST(ReportRaster, CubeFrontViewCoversTheFittedSquareWithOneShade) {
  const Mesh cube = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 1));
  RasterOptions o;  // 160 × 160, margin 5 %: the 2 × 2 front face maps to 144 × 144 pixels
  RasterStats st;
  auto img = render_front_view(cube, {}, o, &st);
  ASSERT_TRUE(img.ok()) << img.status().message();
  ASSERT_EQ(img->width, 160);
  ASSERT_EQ(img->channels, 4);
  EXPECT_NEAR(double(st.covered_pixels), 144.0 * 144.0, 2 * 144.0);
  // Front face normal (0,0,1): shade = ambient + (1 − ambient)·|n·l|.
  const Vec3f l = Vec3f(o.light[0], o.light[1], o.light[2]).normalized();
  const float shade = o.ambient + (1 - o.ambient) * std::fabs(l.z());
  std::size_t opaque = 0;
  for (int y = 0; y < 160; ++y) {
    for (int x = 0; x < 160; ++x) {
      const std::uint8_t* p = px(*img, x, y);
      const bool inside = x >= 9 && x < 151 && y >= 9 && y < 151;
      const bool outside = x < 7 || x >= 153 || y < 7 || y >= 153;
      if (inside) {
        EXPECT_EQ(p[3], 255) << x << "," << y;
        EXPECT_NEAR(p[0], o.base_color[0] * shade, 1.0);
        EXPECT_NEAR(p[2], o.base_color[2] * shade, 1.0);
      }
      if (outside) {
        EXPECT_EQ(p[3], 0) << x << "," << y;
      }
      opaque += p[3] == 255;
    }
  }
  EXPECT_NEAR(double(opaque), 144.0 * 144.0, 2 * 144.0);
}

TEST(ReportRaster, ZBufferKeepsTheNearestSurfaceInAnyDrawOrder) {
  Mesh back = test::make_box(Vec3f(-1, -1, -1), Vec3f(1, 1, 0));
  Mesh front = test::make_box(Vec3f(-0.3f, -0.3f, 0.5f), Vec3f(0.3f, 0.3f, 1));
  for (bool front_first : {false, true}) {
    Mesh m = front_first ? front : back;
    test::append_mesh(m, front_first ? back : front);
    const std::uint32_t half = std::uint32_t(m.triangles.size() / 2);
    m.materials = {{"first", "", Vec3f(1, 0, 0)}, {"second", "", Vec3f(0, 0, 1)}};
    m.submeshes = {{0, half, MaterialIndex(0)}, {half, half, MaterialIndex(1)}};
    RasterOptions o;
    o.base_color = {255, 255, 255};
    auto img = render_front_view(m, {}, o);
    ASSERT_TRUE(img.ok());
    const std::uint8_t* centre = px(*img, 80, 80);
    const std::uint8_t* corner = px(*img, 20, 20);
    // The front box's material is red when drawn first, blue when second.
    EXPECT_EQ(centre[0] > centre[2], front_first) << front_first;
    EXPECT_EQ(corner[0] > corner[2], !front_first) << front_first;
  }
}

TEST(ReportRaster, TextureIsSampledThroughUvsWithVZeroAtTheBottom) {
  // A unit quad facing +z with UVs = xy, and a 2 × 2 texture: top row red, green; bottom row
  // blue, white (rows are stored top to bottom). The quad maps to pixels 8..152, so pixels 44
  // and 116 are at u, v = 1/4 and 3/4: texel centres.
  Mesh q;
  q.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  q.triangles = {{0, 1, 2}, {0, 2, 3}};
  q.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  q.uv_triangles = q.triangles;
  q.materials = {{"tex", "t.png", Vec3f(1, 1, 1)}};
  q.submeshes = {{0, 2, MaterialIndex(0)}};
  Image tex;
  tex.width = tex.height = 2;
  tex.channels = 3;
  tex.pixels = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  RasterOptions o;
  o.ambient = 1.0f;  // no shading: the texture's colours exactly
  auto img = render_front_view(q, {&tex}, o);
  ASSERT_TRUE(img.ok());
  auto near = [](const std::uint8_t* p, int r, int g, int b) {
    return std::abs(p[0] - r) < 40 && std::abs(p[1] - g) < 40 && std::abs(p[2] - b) < 40;
  };
  EXPECT_TRUE(near(px(*img, 44, 44), 255, 0, 0));        // top left
  EXPECT_TRUE(near(px(*img, 116, 44), 0, 255, 0));       // top right
  EXPECT_TRUE(near(px(*img, 44, 116), 0, 0, 255));       // bottom left
  EXPECT_TRUE(near(px(*img, 116, 116), 255, 255, 255));  // bottom right
}

TEST(ReportRaster, SphereCoversPiOverFourOfItsSquare) {
  const Mesh s = test::make_sphere(48, 96, 1.0f);
  RasterStats st;
  auto img = render_front_view(s, {}, {}, &st);
  ASSERT_TRUE(img.ok());
  const double expected = 3.14159265 / 4 * 144.0 * 144.0;
  EXPECT_NEAR(double(st.covered_pixels), expected, 0.03 * expected);
}

TEST(ReportRaster, EmptyMeshGivesTheBackgroundAndBadInputIsRefused) {
  RasterOptions o;
  o.background = {255, 255, 255, 255};
  RasterStats st;
  auto img = render_front_view(Mesh{}, {}, o, &st);
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(st.covered_pixels, 0u);
  for (std::uint8_t v : img->pixels) ASSERT_EQ(v, 255);

  Mesh bad = test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1));
  bad.triangles[3][1] = 99;
  EXPECT_EQ(render_front_view(bad, {}).status().code(), StatusCode::kInvalidArgument);
  RasterOptions big;
  big.width = 5000;
  EXPECT_FALSE(render_front_view(test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1)), {}, big).ok());
  Image broken;
  broken.width = broken.height = 4;
  broken.channels = 3;
  EXPECT_FALSE(render_front_view(test::make_box(Vec3f(0, 0, 0), Vec3f(1, 1, 1)), {&broken}).ok());
}

TEST(ReportHtml, Base64EscapingTicksAndColours) {
  auto b64 = [](const std::string& s) {
    return base64(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(html_escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  EXPECT_EQ(nice_ticks(0, 100, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(nice_ticks(0.3, 2.9, 5), (std::vector<double>{0.5, 1, 1.5, 2, 2.5}));
  std::set<std::string> colours;
  for (std::uint32_t c = 0; c < 12; ++c) {
    const std::string col = class_color(c);
    ASSERT_EQ(col.size(), 7u);
    EXPECT_EQ(col[0], '#');
    EXPECT_EQ(col, class_color(c));  // stable
    colours.insert(col);
  }
  EXPECT_EQ(colours.size(), 12u);
  EXPECT_EQ(label_color("walk"), label_color("walk"));
  EXPECT_NE(label_color("walk"), label_color("stand"));
}

TEST(ReportSvg, PlotsAreSingleSvgElementsWithEscapedText) {
  LineSeries s{"a<b", "#123456", {0, 1, 2}, {1, NAN, 3}, true};
  PlotOptions po;
  po.x_label = "frame";
  po.y_label = "bytes & more";
  const std::string svg = line_plot({s}, po);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(svg.find("<svg", 1), std::string::npos);
  EXPECT_NE(svg.find("bytes &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  const std::string bars = horizontal_bars({{"KFRM", 10, "#000", "10 B"}}, "bytes");
  EXPECT_NE(bars.find("KFRM"), std::string::npos);
  const std::string bands =
      band_chart({{"class", {{0, 4, "#f00", "tip", "0"}}}}, 10, 25.0, {{"#f00", "class 0"}});
  EXPECT_NE(bands.find("<title>tip</title>"), std::string::npos);
}

}  // namespace
}  // namespace t3dv::report
