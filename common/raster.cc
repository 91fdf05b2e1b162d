#include "common/raster.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace helm {
namespace {

// One glyph: 7 rows of 5 bits, bit 4 = leftmost column.
struct Glyph {
  char c;
  uint8_t rows[kGlyphHeight];
};

// clang-format off
constexpr Glyph kFont[] = {
    {' ', {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000}},
    {'0', {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110}},
    {'1', {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'2', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'3', {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110}},
    {'4', {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010}},
    {'5', {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110}},
    {'6', {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110}},
    {'7', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000}},
    {'8', {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110}},
    {'9', {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100}},
    {'A', {0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'B', {0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110}},
    {'C', {0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'D', {0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100}},
    {'E', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111}},
    {'F', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'G', {0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111}},
    {'H', {0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'I', {0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'J', {0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'K', {0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001}},
    {'L', {0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111}},
    {'M', {0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001}},
    {'N', {0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001}},
    {'O', {0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'P', {0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'Q', {0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101}},
    {'R', {0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001}},
    {'S', {0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110}},
    {'T', {0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100}},
    {'U', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'V', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'W', {0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010}},
    {'X', {0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001}},
    {'Y', {0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100}},
    {'Z', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111}},
    {'a', {0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111}},
    {'b', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110}},
    {'c', {0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'d', {0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111}},
    {'e', {0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110}},
    {'f', {0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000}},
    {'g', {0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}},
    {'h', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'i', {0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'j', {0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'k', {0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010}},
    {'l', {0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'m', {0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001}},
    {'n', {0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'o', {0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'p', {0b00000, 0b00000, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000}},
    {'q', {0b00000, 0b00000, 0b01101, 0b10011, 0b01111, 0b00001, 0b00001}},
    {'r', {0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000}},
    {'s', {0b00000, 0b00000, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110}},
    {'t', {0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110}},
    {'u', {0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101}},
    {'v', {0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'w', {0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010}},
    {'x', {0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001}},
    {'y', {0b00000, 0b00000, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}},
    {'z', {0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'.', {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100}},
    {',', {0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000}},
    {'-', {0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000}},
    {'+', {0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000}},
    {':', {0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000}},
    {'(', {0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010}},
    {')', {0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000}},
    {'/', {0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000}},
    {'%', {0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011}},
    {'_', {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b11111}},
    {'=', {0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000}},
    {'!', {0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00100}},
    {'?', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100}},
    {'#', {0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010}},
    {'*', {0b00000, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0b00000}},
    {'<', {0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010}},
    {'>', {0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000}},
    {'[', {0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110}},
    {']', {0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110}},
    {'\'', {0b00100, 0b00100, 0b01000, 0b00000, 0b00000, 0b00000, 0b00000}},
    {'"', {0b01010, 0b01010, 0b01010, 0b00000, 0b00000, 0b00000, 0b00000}},
    {'|', {0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100}},
};
// clang-format on

const Glyph& FindGlyph(char c) {
  const Glyph* question = nullptr;
  for (const Glyph& g : kFont) {
    if (g.c == c) return g;
    if (g.c == '?') question = &g;
  }
  return *question;
}

int ClampInt(int64_t v) { return static_cast<int>(std::clamp<int64_t>(v, INT32_MIN, INT32_MAX)); }

// Writes a pixel known to be inside the image.
void PutUnchecked(RgbImage& image, int x, int y, Rgb colour) {
  uint8_t* p = &image.pixels[3 * (static_cast<size_t>(y) * image.width + x)];
  p[0] = colour.r;
  p[1] = colour.g;
  p[2] = colour.b;
}

bool ValidImage(const RgbImage& image) {
  return image.width > 0 && image.height > 0 &&
         image.pixels.size() >= 3 * static_cast<size_t>(image.width) * image.height;
}

// Fills [x0, x1) x [y0, y1) after clipping; 64-bit so that no input overflows.
void FillSpan(RgbImage& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb colour) {
  if (!ValidImage(image)) return;
  x0 = std::max<int64_t>(x0, 0);
  y0 = std::max<int64_t>(y0, 0);
  x1 = std::min<int64_t>(x1, image.width);
  y1 = std::min<int64_t>(y1, image.height);
  for (int64_t y = y0; y < y1; ++y) {
    for (int64_t x = x0; x < x1; ++x) {
      PutUnchecked(image, static_cast<int>(x), static_cast<int>(y), colour);
    }
  }
}

// Liang-Barsky clipping of the segment to [xmin, xmax] x [ymin, ymax]. False if nothing is left.
bool ClipSegment(double& x0, double& y0, double& x1, double& y1, double xmin, double ymin,
                 double xmax, double ymax) {
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
  }
  const double nx0 = x0 + t0 * dx;
  const double ny0 = y0 + t0 * dy;
  const double nx1 = x0 + t1 * dx;
  const double ny1 = y0 + t1 * dy;
  if (t0 > 0.0) {
    x0 = nx0;
    y0 = ny0;
  }
  if (t1 < 1.0) {
    x1 = nx1;
    y1 = ny1;
  }
  return true;
}

}  // namespace

RgbImage MakeImage(int width, int height, Rgb fill) {
  RgbImage image;
  if (width <= 0 || height <= 0) return image;
  image.width = width;
  image.height = height;
  const size_t n = static_cast<size_t>(width) * height;
  image.pixels.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    image.pixels[3 * i] = fill.r;
    image.pixels[3 * i + 1] = fill.g;
    image.pixels[3 * i + 2] = fill.b;
  }
  return image;
}

bool InBounds(const RgbImage& image, int x, int y) {
  return ValidImage(image) && x >= 0 && y >= 0 && x < image.width && y < image.height;
}

void SetPixel(RgbImage& image, int x, int y, Rgb colour) {
  if (InBounds(image, x, y)) PutUnchecked(image, x, y, colour);
}

Rgb GetPixel(const RgbImage& image, int x, int y) {
  if (!InBounds(image, x, y)) return Rgb{};
  const uint8_t* p = &image.pixels[3 * (static_cast<size_t>(y) * image.width + x)];
  return Rgb{p[0], p[1], p[2]};
}

void FillRect(RgbImage& image, int x, int y, int width, int height, Rgb colour) {
  if (width <= 0 || height <= 0) return;
  FillSpan(image, x, y, static_cast<int64_t>(x) + width, static_cast<int64_t>(y) + height, colour);
}

void DrawRect(RgbImage& image, int x, int y, int width, int height, Rgb colour, int thickness) {
  if (width <= 0 || height <= 0 || thickness <= 0) return;
  const int64_t x1 = static_cast<int64_t>(x) + width;
  const int64_t y1 = static_cast<int64_t>(y) + height;
  const int64_t t = std::min<int64_t>(thickness, std::min(width, height));
  FillSpan(image, x, y, x1, y + t, colour);            // top
  FillSpan(image, x, y1 - t, x1, y1, colour);          // bottom
  FillSpan(image, x, y + t, x + t, y1 - t, colour);    // left
  FillSpan(image, x1 - t, y + t, x1, y1 - t, colour);  // right
}

void DrawLine(RgbImage& image, int x0, int y0, int x1, int y1, Rgb colour, int thickness) {
  if (!ValidImage(image)) return;
  thickness = std::max(thickness, 1);
  const int64_t lo = (thickness - 1) / 2;  // square brush spans [p - lo, p + hi]
  const int64_t hi = thickness / 2;
  // Clip to the image grown by the brush size. A segment that lies inside is left untouched, so
  // its pixels are exactly Bresenham's; a clipped one keeps its direction.
  double fx0 = x0, fy0 = y0, fx1 = x1, fy1 = y1;
  if (!ClipSegment(fx0, fy0, fx1, fy1, static_cast<double>(-hi - 1), static_cast<double>(-hi - 1),
                   static_cast<double>(image.width + lo), static_cast<double>(image.height + lo))) {
    return;
  }
  int64_t ax = static_cast<int64_t>(std::lround(fx0));
  int64_t ay = static_cast<int64_t>(std::lround(fy0));
  const int64_t bx = static_cast<int64_t>(std::lround(fx1));
  const int64_t by = static_cast<int64_t>(std::lround(fy1));
  const int64_t dx = std::llabs(bx - ax);
  const int64_t dy = -std::llabs(by - ay);
  const int64_t sx = ax < bx ? 1 : -1;
  const int64_t sy = ay < by ? 1 : -1;
  int64_t err = dx + dy;
  while (true) {
    if (thickness == 1) {
      if (ax >= 0 && ay >= 0 && ax < image.width && ay < image.height) {
        PutUnchecked(image, static_cast<int>(ax), static_cast<int>(ay), colour);
      }
    } else {
      FillSpan(image, ax - lo, ay - lo, ax + hi + 1, ay + hi + 1, colour);
    }
    if (ax == bx && ay == by) break;
    const int64_t e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      ax += sx;
    }
    if (e2 <= dx) {
      err += dx;
      ay += sy;
    }
  }
}

namespace {

// Pixels with squared distance d2 from the centre and inner_r2 < d2 <= outer_r2 are painted.
// Radius r covers d2 <= r*r + r (the usual rounded disc), and a negative bound means "none".
void PaintAnnulus(RgbImage& image, int cx, int cy, int64_t radius, double inner_r2, double outer_r2,
                  Rgb colour) {
  if (!ValidImage(image)) return;
  const int64_t x0 = std::max<int64_t>(static_cast<int64_t>(cx) - radius, 0);
  const int64_t x1 = std::min<int64_t>(static_cast<int64_t>(cx) + radius, image.width - 1);
  const int64_t y0 = std::max<int64_t>(static_cast<int64_t>(cy) - radius, 0);
  const int64_t y1 = std::min<int64_t>(static_cast<int64_t>(cy) + radius, image.height - 1);
  for (int64_t y = y0; y <= y1; ++y) {
    const double dy = static_cast<double>(y - cy);
    for (int64_t x = x0; x <= x1; ++x) {
      const double dx = static_cast<double>(x - cx);
      const double d2 = dx * dx + dy * dy;
      if (d2 <= outer_r2 && d2 > inner_r2) {
        PutUnchecked(image, static_cast<int>(x), static_cast<int>(y), colour);
      }
    }
  }
}

double DiscBound(int64_t r) {
  return r < 0 ? -1.0 : static_cast<double>(r) * static_cast<double>(r) + static_cast<double>(r);
}

}  // namespace

void DrawCircle(RgbImage& image, int cx, int cy, int radius, Rgb colour, int thickness) {
  if (radius < 0 || thickness <= 0) return;
  const int64_t inner = static_cast<int64_t>(radius) - thickness;
  PaintAnnulus(image, cx, cy, radius, DiscBound(inner), DiscBound(radius), colour);
}

void FillCircle(RgbImage& image, int cx, int cy, int radius, Rgb colour) {
  if (radius < 0) return;
  PaintAnnulus(image, cx, cy, radius, -1.0, DiscBound(radius), colour);
}

void DrawText(RgbImage& image, int x, int y, std::string_view text, Rgb colour, int scale) {
  if (!ValidImage(image)) return;
  scale = std::max(scale, 1);
  int64_t gx = x;
  for (const char c : text) {
    if (gx >= image.width) break;  // everything further right is clipped anyway
    if (gx + static_cast<int64_t>(kGlyphWidth) * scale > 0) {
      const Glyph& glyph = FindGlyph(c);
      for (int row = 0; row < kGlyphHeight; ++row) {
        const uint8_t bits = glyph.rows[row];
        for (int col = 0; col < kGlyphWidth; ++col) {
          if ((bits >> (kGlyphWidth - 1 - col)) & 1) {
            const int64_t px = gx + static_cast<int64_t>(col) * scale;
            const int64_t py = y + static_cast<int64_t>(row) * scale;
            FillSpan(image, px, py, px + scale, py + scale, colour);
          }
        }
      }
    }
    gx += static_cast<int64_t>(kGlyphAdvance) * scale;
  }
}

int TextWidth(std::string_view text, int scale) {
  if (text.empty()) return 0;
  scale = std::max(scale, 1);
  return ClampInt((static_cast<int64_t>(kGlyphAdvance) * static_cast<int64_t>(text.size()) - 1) *
                  scale);
}

int TextHeight(int scale) { return kGlyphHeight * std::max(scale, 1); }

}  // namespace helm
