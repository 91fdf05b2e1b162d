// Small drawing primitives on RgbImage (lines, rectangles, circles, a built-in 5x7 bitmap font),
// for the episode pictures. Image coordinates: x to the right, y downward, (0, 0) = top-left
// pixel. Every primitive clips at the image bounds: any coordinates, however far outside the
// image, are safe, and nothing outside the pixel buffer is ever written.
#ifndef HELM_COMMON_RASTER_H_
#define HELM_COMMON_RASTER_H_

#include <cstdint>
#include <string_view>

#include "common/image.h"

namespace helm {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
  }
};

// Glyph metrics of the built-in font at scale 1, in pixels.
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // glyph width + 1 column of spacing

// A width x height image filled with `fill` (an empty image if either size is <= 0).
RgbImage MakeImage(int width, int height, Rgb fill);

// True if (x, y) is a pixel of the image.
bool InBounds(const RgbImage& image, int x, int y);

// Sets one pixel; ignored outside the image.
void SetPixel(RgbImage& image, int x, int y, Rgb colour);

// The pixel at (x, y); black outside the image.
Rgb GetPixel(const RgbImage& image, int x, int y);

// Fills the width x height rectangle whose top-left pixel is (x, y).
void FillRect(RgbImage& image, int x, int y, int width, int height, Rgb colour);

// Outlines the width x height rectangle whose top-left pixel is (x, y), lines `thickness` pixels
// wide drawn inward.
void DrawRect(RgbImage& image, int x, int y, int width, int height, Rgb colour, int thickness = 1);

// Bresenham line from (x0, y0) to (x1, y1), both ends included. With thickness t > 1 each line
// pixel becomes a t x t square (offset -(t-1)/2 .. t/2 around it).
void DrawLine(RgbImage& image, int x0, int y0, int x1, int y1, Rgb colour, int thickness = 1);

// Circle outline of the given radius around (cx, cy), `thickness` pixels wide drawn inward.
void DrawCircle(RgbImage& image, int cx, int cy, int radius, Rgb colour, int thickness = 1);

// Filled disc of the given radius around (cx, cy); radius 0 is the single pixel.
void FillCircle(RgbImage& image, int cx, int cy, int radius, Rgb colour);

// Draws text with the built-in 5x7 font, each font pixel a scale x scale block; (x, y) is the
// top-left corner of the first glyph. Covers digits, A-Z, a-z, space and . , - + : ( ) / % _ =
// plus a few more symbols (! ? # * < > [ ] ' " |); anything else is drawn as '?'. One glyph per
// byte; no line breaks. A scale below 1 counts as 1 (also in TextWidth / TextHeight).
void DrawText(RgbImage& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);

// Width in pixels of DrawText's output: glyphs advance kGlyphAdvance * scale, and the last one
// has no trailing space, so the result is (6 * n - 1) * scale for n > 0 characters, 0 for none.
int TextWidth(std::string_view text, int scale = 1);

// Height in pixels of a line of text: kGlyphHeight * scale.
int TextHeight(int scale = 1);

}  // namespace helm

#endif  // HELM_COMMON_RASTER_H_
