// `t3dv report` rendered by headless Chromium (Debian package chromium, installed by
// tools/setup.sh): the page with --reference is screenshotted at 1200 × 3000 and the
// screenshot must be far from blank (many distinct colours, a good share of non-white pixels).
// Chromium missing is a failure, not a skip: the test exists to check the page renders.
#include <gtest/gtest.h>

#include <set>

#include "report_test_util.h"
#include "t3dv/io.h"

namespace t3dv::test {
namespace {

TEST(ReportRender, HeadlessChromiumScreenshotIsNotBlank) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed (tools/setup.sh installs the Debian package chromium)";
  const SmallEncoding& e = small_encoding();
  const fs::path d = report_temp_dir("render");
  const fs::path page = d / "report.html";
  const ToolRun r = run_tool("report \"" + e.file.string() + "\" -o \"" + page.string() +
                             "\" --reference \"" + e.capture.string() + "\" -j 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path shot = d / "shot.png";
  // --no-sandbox: CI runs as root; a private profile so parallel runs do not share one.
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu "
      "--hide-scrollbars --no-first-run --user-data-dir=\"" +
      (d / "profile").string() + "\" --screenshot=\"" + shot.string() +
      "\" --window-size=1200,3000 \"file://" + page.string() + "\" >\"" +
      (d / "chromium.log").string() + "\" 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_EQ(st, 0) << "chromium failed:\n" << read_text(d / "chromium.log");
  auto img = read_image(shot.string());
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->width, 1200);
  EXPECT_EQ(img->height, 3000);
  ASSERT_GE(img->channels, 3);
  std::set<std::uint32_t> colours;
  std::size_t non_white = 0;
  const std::size_t n = std::size_t(img->width) * std::size_t(img->height);
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint8_t* c = &img->pixels[p * std::size_t(img->channels)];
    colours.insert(std::uint32_t(c[0]) << 16 | std::uint32_t(c[1]) << 8 | c[2]);
    // The page background is #fafafa; count pixels clearly darker or coloured.
    non_white += c[0] < 235 || c[1] < 235 || c[2] < 235;
  }
  // Thumbnails, heat map and graph give thousands of colours; a blank or text-only page has few.
  EXPECT_GT(colours.size(), 2000u);
  EXPECT_GT(double(non_white) / double(n), 0.10);
}

}  // namespace
}  // namespace t3dv::test
