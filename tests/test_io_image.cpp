// Texture images through OpenImageIO: PNG exact, JPEG approximate, limits, memory round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_io_util.h"

namespace t3dv::test {
namespace {

Image gradient(int w, int h, int channels) {
  Image img;
  img.width = w;
  img.height = h;
  img.channels = channels;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < channels; ++c) {
        img.pixels.push_back(std::uint8_t(x * 120 / (w - 1) + y * 60 / (h - 1) + c * 25));
      }
    }
  }
  return img;
}

TEST(ImageIo, PngRoundTripIsExact) {
  TempDir dir;
  for (int ch : {1, 2, 3, 4}) {
    Image img = gradient(33, 17, ch);
    std::mt19937 rng{static_cast<unsigned>(ch)};
    for (auto& p : img.pixels) p = std::uint8_t(p ^ (rng() & 7));  // noise: exactness matters
    ASSERT_TRUE(write_image(img, dir.file("a.png")).ok());
    auto r = read_image(dir.file("a.png"));
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(r->width, 33);
    EXPECT_EQ(r->height, 17);
    EXPECT_EQ(r->channels, ch);
    EXPECT_EQ(r->pixels, img.pixels);
    auto info = read_image_info(dir.file("a.png"));
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->width, 33);
    EXPECT_EQ(info->channels, ch);
    // In memory as well.
    auto bytes = encode_image(img, "png");
    ASSERT_TRUE(bytes.ok());
    auto d = decode_image(*bytes);
    ASSERT_TRUE(d.ok()) << d.status().to_string();
    EXPECT_EQ(d->pixels, img.pixels);
  }
}

TEST(ImageIo, JpegRoundTripIsClose) {
  TempDir dir;
  const Image img = gradient(64, 48, 3);
  ASSERT_TRUE(write_image(img, dir.file("a.jpg")).ok());
  auto r = read_image(dir.file("a.jpg"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->pixels.size(), img.pixels.size());
  double se = 0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    const double d = double(r->pixels[i]) - double(img.pixels[i]);
    se += d * d;
  }
  const double rmse = std::sqrt(se / double(img.pixels.size()));
  EXPECT_LT(rmse, 4.0);
  EXPECT_GT(rmse, 0.0);  // it really is lossy, so this is the JPEG path
  // Alpha is dropped for JPEG.
  auto bytes = encode_image(gradient(16, 16, 4), "jpeg");
  ASSERT_TRUE(bytes.ok());
  auto d = decode_image(*bytes);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->channels, 3);
}

TEST(ImageIo, LimitsAndErrors) {
  TempDir dir;
  ASSERT_TRUE(write_image(gradient(40, 20, 3), dir.file("big.png")).ok());
  ImageReadLimits lim;
  lim.max_dimension = 39;
  auto r = read_image(dir.file("big.png"), lim);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  EXPECT_EQ(read_image(dir.file("none.png")).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(write_image(gradient(4, 4, 3), dir.file("a.gif")).code(), StatusCode::kInvalidArgument);
  Image bad = gradient(4, 4, 3);
  bad.pixels.pop_back();
  EXPECT_EQ(write_image(bad, dir.file("bad.png")).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.png")));
  EXPECT_EQ(encode_image(gradient(4, 4, 3), "bmp").status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(decode_image({}).ok());
}

}  // namespace
}  // namespace t3dv::test
