#include "bcm/core/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kRed{255, 0, 0};

int CountColor(const Image& image, Rgb color) {
  int count = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) count += image.At(x, y) == color;
  }
  return count;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Image, ConstructsFilledImage) {
  const Image image(4, 3, Rgb{1, 2, 3});
  EXPECT_EQ(image.width(), 4);
  EXPECT_EQ(image.height(), 3);
  EXPECT_FALSE(image.empty());
  EXPECT_EQ(image.data().size(), 36u);
  EXPECT_EQ(CountColor(image, Rgb{1, 2, 3}), 12);
  EXPECT_TRUE(Image().empty());
  EXPECT_EQ(Image(2, 2).At(1, 1), kWhite);  // the default fill
}

TEST(Image, RejectsBadSizes) {
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{0, 1}, {1, 0}, {-1, 5}, {5, -1}, {32769, 1}, {1, 32769}}) {
    try {
      Image image(w, h);
      ADD_FAILURE() << w << " x " << h << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(w) + " x " + std::to_string(h)),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(Image, AtOutsideThrowsSetOutsideIsClipped) {
  Image image(3, 2, kWhite);
  EXPECT_THROW(image.At(3, 0), InputError);
  EXPECT_THROW(image.At(0, 2), InputError);
  EXPECT_THROW(image.At(-1, 0), InputError);
  const Image before = image;
  image.Set(-1, 0, kRed);
  image.Set(3, 1, kRed);
  image.Set(0, 2, kRed);
  image.Set(0, -1, kRed);
  EXPECT_EQ(image, before);
  image.Set(2, 1, kRed);
  EXPECT_EQ(image.At(2, 1), kRed);
  EXPECT_EQ(CountColor(image, kRed), 1);
  // Row-major RGB bytes.
  EXPECT_EQ(image.data()[(1 * 3 + 2) * 3 + 0], 255);
  EXPECT_EQ(image.data()[(1 * 3 + 2) * 3 + 1], 0);
}

TEST(Image, BlendMixesAndRejectsBadAlpha) {
  Image image(2, 1, kWhite);
  image.Blend(0, 0, kBlack, 0.5);
  EXPECT_EQ(image.At(0, 0), (Rgb{128, 128, 128}));  // 127.5 rounded
  image.Blend(1, 0, kRed, 0.0);
  EXPECT_EQ(image.At(1, 0), kWhite);
  image.Blend(1, 0, Rgb{10, 20, 30}, 1.0);
  EXPECT_EQ(image.At(1, 0), (Rgb{10, 20, 30}));
  image.Blend(5, 5, kRed, 0.5);  // clipped
  const Image before = image;
  EXPECT_THROW(image.Blend(0, 0, kRed, -0.1), InputError);
  EXPECT_THROW(image.Blend(0, 0, kRed, 1.5), InputError);
  EXPECT_THROW(image.Blend(0, 0, kRed, std::nan("")), InputError);
  EXPECT_EQ(image, before);
}

TEST(Image, FillRectIsInclusiveAndClipped) {
  Image image(10, 8, kWhite);
  image.FillRect(2, 3, 5, 4, kRed);
  EXPECT_EQ(CountColor(image, kRed), 4 * 2);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 10; ++x) {
      const bool inside = x >= 2 && x <= 5 && y >= 3 && y <= 4;
      EXPECT_EQ(image.At(x, y) == kRed, inside) << x << "," << y;
    }
  }
  Image swapped(10, 8, kWhite);
  swapped.FillRect(5, 4, 2, 3, kRed);  // corners in either order
  EXPECT_EQ(swapped, image);
  Image clipped(10, 8, kWhite);
  clipped.FillRect(-5, -5, 1, 1, kRed);
  EXPECT_EQ(CountColor(clipped, kRed), 4);
  clipped.FillRect(20, 20, 30, 30, kBlack);  // fully outside
  EXPECT_EQ(CountColor(clipped, kBlack), 0);
  clipped.FillRect(-1000000000, 7, 2000000000, 7, kBlack);
  EXPECT_EQ(CountColor(clipped, kBlack), 10);
}

TEST(Image, DrawRectDrawsInwardBorder) {
  Image image(10, 10, kWhite);
  image.DrawRect(1, 2, 6, 8, kRed);
  // Perimeter of a 6 x 7 rectangle.
  EXPECT_EQ(CountColor(image, kRed), 2 * 6 + 2 * 7 - 4);
  EXPECT_EQ(image.At(1, 2), kRed);
  EXPECT_EQ(image.At(6, 8), kRed);
  EXPECT_EQ(image.At(3, 2), kRed);
  EXPECT_EQ(image.At(1, 5), kRed);
  EXPECT_EQ(image.At(3, 5), kWhite);  // inside
  EXPECT_EQ(image.At(0, 2), kWhite);  // outside
  EXPECT_EQ(image.At(7, 8), kWhite);

  Image thick(10, 10, kWhite);
  thick.DrawRect(0, 0, 9, 9, kRed, 2);
  EXPECT_EQ(CountColor(thick, kRed), 100 - 36);
  EXPECT_EQ(thick.At(1, 1), kRed);
  EXPECT_EQ(thick.At(2, 2), kWhite);

  Image filled(10, 10, kWhite);
  filled.DrawRect(2, 2, 4, 4, kRed, 5);  // thicker than half: solid
  EXPECT_EQ(CountColor(filled, kRed), 9);

  const Image before = image;
  EXPECT_THROW(image.DrawRect(0, 0, 3, 3, kRed, 0), InputError);
  EXPECT_EQ(image, before);
}

TEST(Image, DrawLineColorsEndpointsAndMidpointOnly) {
  Image image(100, 60, kWhite);
  image.DrawLine({10, 10}, {90, 50}, kRed);
  EXPECT_EQ(image.At(10, 10), kRed);
  EXPECT_EQ(image.At(90, 50), kRed);
  EXPECT_EQ(image.At(50, 30), kRed);
  EXPECT_EQ(image.At(10, 50), kWhite);
  EXPECT_EQ(image.At(90, 10), kWhite);
  EXPECT_EQ(image.At(50, 20), kWhite);
  EXPECT_EQ(image.At(5, 5), kWhite);    // beyond an end
  EXPECT_EQ(image.At(95, 55), kWhite);  // beyond the other
  // Connected: each column from 10 to 90 has a pixel, and a thin line no
  // more than two.
  for (int x = 10; x <= 90; ++x) {
    int in_column = 0;
    for (int y = 0; y < 60; ++y) in_column += image.At(x, y) == kRed;
    EXPECT_GE(in_column, 1) << "column " << x;
    EXPECT_LE(in_column, 2) << "column " << x;
  }
}

TEST(Image, HorizontalLineIsExact) {
  Image image(20, 5, kWhite);
  image.DrawLine({3, 2}, {15, 2}, kRed);
  EXPECT_EQ(CountColor(image, kRed), 13);
  for (int x = 3; x <= 15; ++x) EXPECT_EQ(image.At(x, 2), kRed);
}

TEST(Image, ThickLineCoversItsWidth) {
  Image image(60, 60, kWhite);
  image.DrawLine({10, 30}, {50, 30}, kRed, 7.0);
  EXPECT_EQ(image.At(30, 27), kRed);  // 3 px off the axis, within 3.5
  EXPECT_EQ(image.At(30, 33), kRed);
  EXPECT_EQ(image.At(30, 26), kWhite);  // 4 px off
  EXPECT_EQ(image.At(30, 34), kWhite);
  EXPECT_EQ(image.At(7, 30), kRed);  // round cap: the brush is a disc
  EXPECT_EQ(image.At(7, 27), kWhite);
  EXPECT_EQ(image.At(6, 30), kWhite);
}

// The reference definition of DrawLine: every pixel centre within
// max(0.5, thickness / 2) of the segment, tested over the whole image.
Image BruteForceLine(int w, int h, Eigen::Vector2d a, Eigen::Vector2d b, double thickness) {
  const double radius = std::max(0.5, thickness / 2);
  Image image(w, h, kWhite);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d p(x, y);
      const Eigen::Vector2d ab = b - a;
      double t = ab.squaredNorm() > 0 ? (p - a).dot(ab) / ab.squaredNorm() : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      if ((a + t * ab - p).squaredNorm() <= radius * radius + 1e-9) image.Set(x, y, kRed);
    }
  }
  return image;
}

TEST(Image, LineMatchesDistanceDefinitionEverywhere) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> coordinate(-20.0, 80.0);
  std::uniform_real_distribution<double> thickness(0.2, 12.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d a(coordinate(random), coordinate(random));
    Eigen::Vector2d b(coordinate(random), coordinate(random));
    if (trial % 10 == 0) b.y() = a.y();  // horizontal
    if (trial % 10 == 1) b.x() = a.x();  // vertical
    if (trial % 10 == 2) b = a;          // a dot
    const double t = thickness(random);
    Image image(64, 48, kWhite);
    image.DrawLine(a, b, kRed, t);
    ASSERT_EQ(image, BruteForceLine(64, 48, a, b, t))
        << "a " << a.transpose() << " b " << b.transpose() << " thickness " << t;
  }
}

TEST(Image, LineOffImageIsClippedAndBadInputRejected) {
  Image image(10, 10, kWhite);
  image.DrawLine({-1e12, 5}, {1e12, 5}, kRed);
  EXPECT_EQ(CountColor(image, kRed), 10);
  image.DrawLine({100, 100}, {200, 300}, kBlack, 3.0);
  EXPECT_EQ(CountColor(image, kBlack), 0);
  const Image before = image;
  EXPECT_THROW(image.DrawLine({0, 0}, {std::nan(""), 3}, kBlack), InputError);
  EXPECT_THROW(image.DrawLine({0, 0}, {HUGE_VAL, 3}, kBlack), InputError);
  EXPECT_THROW(image.DrawLine({0, 0}, {3, 3}, kBlack, 0.0), InputError);
  EXPECT_THROW(image.DrawLine({0, 0}, {3, 3}, kBlack, -1.0), InputError);
  EXPECT_THROW(image.DrawPolyline({{0, 0}, {std::nan(""), 1}}, kBlack), InputError);
  EXPECT_EQ(image, before);
}

TEST(Image, PolylineDrawsSegmentsAndClosesOnRequest) {
  const std::vector<Eigen::Vector2d> square{{2, 2}, {12, 2}, {12, 12}, {2, 12}};
  Image open(15, 15, kWhite);
  open.DrawPolyline(square, kRed);
  EXPECT_EQ(open.At(7, 2), kRed);
  EXPECT_EQ(open.At(12, 7), kRed);
  EXPECT_EQ(open.At(7, 12), kRed);
  EXPECT_EQ(open.At(2, 7), kWhite);  // the closing edge is missing
  Image closed(15, 15, kWhite);
  closed.DrawPolyline(square, kRed, 1.0, true);
  EXPECT_EQ(closed.At(2, 7), kRed);
  EXPECT_EQ(CountColor(closed, kRed), 40);
  Image dot(5, 5, kWhite);
  dot.DrawPolyline({{2, 2}}, kRed);
  EXPECT_EQ(dot.At(2, 2), kRed);
  dot.DrawPolyline({}, kBlack);
  EXPECT_EQ(CountColor(dot, kBlack), 0);
}

TEST(Image, FillPolygonFillsInsideOnly) {
  Image image(40, 40, kWhite);
  // Pixel centres 5..14 x 5..14 lie in [5, 15) x [5, 15).
  image.FillPolygon({{5, 5}, {15, 5}, {15, 15}, {5, 15}}, kRed);
  EXPECT_EQ(CountColor(image, kRed), 100);
  EXPECT_EQ(image.At(5, 5), kRed);
  EXPECT_EQ(image.At(14, 14), kRed);
  EXPECT_EQ(image.At(15, 10), kWhite);

  Image triangle(40, 40, kWhite);
  triangle.FillPolygon({{0, 0}, {30, 0}, {0, 30}}, kRed);
  EXPECT_EQ(triangle.At(5, 5), kRed);
  EXPECT_EQ(triangle.At(14, 14), kRed);  // 28 < 30
  EXPECT_EQ(triangle.At(16, 16), kWhite);
  EXPECT_EQ(triangle.At(35, 2), kWhite);
  const int area = CountColor(triangle, kRed);
  EXPECT_NEAR(area, 450, 30);

  EXPECT_THROW(image.FillPolygon({{0, 0}, {1, 0}, {0, std::nan("")}}, kBlack), InputError);
  Image degenerate(5, 5, kWhite);
  degenerate.FillPolygon({{0, 0}, {4, 4}}, kRed);
  EXPECT_EQ(CountColor(degenerate, kRed), 0);
}

TEST(Image, FillPolygonUsesEvenOddRule) {
  // A pentagram: its central pentagon is inside two windings, so even-odd
  // leaves it empty while the five points are filled.
  std::vector<Eigen::Vector2d> star;
  for (int k = 0; k < 5; ++k) {
    const double angle = -M_PI / 2 + k * 4 * M_PI / 5;
    star.emplace_back(50 + 40 * std::cos(angle), 50 + 40 * std::sin(angle));
  }
  Image image(100, 100, kWhite);
  image.FillPolygon(star, kRed);
  EXPECT_EQ(image.At(50, 50), kWhite);  // centre
  EXPECT_EQ(image.At(50, 20), kRed);    // in the top point
  EXPECT_EQ(image.At(5, 5), kWhite);
}

TEST(Image, FillCircleAreaNearPiRSquared) {
  for (const double radius : {5.0, 20.0, 33.3}) {
    Image image(100, 100, kWhite);
    image.FillCircle({50.2, 49.7}, radius, kRed);
    const double area = CountColor(image, kRed);
    EXPECT_NEAR(area / (M_PI * radius * radius), 1.0, 0.05) << "radius " << radius;
    EXPECT_EQ(image.At(50, 50), kRed);
    EXPECT_EQ(image.At(50, static_cast<int>(50 + radius + 2)), kWhite);
  }
  Image image(10, 10, kWhite);
  const Image before = image;
  EXPECT_THROW(image.FillCircle({5, 5}, -1.0, kRed), InputError);
  EXPECT_THROW(image.FillCircle({5, 5}, std::nan(""), kRed), InputError);
  EXPECT_THROW(image.FillCircle({std::nan(""), 5}, 2.0, kRed), InputError);
  EXPECT_EQ(image, before);
}

TEST(Image, DrawCircleDrawsRing) {
  Image image(60, 60, kWhite);
  image.DrawCircle({30, 30}, 20, kRed, 3.0);
  EXPECT_EQ(image.At(50, 30), kRed);
  EXPECT_EQ(image.At(30, 10), kRed);
  EXPECT_EQ(image.At(30 + 14, 30 + 14), kRed);  // 19.8 from the centre
  EXPECT_EQ(image.At(30, 30), kWhite);
  EXPECT_EQ(image.At(30, 15), kWhite);
  EXPECT_EQ(image.At(55, 30), kWhite);
  const double ring = CountColor(image, kRed);
  EXPECT_NEAR(ring / (2 * M_PI * 20 * 3), 1.0, 0.1);
  EXPECT_THROW(image.DrawCircle({30, 30}, 20, kRed, 0.0), InputError);
}

// The box [x0, x0 + TextWidth) x [y0, y0 + 8 scale) holds every ink pixel.
void ExpectInkInsideBox(const Image& image, int x0, int y0, int width, int height) {
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.At(x, y) == kBlack) {
        EXPECT_TRUE(x >= x0 && x < x0 + width && y >= y0 && y < y0 + height)
            << "ink at " << x << "," << y;
      }
    }
  }
}

TEST(Image, DrawTextStaysInsideItsBox) {
  const std::string text = "Intel 910 scans: ok!";
  for (const int scale : {1, 3}) {
    Image image(200, 40, kWhite);
    image.DrawText({7, 5}, text, kBlack, scale);
    const int width = Image::TextWidth(text, scale);
    EXPECT_EQ(width, static_cast<int>(text.size()) * 6 * scale);
    ExpectInkInsideBox(image, 7, 5, width, 8 * scale);
    EXPECT_GT(CountColor(image, kBlack), 0);
  }
}

TEST(Image, DrawTextDiffersByStringAndScalesInk) {
  const auto render = [](std::string_view text, int scale) {
    Image image(80, 20, kWhite);
    image.DrawText({0, 0}, text, kBlack, scale);
    return image;
  };
  EXPECT_NE(render("A", 1), render("B", 1));
  EXPECT_NE(render("0", 1), render("O", 1));
  EXPECT_NE(render("l", 1), render("1", 1));
  EXPECT_NE(render("ab", 1), render("ba", 1));
  EXPECT_EQ(CountColor(render(" ", 1), kBlack), 0);
  EXPECT_EQ(CountColor(render("H", 2), kBlack), 4 * CountColor(render("H", 1), kBlack));
  // 'H' is two full columns and a bar: 7 + 7 + 3 ink pixels.
  EXPECT_EQ(CountColor(render("H", 1), kBlack), 17);
  // Every printable character has a distinct glyph, none empty but space.
  std::vector<Image> glyphs;
  for (int c = 32; c <= 126; ++c) {
    glyphs.push_back(render(std::string(1, static_cast<char>(c)), 1));
    if (c != ' ') {
      EXPECT_GT(CountColor(glyphs.back(), kBlack), 0) << "char " << c;
    }
    for (std::size_t k = 0; k + 1 < glyphs.size(); ++k) {
      EXPECT_NE(glyphs[k], glyphs.back()) << "chars " << 32 + k << " and " << c;
    }
  }
  // Characters outside printable ASCII are drawn as '?'.
  EXPECT_EQ(render("\x01", 1), render("?", 1));
  EXPECT_EQ(render("\xc3\xa9", 1), render("??", 1));
}

TEST(Image, DrawTextClipsAndRejectsBadScale) {
  Image image(20, 10, kWhite);
  image.DrawText({-3, -2}, "WWWWWWWWWWWWWWWWWWWWWWWWWWWW", kBlack, 1);
  EXPECT_GT(CountColor(image, kBlack), 0);
  image.DrawText({-1e300, 1e300}, "far away", kRed, 2);
  EXPECT_EQ(CountColor(image, kRed), 0);
  const Image before = image;
  EXPECT_THROW(image.DrawText({0, 0}, "x", kRed, 0), InputError);
  EXPECT_THROW(image.DrawText({std::nan(""), 0}, "x", kRed, 1), InputError);
  EXPECT_EQ(image, before);
}

TEST(ColorMap, EndpointsMidpointAndOrder) {
  EXPECT_EQ(ColorMap(0.0), (Rgb{68, 1, 84}));     // viridis dark purple
  EXPECT_EQ(ColorMap(1.0), (Rgb{253, 231, 37}));  // viridis yellow
  EXPECT_EQ(ColorMap(0.5), (Rgb{33, 145, 140}));  // viridis teal
  // Piecewise linear between anchors: halfway between 0 and 1/8.
  EXPECT_EQ(ColorMap(1.0 / 16), (Rgb{70, 23, 104}));
  // Perceptually ordered: luminance grows with the value.
  double previous = -1.0;
  for (int i = 0; i <= 100; ++i) {
    const Rgb c = ColorMap(i / 100.0);
    const double luminance = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(luminance, previous) << "value " << i / 100.0;
    previous = luminance;
  }
}

TEST(ColorMap, RejectsValuesOutsideUnitInterval) {
  for (const double value : {-0.001, 1.001, std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    try {
      ColorMap(value);
      ADD_FAILURE() << value << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
    }
  }
}

Image RandomImage(int width, int height, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.Set(x,
                y,
                Rgb{static_cast<std::uint8_t>(byte(random)),
                    static_cast<std::uint8_t>(byte(random)),
                    static_cast<std::uint8_t>(byte(random))});
    }
  }
  return image;
}

TEST(Png, RoundTripIsExact) {
  const std::string dir = testing::TempDir();
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {37, 23}, {256, 3}}) {
    const Image image = RandomImage(w, h, static_cast<unsigned>(w * 1000 + h));
    const std::string path = dir + "/random.png";
    WritePng(image, path);
    EXPECT_EQ(ReadBytes(path).substr(0, 8), "\x89PNG\r\n\x1a\n");
    EXPECT_EQ(ReadPng(path), image) << w << " x " << h;
  }
  Image drawing(120, 80, kWhite);
  drawing.FillCircle({60, 40}, 25, ColorMap(0.3));
  drawing.DrawText({4, 4}, "bcm", kBlack, 2);
  WritePng(drawing, dir + "/drawing.png");
  EXPECT_EQ(ReadPng(dir + "/drawing.png"), drawing);
  // Only the two PNGs: no temporary file left behind.
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"drawing.png", "random.png"}));
}

TEST(Png, WriteRejectsEmptyImageAndMissingFolder) {
  const std::string dir = testing::TempDir();
  EXPECT_THROW(WritePng(Image(), dir + "/empty.png"), InputError);
  EXPECT_THROW(WritePng(Image(2, 2), dir + "/missing/out.png"), IoError);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

void ExpectReadPngError(const std::string& path, const std::string& words) {
  try {
    ReadPng(path);
    ADD_FAILURE() << "read " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(Png, ReadRejectsMissingDirectoryTextAndTruncated) {
  const std::string dir = testing::TempDir();
  ExpectReadPngError(dir + "/missing.png", "No such file");
  ExpectReadPngError(dir, "directory");
  ExpectReadPngError(testing::WriteTempFile("text.png", "this is not an image\n"), "not a PNG");
  ExpectReadPngError(testing::WriteTempFile("short.png", "\x89PN"), "not a PNG");
  EXPECT_THROW(ReadPng(testing::WriteTempFile("text2.png", "hello world")), ParseError);

  WritePng(RandomImage(40, 30, 7), dir + "/good.png");
  const std::string good = ReadBytes(dir + "/good.png");
  for (const std::size_t keep :
       {std::size_t{8}, std::size_t{30}, good.size() / 2, good.size() - 5}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " bytes");
    const std::string path = testing::WriteTempFile("cut.png", good.substr(0, keep));
    try {
      ReadPng(path);
      ADD_FAILURE() << "read a truncated PNG";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
    }
  }
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(~flipped[good.size() / 2]);  // bad CRC
  EXPECT_THROW(ReadPng(testing::WriteTempFile("flipped.png", flipped)), ParseError);
}

// Writes a PNG in another layout with libpng directly: `samples` holds the
// rows, `bit_depth` 8 or 16 (16-bit samples big-endian, as PNG stores them).
bool WriteRawPng(const std::string& path,
                 int width,
                 int height,
                 int bit_depth,
                 int color_type,
                 const std::vector<std::uint8_t>& samples,
                 const std::vector<png_color>& palette = {}) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png,
               info,
               width,
               height,
               bit_depth,
               color_type,
               PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) {
    png_set_PLTE(png, info, palette.data(), static_cast<int>(palette.size()));
  }
  png_write_info(png, info);
  const std::size_t stride = samples.size() / height;
  for (int y = 0; y < height; ++y) png_write_row(png, samples.data() + y * stride);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return std::fclose(file) == 0;
}

TEST(Png, ReadsGreyRgbaSixteenBitAndPalette) {
  const std::string dir = testing::TempDir();
  // 2 x 1 grey: 10, 200.
  ASSERT_TRUE(WriteRawPng(dir + "/grey.png", 2, 1, 8, PNG_COLOR_TYPE_GRAY, {10, 200}));
  Image grey = ReadPng(dir + "/grey.png");
  ASSERT_EQ(grey.width(), 2);
  EXPECT_EQ(grey.At(0, 0), (Rgb{10, 10, 10}));
  EXPECT_EQ(grey.At(1, 0), (Rgb{200, 200, 200}));
  // RGBA: alpha dropped, color kept as stored.
  ASSERT_TRUE(WriteRawPng(
      dir + "/rgba.png", 2, 1, 8, PNG_COLOR_TYPE_RGB_ALPHA, {1, 2, 3, 0, 250, 251, 252, 128}));
  Image rgba = ReadPng(dir + "/rgba.png");
  EXPECT_EQ(rgba.At(0, 0), (Rgb{1, 2, 3}));
  EXPECT_EQ(rgba.At(1, 0), (Rgb{250, 251, 252}));
  // 16-bit RGB: the high byte of each sample.
  ASSERT_TRUE(WriteRawPng(
      dir + "/rgb16.png", 1, 1, 16, PNG_COLOR_TYPE_RGB, {0x12, 0x34, 0xab, 0xcd, 0xff, 0x00}));
  EXPECT_EQ(ReadPng(dir + "/rgb16.png").At(0, 0), (Rgb{0x12, 0xab, 0xff}));
  // 16-bit grey.
  ASSERT_TRUE(WriteRawPng(dir + "/grey16.png", 1, 1, 16, PNG_COLOR_TYPE_GRAY, {0x80, 0x01}));
  EXPECT_EQ(ReadPng(dir + "/grey16.png").At(0, 0), (Rgb{0x80, 0x80, 0x80}));
  // Palette.
  ASSERT_TRUE(WriteRawPng(dir + "/palette.png",
                          3,
                          1,
                          8,
                          PNG_COLOR_TYPE_PALETTE,
                          {2, 0, 1},
                          {png_color{9, 8, 7}, png_color{6, 5, 4}, png_color{3, 2, 1}}));
  Image palette = ReadPng(dir + "/palette.png");
  EXPECT_EQ(palette.At(0, 0), (Rgb{3, 2, 1}));
  EXPECT_EQ(palette.At(1, 0), (Rgb{9, 8, 7}));
  EXPECT_EQ(palette.At(2, 0), (Rgb{6, 5, 4}));
}

}  // namespace
}  // namespace bcm
