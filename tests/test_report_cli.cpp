// `t3dv report` end to end on a small encoded synth capture: the page is one self-contained
// document with the expected figures (inline SVGs, data-URI PNGs, nothing fetched), with and
// without --reference and with sampling; the embedded thumbnails and heat map decode; bad input
// (missing or corrupt file, missing reference, frame-count mismatch, unwritable output,
// Graphviz missing) fails with exit 1, a message naming the file, and no output file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>

#include "report_test_util.h"
#include "t3dv/io.h"

namespace t3dv::test {
namespace {

std::uint32_t keyframe_count(const fs::path& file) {
  const ToolRun r = run_tool("info --json \"" + file.string() + "\"");
  EXPECT_EQ(r.status, 0) << r.err;
  return nlohmann::json::parse(r.out)["keyframe_count"].get<std::uint32_t>();
}

std::vector<std::uint8_t> unbase64(const std::string& s) {
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      break;  // '=' padding
    acc = (acc << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(std::uint8_t(acc >> bits));
    }
  }
  return out;
}

/// The images embedded in a page, in order.
std::vector<Image> embedded_images(const std::string& html) {
  std::vector<Image> images;
  const std::string key = "src=\"data:image/png;base64,";
  for (std::size_t p = html.find(key); p != std::string::npos; p = html.find(key, p + 1)) {
    const std::size_t b = p + key.size();
    const std::size_t e = html.find('"', b);
    auto img = decode_image(unbase64(html.substr(b, e - b)));
    EXPECT_TRUE(img.ok()) << img.status().message();
    if (img.ok()) images.push_back(std::move(img).value());
  }
  return images;
}

// True when a src= or href= attribute (any case, optional spaces and quote) points at http:,
// https:, file: or a protocol-relative //. (Plain string scanning: GCC 12's <regex> trips
// -Wmaybe-uninitialized under the sanitizers.)
bool references_outside(const std::string& page) {
  std::string h(page);
  for (char& c : h) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string attr : {"src", "href"}) {
    for (std::size_t at = h.find(attr); at != std::string::npos; at = h.find(attr, at + 1)) {
      std::size_t k = at + attr.size();
      while (k < h.size() && std::isspace(static_cast<unsigned char>(h[k]))) ++k;
      if (k >= h.size() || h[k] != '=') continue;
      ++k;
      while (k < h.size() && std::isspace(static_cast<unsigned char>(h[k]))) ++k;
      if (k < h.size() && h[k] == '"') ++k;
      for (const char* bad : {"http:", "https:", "//", "file:"})
        if (h.compare(k, std::strlen(bad), bad) == 0) return true;
    }
  }
  return false;
}

/// Checks what every page must satisfy and returns it.
std::string check_page(const fs::path& page, std::size_t svgs, std::size_t imgs) {
  const std::string html = read_text(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_EQ(count_of(html, "<svg"), svgs);
  EXPECT_EQ(count_of(html, "</svg>"), svgs);
  EXPECT_EQ(count_of(html, "<img"), imgs);
  for (const char* tag : {"section", "figure", "table", "p", "text"}) {
    EXPECT_EQ(
        count_of(html, std::string("<") + tag + ">") + count_of(html, std::string("<") + tag + " "),
        count_of(html, std::string("</") + tag + ">"))
        << tag;  // every element closed
  }
  // Self-contained: every image inline, nothing to fetch.
  EXPECT_EQ(count_of(html, "<img"), count_of(html, "src=\"data:image/png;base64,"));
  EXPECT_TRUE(references_outside("<p><img SRC = \"HTTPS://x/y.png\"></p>"));  // the check works
  EXPECT_TRUE(references_outside("<a href=//cdn/x>"));
  EXPECT_FALSE(references_outside("<img src=\"data:image/png;base64,AAAA\">"));
  EXPECT_FALSE(references_outside(html));
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  for (const char* id :
       {"timeline", "markov", "similarity", "keyframes", "frames", "skim", "chunks"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  }
  return html;
}

TEST(ReportCli, PageWithoutReferenceHasEveryFigureEmbedded) {
  const SmallEncoding& e = small_encoding();
  const fs::path out = report_temp_dir("noref") / "r.html";
  const ToolRun r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() + "\"");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::uint32_t keyframes = keyframe_count(e.file);
  ASSERT_GE(keyframes, 1u);
  // SVGs: timeline, Markov graph, bytes plot, skim bands, chunk bars. Images: the heat map and
  // one thumbnail per keyframe (at most 64).
  const std::string html = check_page(out, 5, 1 + std::min<std::uint32_t>(keyframes, 64));
  EXPECT_NE(html.find("class × class"), std::string::npos);
  EXPECT_EQ(html.find("PSNR per decoded frame"), std::string::npos);
  EXPECT_NE(html.find("KFRM"), std::string::npos);
  EXPECT_NE(html.find("stand"), std::string::npos);  // the stored labels
  const std::vector<Image> images = embedded_images(html);
  ASSERT_EQ(images.size(), 1 + std::min<std::uint32_t>(keyframes, 64));
  EXPECT_EQ(images[0].width, images[0].height);  // class × class
  for (std::size_t i = 1; i < images.size(); ++i) {
    ASSERT_EQ(images[i].width, 160);
    ASSERT_EQ(images[i].channels, 4);
    std::size_t opaque = 0, shades = 0;
    std::vector<bool> seen(1 << 15);
    for (std::size_t p = 0; p < images[i].pixels.size(); p += 4) {
      if (images[i].pixels[p + 3] == 0) continue;
      ++opaque;
      const std::uint8_t* c = &images[i].pixels[p];
      const std::size_t key = (c[0] >> 3) << 10 | (c[1] >> 3) << 5 | (c[2] >> 3);
      shades += !seen[key];
      seen[key] = true;
    }
    // A standing body fills a good part of its bbox's square and is textured and shaded.
    EXPECT_GT(opaque, 160u * 160u / 10) << i;
    EXPECT_LT(opaque, 160u * 160u * 6 / 10) << i;
    EXPECT_GT(shades, 50u) << i;
  }
}

TEST(ReportCli, PageWithReferenceAddsPsnrAndAFrameMatrix) {
  const SmallEncoding& e = small_encoding();
  const fs::path out = report_temp_dir("ref") / "r.html";
  const ToolRun r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() +
                             "\" --reference \"" + e.capture.string() + "\" -j 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::uint32_t keyframes = keyframe_count(e.file);
  const std::string html = check_page(out, 6, 1 + std::min<std::uint32_t>(keyframes, 64));
  EXPECT_NE(html.find("PSNR per decoded frame"), std::string::npos);
  EXPECT_NE(html.find("frames of the reference capture: 16 × 16"), std::string::npos);
  EXPECT_NE(html.find("Every frame."), std::string::npos);
  const std::size_t mean = html.find("Mean PSNR ");
  ASSERT_NE(mean, std::string::npos);
  EXPECT_GT(std::strtod(html.c_str() + mean + 10, nullptr), 35.0);
  EXPECT_EQ(embedded_images(html)[0].width, 16);
}

TEST(ReportCli, PlayerLinkOnlyWhenAsked) {
  const SmallEncoding& e = small_encoding();
  const fs::path dir = report_temp_dir("player");
  const fs::path out = dir / "r.html";
  ToolRun r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() +
                       "\" --player http://127.0.0.1:8080/index.html --max-thumbnails 0");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string html = read_text(out);
  const std::string rel = fs::relative(fs::absolute(e.file), fs::absolute(dir)).generic_string();
  EXPECT_NE(html.find("<a href=\"http://127.0.0.1:8080/index.html?src=" + rel + "\">"),
            std::string::npos)
      << rel;
  EXPECT_EQ(html.find("<script"), std::string::npos);  // still a script-free page
  // A URL that names its own src is kept as given (what `node web/serve.mjs` prints).
  r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() +
               "\" --player \"http://h/index.html?src=/data/a%20b.t3dv\" --max-thumbnails 0");
  ASSERT_EQ(r.status, 0) << r.err;
  html = read_text(out);
  EXPECT_NE(html.find("href=\"http://h/index.html?src=/data/a%20b.t3dv\""), std::string::npos);
  r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() + "\" --max-thumbnails 0");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(out).find("web player"), std::string::npos);
  r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() + "\" --player \"\"");
  EXPECT_EQ(r.status, 2) << r.err;
}

TEST(ReportCli, LongInputsAreSampledAndThePageSaysSo) {
  const SmallEncoding& e = small_encoding();
  const fs::path out = report_temp_dir("sampled") / "r.html";
  const ToolRun r = run_tool("report \"" + e.file.string() + "\" -o \"" + out.string() +
                             "\" --reference \"" + e.capture.string() +
                             "\" --max-psnr-frames 5 --max-matrix 8 --max-thumbnails 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  const std::string html =
      check_page(out, 6, 1 + std::min<std::uint32_t>(keyframe_count(e.file), 2));
  EXPECT_NE(html.find("5 of 16 frames, sampled evenly"), std::string::npos);
  EXPECT_NE(html.find("8 × 8 sampled evenly from 16"), std::string::npos);
  EXPECT_EQ(embedded_images(html)[0].width, 8);
}

void expect_failure(const ToolRun& r, const fs::path& out, const std::string& names) {
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // No temporary file left beside the output either.
  if (fs::is_directory(out.parent_path())) {
    for (const auto& f : fs::directory_iterator(out.parent_path())) ADD_FAILURE() << f.path();
  }
}

TEST(ReportCli, BadInputFailsWithTheFileNamedAndNoOutput) {
  const SmallEncoding& e = small_encoding();
  const fs::path d = report_temp_dir("bad");
  const fs::path out = d / "out" / "r.html";
  fs::create_directories(out.parent_path());
  const std::string o = " -o \"" + out.string() + "\"";

  const fs::path missing = d / "missing.t3dv";
  expect_failure(run_tool("report \"" + missing.string() + "\"" + o), out, missing.string());

  // A copy with a damaged byte in the middle (a checksum fails) and a truncated copy.
  auto bytes = read_text(e.file);
  const fs::path corrupt = d / "corrupt.t3dv";
  std::string damaged = bytes;
  damaged[damaged.size() / 2] ^= 0x5a;
  std::ofstream(corrupt, std::ios::binary) << damaged;
  expect_failure(run_tool("report \"" + corrupt.string() + "\"" + o), out, corrupt.string());
  const fs::path truncated = d / "truncated.t3dv";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  expect_failure(run_tool("report \"" + truncated.string() + "\"" + o), out, truncated.string());

  const std::string in = "report \"" + e.file.string() + "\"" + o;
  const fs::path no_capture = d / "no_such_capture";
  expect_failure(run_tool(in + " --reference \"" + no_capture.string() + "\""), out,
                 no_capture.string());

  // A reference with fewer frames: a list file naming the first 10 frames.
  const fs::path list = d / "ten.txt";
  {
    std::ofstream l(list);
    for (int i = 0; i < 10; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.obj", i);
      l << (e.capture / name).string() << "\n";
    }
  }
  const ToolRun mismatch = run_tool(in + " --reference \"" + list.string() + "\"");
  expect_failure(mismatch, out, list.string());
  EXPECT_NE(mismatch.err.find("10 frames"), std::string::npos) << mismatch.err;

  const fs::path nodir = d / "no_such_dir" / "r.html";
  const ToolRun unwritable =
      run_tool("report \"" + e.file.string() + "\" -o \"" + nodir.string() + "\"");
  EXPECT_EQ(unwritable.status, 1);
  EXPECT_NE(unwritable.err.find(nodir.string()), std::string::npos) << unwritable.err;
  EXPECT_FALSE(fs::exists(nodir.parent_path()));

  // Graphviz missing from PATH: a clear message, no page.
  const ToolRun nodot = run_tool(in, "env PATH=/nonexistent");
  expect_failure(nodot, out, "graphviz");

  // Usage errors are exit 2.
  EXPECT_EQ(run_tool("report \"" + e.file.string() + "\"").status, 2);
  EXPECT_EQ(run_tool(in + " --max-matrix 1").status, 2);
}

}  // namespace
}  // namespace t3dv::test
