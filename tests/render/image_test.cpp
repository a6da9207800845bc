#include <gtest/gtest.h>

#include "lamina/core/error.hpp"
#include "lamina/io/image.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/rasterizer.hpp"
#include "support/test_support.hpp"

namespace lamina::render {
namespace {

TEST(Image, PngRoundTripKeepsEveryByte) {
  Image img(7, 5);
  for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<std::uint8_t>(i * 37);
  const auto path = test::fresh_dir("image_png") / "a.png";
  write_png(path, img);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.rgb, img.rgb);
  // Same pixels, same bytes: the encoder has no timestamps or other varying state.
  EXPECT_EQ(encode_png(img), encode_png(back));
}

TEST(Image, ReadingAMissingOrBadFileThrowsTypedErrors) {
  const auto dir = test::fresh_dir("image_bad");
  try {
    read_png(dir / "absent.png");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
  }
  std::FILE* f = std::fopen((dir / "bad.png").c_str(), "wb");
  std::fputs("not a png", f);
  std::fclose(f);
  try {
    read_png(dir / "bad.png");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
  }
}

TEST(Color, HexAndSrgbConversionsAgree) {
  Color c;
  ASSERT_TRUE(parse_hex_color("#ff8000", c));
  EXPECT_FLOAT_EQ(c[0], 1.0f);
  EXPECT_NEAR(c[1], srgb_to_linear(128 / 255.0f), 1e-6);
  EXPECT_EQ(c[2], 0.0f);
  EXPECT_EQ(linear_to_srgb8(c[1]), 128);
  EXPECT_FALSE(parse_hex_color("ff8000", c));
  EXPECT_FALSE(parse_hex_color("#ff80zz", c));
}

/// Counts pixels that are exactly `value` in channel 0.
int count(const Image& img, std::uint8_t value) {
  int n = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) n += img.rgb[i] == value;
  return n;
}

TEST(Rasterizer, AnAxisAlignedSquareCoversExactlyItsPixels) {
  // Two triangles covering [2, 6]×[1, 4]: 12 full pixels, no seam and no overlap.
  Rasterizer r(10, 8, 3, Color::Zero());
  r.fill_triangle({2, 1, 0}, {6, 1, 0}, {6, 4, 0}, Color::Ones());
  r.fill_triangle({2, 1, 0}, {6, 4, 0}, {2, 4, 0}, Color::Ones());
  const Image img = r.resolve();
  EXPECT_EQ(count(img, 255), 12);
  EXPECT_EQ(count(img, 0), 80 - 12);
}

TEST(Rasterizer, HalfCoveredPixelsAreAntiAliased) {
  // A triangle whose hypotenuse cuts pixels diagonally: those pixels are partial grey.
  Rasterizer r(8, 8, 4, Color::Zero());
  r.fill_triangle({0, 0, 0}, {8, 0, 0}, {0, 8, 0}, Color::Ones());
  const Image img = r.resolve();
  int partial = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) partial += img.rgb[i] > 0 && img.rgb[i] < 255;
  EXPECT_GE(partial, 7);
}

TEST(Rasterizer, DepthTestKeepsTheNearerSurfaceInEitherOrder) {
  for (int order = 0; order < 2; ++order) {
    Rasterizer r(4, 4, 1, Color::Zero());
    const Color red(1, 0, 0), blue(0, 0, 1);
    // w = 1/depth: the red square is at depth 1 (w = 1), the blue one at depth 2.
    auto square = [&](double w, const Color& c) {
      r.fill_triangle({0, 0, w}, {4, 0, w}, {4, 4, w}, c, Depth::Test);
      r.fill_triangle({0, 0, w}, {4, 4, w}, {0, 4, w}, c, Depth::Test);
    };
    if (order == 0) {
      square(1.0, red);
      square(0.5, blue);
    } else {
      square(0.5, blue);
      square(1.0, red);
    }
    const Image img = r.resolve();
    EXPECT_EQ(count(img, 255), 16) << "order " << order;
  }
}

TEST(Rasterizer, BiasedLinesShowOnTheirSurfaceButNotThroughANearerOne) {
  Rasterizer r(20, 20, 2, Color::Zero());
  r.fill_triangle({0, 0, 1}, {20, 0, 1}, {20, 20, 1}, Color(0, 0, 1), Depth::Test);
  r.fill_triangle({0, 0, 1}, {20, 20, 1}, {0, 20, 1}, Color(0, 0, 1), Depth::Test);
  r.draw_line({2, 5, 1}, {18, 5, 1}, 2, Color(1, 0, 0), Depth::Test, 1e-3);        // on it
  r.draw_line({2, 15, 0.5}, {18, 15, 0.5}, 2, Color(1, 0, 0), Depth::Test, 1e-3);  // behind
  const Image img = r.resolve();
  EXPECT_EQ(img.at(10, 5)[0], 255);
  EXPECT_EQ(img.at(10, 15)[0], 0);
}

}  // namespace
}  // namespace lamina::render
