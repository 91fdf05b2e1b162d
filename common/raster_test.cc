#include "common/raster.h"

#include <algorithm>
#include <climits>
#include <string>

#include "gtest/gtest.h"

namespace helm {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kBlue{0, 0, 255};

int CountColour(const RgbImage& image, Rgb colour) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) n += GetPixel(image, x, y) == colour;
  }
  return n;
}

TEST(RasterTest, MakeImageFills) {
  const RgbImage image = MakeImage(7, 5, kBlue);
  EXPECT_EQ(image.width, 7);
  EXPECT_EQ(image.height, 5);
  ASSERT_EQ(image.pixels.size(), 7u * 5u * 3u);
  EXPECT_EQ(CountColour(image, kBlue), 35);
  EXPECT_TRUE(MakeImage(0, 5, kBlue).pixels.empty());
  EXPECT_TRUE(MakeImage(5, -1, kBlue).pixels.empty());
}

TEST(RasterTest, PixelAccessClips) {
  RgbImage image = MakeImage(4, 3, kWhite);
  SetPixel(image, 3, 2, kRed);
  SetPixel(image, 4, 2, kRed);
  SetPixel(image, -1, 0, kRed);
  SetPixel(image, 0, 3, kRed);
  EXPECT_EQ(GetPixel(image, 3, 2), kRed);
  EXPECT_EQ(CountColour(image, kRed), 1);
  EXPECT_EQ(GetPixel(image, 100, 100), (Rgb{0, 0, 0}));
  EXPECT_TRUE(InBounds(image, 0, 0));
  EXPECT_FALSE(InBounds(image, 4, 0));
}

TEST(RasterTest, DrawingBeyondBoundsIsClipped) {
  RgbImage image = MakeImage(20, 10, kWhite);
  const size_t size = image.pixels.size();
  DrawLine(image, -100, -50, 300, 200, kRed, 3);
  DrawLine(image, INT_MIN, INT_MIN, INT_MAX, INT_MAX, kRed, 5);
  DrawLine(image, INT_MAX, 0, INT_MIN, 5, kRed);
  DrawLine(image, 1000, 1000, 2000, 2000, kRed, 2);
  FillRect(image, -5, -5, 1000, 1000, kBlue);
  FillRect(image, INT_MAX - 1, INT_MAX - 1, INT_MAX, INT_MAX, kRed);
  FillRect(image, INT_MIN, INT_MIN, INT_MAX, INT_MAX, kRed);
  DrawRect(image, -3, -3, 30, 30, kRed, 2);
  DrawCircle(image, 19, 9, 50, kRed, 3);
  FillCircle(image, -10, 5, 15, kRed);
  FillCircle(image, INT_MAX, INT_MIN, INT_MAX, kRed);
  DrawCircle(image, INT_MIN, INT_MAX, INT_MAX, kRed, INT_MAX);
  DrawText(image, -7, -3, "HELLO 123", kRed, 2);
  DrawText(image, 15, 8, "clipped text", kRed, 3);
  DrawText(image, INT_MAX - 3, INT_MIN, "x", kRed, INT_MAX);
  EXPECT_EQ(image.width, 20);
  EXPECT_EQ(image.height, 10);
  EXPECT_EQ(image.pixels.size(), size);

  // Drawing on an empty image is a no-op.
  RgbImage empty;
  DrawLine(empty, 0, 0, 5, 5, kRed);
  FillRect(empty, 0, 0, 5, 5, kRed);
  FillCircle(empty, 0, 0, 3, kRed);
  DrawText(empty, 0, 0, "A", kRed);
  EXPECT_TRUE(empty.pixels.empty());
}

TEST(RasterTest, HorizontalLineSetsExactPixels) {
  RgbImage image = MakeImage(10, 6, kWhite);
  DrawLine(image, 2, 3, 7, 3, kRed);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const bool expected = y == 3 && x >= 2 && x <= 7;
      EXPECT_EQ(GetPixel(image, x, y) == kRed, expected) << x << "," << y;
    }
  }
}

TEST(RasterTest, ReversedAndClippedHorizontalLines) {
  RgbImage image = MakeImage(10, 6, kWhite);
  DrawLine(image, 7, 1, 2, 1, kRed);  // right to left: same pixels
  EXPECT_EQ(CountColour(image, kRed), 6);
  RgbImage clipped = MakeImage(10, 6, kWhite);
  DrawLine(clipped, -20, 2, 30, 2, kRed);  // crosses the whole row
  EXPECT_EQ(CountColour(clipped, kRed), 10);
  for (int x = 0; x < 10; ++x) EXPECT_EQ(GetPixel(clipped, x, 2), kRed);
}

TEST(RasterTest, DiagonalAndThickLines) {
  RgbImage image = MakeImage(8, 8, kWhite);
  DrawLine(image, 0, 0, 7, 7, kRed);
  EXPECT_EQ(CountColour(image, kRed), 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(GetPixel(image, i, i), kRed);

  RgbImage thick = MakeImage(12, 12, kWhite);
  DrawLine(thick, 2, 5, 9, 5, kRed, 3);  // rows 4..6, columns 1..10
  EXPECT_EQ(CountColour(thick, kRed), 3 * 10);
  EXPECT_EQ(GetPixel(thick, 1, 4), kRed);
  EXPECT_EQ(GetPixel(thick, 10, 6), kRed);
  EXPECT_NE(GetPixel(thick, 5, 3), kRed);
  EXPECT_NE(GetPixel(thick, 5, 7), kRed);
}

TEST(RasterTest, FillRectAreaCount) {
  RgbImage image = MakeImage(20, 20, kWhite);
  FillRect(image, 3, 4, 5, 6, kRed);
  EXPECT_EQ(CountColour(image, kRed), 30);
  EXPECT_EQ(GetPixel(image, 3, 4), kRed);
  EXPECT_EQ(GetPixel(image, 7, 9), kRed);
  EXPECT_NE(GetPixel(image, 8, 9), kRed);
  EXPECT_NE(GetPixel(image, 7, 10), kRed);

  FillRect(image, 15, 15, 10, 10, kBlue);  // clipped to 5x5
  EXPECT_EQ(CountColour(image, kBlue), 25);
  FillRect(image, 0, 0, 0, 5, kBlue);  // empty
  FillRect(image, 0, 0, 5, -2, kBlue);
  EXPECT_EQ(CountColour(image, kBlue), 25);
}

TEST(RasterTest, DrawRectOutline) {
  RgbImage image = MakeImage(10, 10, kWhite);
  DrawRect(image, 1, 1, 5, 4, kRed);
  EXPECT_EQ(CountColour(image, kRed), 2 * 5 + 2 * 2);
  EXPECT_NE(GetPixel(image, 2, 2), kRed);
}

TEST(RasterTest, Circles) {
  RgbImage image = MakeImage(21, 21, kWhite);
  FillCircle(image, 10, 10, 0, kRed);
  EXPECT_EQ(CountColour(image, kRed), 1);
  FillCircle(image, 10, 10, 4, kRed);
  const int filled = CountColour(image, kRed);
  EXPECT_GT(filled, 40);  // about pi * 4.5^2
  EXPECT_LT(filled, 72);
  EXPECT_EQ(GetPixel(image, 14, 10), kRed);
  EXPECT_NE(GetPixel(image, 15, 10), kRed);
  EXPECT_NE(GetPixel(image, 14, 14), kRed);

  RgbImage ring = MakeImage(21, 21, kWhite);
  DrawCircle(ring, 10, 10, 6, kRed);
  EXPECT_EQ(GetPixel(ring, 16, 10), kRed);
  EXPECT_EQ(GetPixel(ring, 10, 4), kRed);
  EXPECT_NE(GetPixel(ring, 10, 10), kRed);
  EXPECT_NE(GetPixel(ring, 14, 10), kRed);
}

TEST(RasterTest, DrawTextDrawsInsideItsBox) {
  RgbImage image = MakeImage(80, 30, kWhite);
  DrawText(image, 5, 4, "Hi 42", kRed, 2);
  const int n = CountColour(image, kRed);
  EXPECT_GT(n, 0);
  EXPECT_EQ(n % 4, 0);  // every font pixel is a 2x2 block
  int min_x = 1000, max_x = -1, min_y = 1000, max_y = -1;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (GetPixel(image, x, y) == kRed) {
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
        min_y = std::min(min_y, y);
        max_y = std::max(max_y, y);
      }
    }
  }
  EXPECT_GE(min_x, 5);
  EXPECT_LT(max_x, 5 + TextWidth("Hi 42", 2));
  EXPECT_GE(min_y, 4);
  EXPECT_LT(max_y, 4 + TextHeight(2));
}

TEST(RasterTest, TextWidthMatchesGlyphAdvance) {
  EXPECT_EQ(TextWidth(""), 0);
  EXPECT_EQ(TextWidth("A"), kGlyphWidth);
  EXPECT_EQ(TextWidth("AB"), kGlyphAdvance + kGlyphWidth);
  EXPECT_EQ(TextWidth("10 m", 3), (3 * kGlyphAdvance + kGlyphWidth) * 3);
  EXPECT_EQ(TextHeight(1), kGlyphHeight);
  EXPECT_EQ(TextHeight(2), 2 * kGlyphHeight);

  // "H" has ink in its first and last columns, so "HH" spans exactly TextWidth("HH") columns.
  RgbImage image = MakeImage(40, 12, kWhite);
  DrawText(image, 3, 2, "HH", kRed);
  for (int y = 0; y < image.height; ++y) {
    EXPECT_NE(GetPixel(image, 2, y), kRed);
    EXPECT_NE(GetPixel(image, 3 + TextWidth("HH"), y), kRed);
  }
  EXPECT_EQ(GetPixel(image, 3, 2), kRed);
  EXPECT_EQ(GetPixel(image, 3 + TextWidth("HH") - 1, 2), kRed);
  // The second glyph starts one advance after the first.
  EXPECT_EQ(GetPixel(image, 3 + kGlyphAdvance, 2), kRed);
  EXPECT_NE(GetPixel(image, 3 + kGlyphWidth, 2), kRed);
}

TEST(RasterTest, EveryListedCharacterHasAGlyph) {
  const std::string chars =
      "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.,-+:()/%_=";
  RgbImage question = MakeImage(8, 8, kWhite);
  DrawText(question, 0, 0, "?", kRed);
  for (const char c : chars) {
    RgbImage image = MakeImage(8, 8, kWhite);
    DrawText(image, 0, 0, std::string(1, c), kRed);
    EXPECT_GT(CountColour(image, kRed), 0) << c;
    EXPECT_NE(image.pixels, question.pixels) << c << " falls back to '?'";
  }
  RgbImage space = MakeImage(8, 8, kWhite);
  DrawText(space, 0, 0, " ", kRed);
  EXPECT_EQ(CountColour(space, kRed), 0);
  RgbImage unknown = MakeImage(8, 8, kWhite);
  DrawText(unknown, 0, 0, "~", kRed);
  EXPECT_EQ(unknown.pixels, question.pixels);
}

}  // namespace
}  // namespace helm
