#include "services/mission/episode_render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/grid.h"
#include "common/image.h"
#include "common/raster.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

constexpr int kW = 20;  // grid columns
constexpr int kH = 30;  // grid rows

struct Box {
  int x0 = 0;
  int y0 = 0;
  int x1 = -1;  // inclusive
  int y1 = -1;
  int count = 0;
};

// Bounding box of the pixels that differ between two images of the same size.
Box DiffBox(const RgbImage& a, const RgbImage& b) {
  Box box{1 << 30, 1 << 30, -1, -1, 0};
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      if (GetPixel(a, x, y) == GetPixel(b, x, y)) continue;
      box.x0 = std::min(box.x0, x);
      box.y0 = std::min(box.y0, y);
      box.x1 = std::max(box.x1, x);
      box.y1 = std::max(box.y1, y);
      ++box.count;
    }
  }
  return box;
}

int Brightness(Rgb c) { return (c.r + c.g + c.b) / 3; }

bool IsGreen(Rgb c) { return c.g > 120 && c.r < 100 && c.b < 100; }

EpisodeRenderInput BaseInput(const Grid* grid, int ppc) {
  EpisodeRenderInput input;
  input.belief = grid;
  input.title = "test.png  nearest  12.3 m  4 moves";
  input.pixels_per_cell = ppc;
  return input;
}

// Where cell (c, r) is drawn: the block that changes when only that cell turns occupied.
Box CellBlock(int c, int r, int ppc) {
  Grid free_grid(kW, kH, kFree);
  Grid marked = free_grid;
  marked.set(c, r, kOccupied);
  return DiffBox(RenderEpisode(BaseInput(&free_grid, ppc)), RenderEpisode(BaseInput(&marked, ppc)));
}

TEST(EpisodeRenderTest, SizeCoversTheScaledMap) {
  Grid grid(kW, kH, kUnknown);
  for (int ppc : {1, 2, 3, 5}) {
    const RgbImage image = RenderEpisode(BaseInput(&grid, ppc));
    EXPECT_GE(image.width, kW * ppc) << ppc;
    EXPECT_GE(image.height, kH * ppc) << ppc;
    EXPECT_EQ(image.pixels.size(), 3u * image.width * image.height);
  }
  // A larger scale gives a larger map area, and the margins do not depend on the map content.
  const RgbImage small = RenderEpisode(BaseInput(&grid, 2));
  const RgbImage large = RenderEpisode(BaseInput(&grid, 6));
  EXPECT_GE(large.height - small.height, kH * 4);
  Grid big(400, 300, kFree);
  const RgbImage image = RenderEpisode(BaseInput(&big, 3));
  EXPECT_GE(image.width, 400 * 3);
  EXPECT_GE(image.height, 300 * 3);
}

TEST(EpisodeRenderTest, CellsAreDrawnWithYUp) {
  constexpr int kPpc = 4;
  const Box low = CellBlock(3, 2, kPpc);
  ASSERT_EQ(low.count, kPpc * kPpc);
  EXPECT_EQ(low.x1 - low.x0 + 1, kPpc);
  EXPECT_EQ(low.y1 - low.y0 + 1, kPpc);

  // One row up in the world is one block up in the picture; one column right is one block right.
  const Box above = CellBlock(3, 3, kPpc);
  EXPECT_EQ(above.x0, low.x0);
  EXPECT_EQ(above.y0, low.y0 - kPpc);
  const Box right = CellBlock(4, 2, kPpc);
  EXPECT_EQ(right.x0, low.x0 + kPpc);
  EXPECT_EQ(right.y0, low.y0);
  const Box high = CellBlock(3, kH - 1, kPpc);
  EXPECT_EQ(high.y0, low.y0 - (kH - 1 - 2) * kPpc);
  const Box origin = CellBlock(0, 0, kPpc);
  EXPECT_EQ(origin.y1, high.y1 + (kH - 1) * kPpc);
  EXPECT_LT(high.y0, origin.y0);
}

TEST(EpisodeRenderTest, FreeIsWhiteAndOccupiedIsDark) {
  constexpr int kPpc = 3;
  const Box block = CellBlock(5, 4, kPpc);
  ASSERT_EQ(block.count, kPpc * kPpc);
  Grid grid(kW, kH, kFree);
  grid.set(5, 4, kOccupied);
  grid.set(6, 4, kUnknown);
  const RgbImage image = RenderEpisode(BaseInput(&grid, kPpc));
  // Occupied (5, 4) is dark, free (5, 5) right above it is white, unknown (6, 4) is mid grey.
  EXPECT_LT(Brightness(GetPixel(image, block.x0 + 1, block.y0 + 1)), 80);
  EXPECT_EQ(GetPixel(image, block.x0 + 1, block.y0 + 1 - kPpc), (Rgb{255, 255, 255}));
  const int unknown = Brightness(GetPixel(image, block.x0 + 1 + kPpc, block.y0 + 1));
  EXPECT_GT(unknown, 80);
  EXPECT_LT(unknown, 220);
  // The world's bottom-left cell lies in the lower part of the picture.
  const Box origin = CellBlock(0, 0, kPpc);
  EXPECT_GT(origin.y0, image.height / 2);
}

TEST(EpisodeRenderTest, StartMarkerIsGreenNearTheBottom) {
  constexpr int kPpc = 4;
  Grid grid(kW, kH, kFree);
  EpisodeRenderInput input = BaseInput(&grid, kPpc);
  // Start at world (0.8, 0.8) = cell (2, 2), near the bottom; end high up at cell (15, 25).
  input.trajectory = {{0.8, 0.8}, {4.0, 4.0}, {6.0, 10.0}, {6.0, 10.0}};
  const RgbImage image = RenderEpisode(input);

  const Box start = CellBlock(2, 2, kPpc);
  ASSERT_EQ(start.count, kPpc * kPpc);
  const int cx = start.x0 + kPpc / 2;
  const int cy = start.y0 + kPpc / 2;
  EXPECT_TRUE(IsGreen(GetPixel(image, cx, cy)));
  EXPECT_TRUE(IsGreen(GetPixel(image, cx - 1, cy - 1)));
  EXPECT_TRUE(IsGreen(GetPixel(image, cx + 1, cy + 1)));

  // All green pixels of the map area are in its lower part (the legend sits below the map).
  const Box top_cell = CellBlock(0, kH - 1, kPpc);
  const Box bottom_cell = CellBlock(0, 0, kPpc);
  const int map_top = top_cell.y0;
  const int map_bottom = bottom_cell.y1;
  const int map_left = bottom_cell.x0;
  const int map_right = map_left + kW * kPpc - 1;
  int green_low = 0;
  int green_high = 0;
  for (int y = map_top; y <= map_bottom; ++y) {
    for (int x = map_left; x <= map_right; ++x) {
      if (!IsGreen(GetPixel(image, x, y))) continue;
      (y > (map_top + map_bottom) / 2 ? green_low : green_high) += 1;
    }
  }
  EXPECT_GT(green_low, 0);
  EXPECT_EQ(green_high, 0);

  // The end marker is red, drawn around cell (15, 25).
  const Box end = CellBlock(15, 25, kPpc);
  const Rgb end_pixel = GetPixel(image, end.x0 + kPpc / 2, end.y0 + kPpc / 2);
  EXPECT_GT(end_pixel.r, 150);
  EXPECT_LT(end_pixel.g, 80);
}

TEST(EpisodeRenderTest, NodesAreColouredByUtility) {
  constexpr int kPpc = 4;
  Grid grid(kW, kH, kFree);
  EpisodeRenderInput input = BaseInput(&grid, kPpc);
  input.nodes = {{{2.0, 2.0}, 0, false}, {{4.0, 8.0}, 3, false}, {{6.0, 6.0}, 9, true}};
  const RgbImage image = RenderEpisode(input);
  const auto centre = [&](int c, int r) {
    const Box b = CellBlock(c, r, kPpc);
    return GetPixel(image, b.x0 + kPpc / 2, b.y0 + kPpc / 2);
  };
  const Rgb zero = centre(5, 5);
  const Rgb mid = centre(10, 20);
  const Rgb max = centre(15, 15);
  EXPECT_EQ(zero.r, zero.g);  // grey
  EXPECT_EQ(zero.g, zero.b);
  EXPECT_LT(Brightness(zero), 200);
  EXPECT_GT(mid.r, mid.b);  // warm colours
  EXPECT_GT(max.r, max.b);
  EXPECT_GT(mid.g, max.g);  // higher utility is redder
}

TEST(EpisodeRenderTest, NullOrEmptyBeliefGivesTitledBlank) {
  EpisodeRenderInput input;
  input.title = "nothing to see";
  input.trajectory = {{1.0, 1.0}, {2.0, 2.0}};
  const RgbImage image = RenderEpisode(input);
  EXPECT_GT(image.width, 0);
  EXPECT_GT(image.height, 0);
  EXPECT_EQ(image.pixels.size(), 3u * image.width * image.height);
  EXPECT_GE(image.width, TextWidth(input.title));
  int dark = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) dark += Brightness(GetPixel(image, x, y)) < 100;
  }
  EXPECT_GT(dark, 0);  // the title

  Grid empty;
  input.belief = &empty;
  const RgbImage blank = RenderEpisode(input);
  EXPECT_GT(blank.width, 0);
  EXPECT_GT(blank.height, 0);
}

TEST(EpisodeRenderTest, FarAwayAndNonFiniteInputIsSafe) {
  Grid grid(kW, kH, kUnknown, -3.2, 5.6);
  EpisodeRenderInput input = BaseInput(&grid, 0);  // a non-positive scale is treated as 1
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  input.trajectory = {{-1e9, 1e9}, {0.0, 6.0}, {nan, 1.0}, {inf, -inf}, {1e300, -1e300}, {2, 7}};
  input.nodes = {{{1e12, 0.0}, 4, true}, {{nan, nan}, 1, false}, {{-4.0, 5.0}, -3, false}};
  const RgbImage image = RenderEpisode(input);
  EXPECT_GE(image.width, kW);
  EXPECT_GE(image.height, kH);
  EXPECT_EQ(image.pixels.size(), 3u * image.width * image.height);
}

}  // namespace
}  // namespace helm

namespace helm {
namespace {

// The preference figure: the belief panel on top, the ground truth below, free cells green where
// the belief knows them and red where it does not, the preferred region outlined in both.
TEST(PreferenceFigureTest, GroundTruthPanelColoursExploredAndUnexploredCells) {
  Grid gt(kW, kH, kFree);
  for (int c = 0; c < kW; ++c) gt.set(c, 0, kOccupied);
  Grid belief(kW, kH, kUnknown);
  for (int r = 0; r < kH / 2; ++r) {
    for (int c = 0; c < kW; ++c) belief.set(c, r, gt.at(c, r));
  }
  PreferenceFigureInput in;
  in.belief = &belief;
  in.ground_truth = &gt;
  in.title = "top";
  in.subtitle = "bottom";
  const RgbImage fig = RenderPreferenceFigure(in);
  EpisodeRenderInput top;
  top.belief = &belief;
  top.title = "top";
  const RgbImage upper = RenderEpisode(top);
  ASSERT_GT(fig.height, upper.height);
  // The top panel is the plain episode picture.
  for (int y = 0; y < upper.height; y += 7) {
    for (int x = 0; x < upper.width; x += 7) {
      ASSERT_EQ(GetPixel(fig, x, y), GetPixel(upper, x, y)) << x << "," << y;
    }
  }
  // Below: count green (known free) and red (unknown free) pixels; both halves are there.
  int green = 0, red = 0;
  for (int y = upper.height; y < fig.height; ++y) {
    for (int x = 0; x < fig.width; ++x) {
      const Rgb p = GetPixel(fig, x, y);
      green += p.g > 180 && p.r < 150 && p.b < 150;
      red += p.r > 200 && p.g < 120 && p.b < 120;
    }
  }
  EXPECT_GT(green, 0);
  EXPECT_GT(red, 0);
  // Half the free cells are known (row 0 is a wall): about as many green as red pixels.
  EXPECT_NEAR(static_cast<double>(green) / red, 14.0 / 15.0, 0.15);
}

TEST(PreferenceFigureTest, RegionsAreOutlinedOnTheMap) {
  Grid grid(kW, kH, kFree);
  EpisodeRenderInput plain = BaseInput(&grid, 4);
  EpisodeRenderInput boxed = plain;
  boxed.boxes.push_back(
      {grid.WorldOf(2, 2).x, grid.WorldOf(2, 2).y, grid.WorldOf(8, 10).x, grid.WorldOf(8, 10).y});
  const RgbImage a = RenderEpisode(plain);
  const RgbImage b = RenderEpisode(boxed);
  const Box d = DiffBox(a, b);
  ASSERT_GT(d.count, 0);
  // The outline spans about 6 × 8 cells of 4 pixels.
  EXPECT_NEAR(d.x1 - d.x0, 6 * 4, 6);
  EXPECT_NEAR(d.y1 - d.y0, 8 * 4, 6);
}

}  // namespace
}  // namespace helm
