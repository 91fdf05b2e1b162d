#include "services/simulation/world.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "common/grid.h"
#include "common/image.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

// True if the status message contains `part`.
::testing::AssertionResult MessageHas(const absl::Status& status, const std::string& part) {
  if (std::string(status.message()).find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "'" << status.message() << "' lacks '" << part << "'";
}

std::string TempPath(const std::string& name) {
  std::string dir = ::testing::TempDir();
  if (!dir.empty() && dir.back() != '/') dir += '/';
  return dir + "world_test_" + name;
}

GrayImage Filled(int w, int h, uint8_t v) {
  GrayImage image;
  image.width = w;
  image.height = h;
  image.pixels.assign(static_cast<size_t>(w) * h, v);
  return image;
}

// Sets pixels [x0, x0 + w) × [y0, y0 + h) to v.
void FillRect(GrayImage* image, int x0, int y0, int w, int h, uint8_t v) {
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) image->pixels[static_cast<size_t>(y) * image->width + x] = v;
  }
}

// 60 × 60 px of wall (127), a 40 × 40 px free room (195) at pixels 10…49, and a 25 × 25 px start
// marker (208) with its top-left pixel at (mx, my).
GrayImage RoomImage(int mx, int my) {
  GrayImage image = Filled(60, 60, kDareWall);
  FillRect(&image, 10, 10, 40, 40, kDareFree);
  FillRect(&image, mx, my, 25, 25, kDareStartMarker);
  return image;
}

TEST(WorldTest, EvenAlignedMarker) {
  // Marker pixels 14…38 in both axes. Cells 7…18 (pixels 14…37) stay 208; cell 19 also covers
  // pixel 39 (195) and its minimum is 195. The 11th 208-cell in row-major order: row 7, column
  // 7 + 10 = 17.
  absl::StatusOr<World> world = WorldFromDareImage(RoomImage(14, 14), "even");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name, "even");
  EXPECT_EQ(world->start_cell, (Cell{17, 7}));
  const Grid& gt = world->ground_truth;
  EXPECT_EQ(gt.width(), 30);
  EXPECT_EQ(gt.height(), 30);
  // Origin -r1(17 * 0.4) = -6.8, -r1(7 * 0.4) = -2.8.
  EXPECT_EQ(gt.origin_x(), -6.8);
  EXPECT_EQ(gt.origin_y(), -2.8);
  EXPECT_EQ(world->start(), (Point2{0.0, 0.0}));
  EXPECT_EQ(gt.WorldOf(17, 7), (Point2{0.0, 0.0}));
  EXPECT_EQ(gt.CellOf({0.0, 0.0}), (Cell{17, 7}));
  // The free room is cells 5…24 in both axes (pixels 10…49, block-aligned): 400 cells.
  EXPECT_EQ(world->free_cells, 400);
  EXPECT_EQ(gt.Count(kFree), 400);
  EXPECT_EQ(gt.Count(kOccupied), 900 - 400);
  EXPECT_EQ(gt.at(5, 5), kFree);
  EXPECT_EQ(gt.at(24, 24), kFree);
  EXPECT_EQ(gt.at(4, 10), kOccupied);
  EXPECT_EQ(gt.at(25, 10), kOccupied);
}

TEST(WorldTest, OddAlignedMarker) {
  // Marker pixels 15…39: cell 7 also covers pixel 14 (195), so cells 8…19 stay 208 (12 × 12).
  // Start = row 8, column 8 + 10 = 18.
  absl::StatusOr<World> world = WorldFromDareImage(RoomImage(15, 15), "odd");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->start_cell, (Cell{18, 8}));
  EXPECT_EQ(world->ground_truth.origin_x(), -7.2);
  EXPECT_EQ(world->ground_truth.origin_y(), -3.2);
  EXPECT_EQ(world->start(), (Point2{0.0, 0.0}));
}

TEST(WorldTest, MixedAlignmentMarker) {
  // x from pixel 15 (cells 8…19), y from pixel 20 (cells 10…21): start (18, 10).
  absl::StatusOr<World> world = WorldFromDareImage(RoomImage(15, 20), "mixed");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->start_cell, (Cell{18, 10}));
  EXPECT_EQ(world->ground_truth.origin_x(), -7.2);
  EXPECT_EQ(world->ground_truth.origin_y(), -4.0);
  EXPECT_EQ(world->start(), (Point2{0.0, 0.0}));
}

TEST(WorldTest, StartIsEleventhMarkerCellNotFirst) {
  // A marker only 12 cells wide in one row: if the rule took another index the column would
  // differ. Marker pixels x 20…43 (cells 10…21), y 30…31 (cell 15) → 12 cells in row 15.
  GrayImage image = Filled(60, 60, kDareFree);
  FillRect(&image, 20, 30, 24, 2, kDareStartMarker);
  absl::StatusOr<World> world = WorldFromDareImage(image, "row");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->start_cell, (Cell{20, 15}));
}

TEST(WorldTest, StartCountsAcrossRowsInRowMajorOrder) {
  // Marker 4 cells wide (pixels 20…27) and 4 rows high (pixels 30…37): cells (10…13, 15…18).
  // Index 10 is the third cell of the third row: (12, 17).
  GrayImage image = Filled(60, 60, kDareFree);
  FillRect(&image, 20, 30, 8, 8, kDareStartMarker);
  absl::StatusOr<World> world = WorldFromDareImage(image, "block");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->start_cell, (Cell{12, 17}));
}

TEST(WorldTest, MinimumDownsampling) {
  GrayImage image = RoomImage(14, 14);
  // One wall pixel inside an otherwise free 2 × 2 block makes the cell occupied.
  image.pixels[static_cast<size_t>(45) * 60 + 41] = kDareWall;  // pixel (41, 45) → cell (20, 22)
  absl::StatusOr<World> world = WorldFromDareImage(image, "min");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->ground_truth.at(20, 22), kOccupied);
  EXPECT_EQ(world->ground_truth.at(21, 22), kFree);
  EXPECT_EQ(world->ground_truth.at(20, 23), kFree);
  EXPECT_EQ(world->free_cells, 399);
}

TEST(WorldTest, Binarisation) {
  GrayImage image = RoomImage(14, 14);
  // Row of test cells at cell row 22 (pixel rows 44…45), cell columns 5…16.
  const uint8_t values[] = {60, 100, 151, 150, 50, 80, 49, 81, 0, 255, 195, 127};
  const uint8_t expected[] = {kFree,     kOccupied, kFree,     kOccupied, kFree, kFree,
                              kOccupied, kOccupied, kOccupied, kFree,     kFree, kOccupied};
  for (int i = 0; i < 12; ++i) FillRect(&image, 2 * (5 + i), 44, 2, 2, values[i]);
  absl::StatusOr<World> world = WorldFromDareImage(image, "bin");
  ASSERT_TRUE(world.ok()) << world.status();
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(world->ground_truth.at(5 + i, 22), expected[i]) << "value " << int{values[i]};
  }
  // 400 free cells before, 6 of the 12 test cells turned occupied.
  EXPECT_EQ(world->free_cells, 394);
  EXPECT_EQ(world->ground_truth.Count(kFree), 394);
}

TEST(WorldTest, OddSizePadsWithZero) {
  // 61 × 61 px, all free except a start marker. Cells: 31 × 31; column 30 and row 30 cover the
  // last pixel plus padding (0), so they are occupied although the pixels are 195.
  GrayImage image = Filled(61, 61, kDareFree);
  FillRect(&image, 20, 20, 25, 25, kDareStartMarker);
  absl::StatusOr<World> world = WorldFromDareImage(image, "odd-size");
  ASSERT_TRUE(world.ok()) << world.status();
  const Grid& gt = world->ground_truth;
  ASSERT_EQ(gt.width(), 31);
  ASSERT_EQ(gt.height(), 31);
  for (int i = 0; i < 31; ++i) {
    EXPECT_EQ(gt.at(30, i), kOccupied) << i;
    EXPECT_EQ(gt.at(i, 30), kOccupied) << i;
  }
  EXPECT_EQ(gt.at(29, 29), kFree);
  EXPECT_EQ(gt.at(0, 0), kFree);
  EXPECT_EQ(world->free_cells, 30 * 30);
  // Marker pixels 20…44: cells 10…21 → start (20, 10).
  EXPECT_EQ(world->start_cell, (Cell{20, 10}));
}

TEST(WorldTest, NonSquareImage) {
  GrayImage image = Filled(80, 50, kDareFree);
  FillRect(&image, 40, 10, 25, 25, kDareStartMarker);
  absl::StatusOr<World> world = WorldFromDareImage(image, "wide");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->ground_truth.width(), 40);
  EXPECT_EQ(world->ground_truth.height(), 25);
  EXPECT_EQ(world->start_cell, (Cell{30, 5}));
  EXPECT_EQ(world->ground_truth.origin_x(), -12.0);
  EXPECT_EQ(world->ground_truth.origin_y(), -2.0);
}

TEST(WorldTest, TooSmallImageIsRejected) {
  absl::StatusOr<World> world = WorldFromDareImage(Filled(3, 3, kDareStartMarker), "tiny");
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(MessageHas(world.status(), "3x3"));
  EXPECT_TRUE(MessageHas(world.status(), "tiny"));
}

TEST(WorldTest, SizeLimits) {
  // 39 px wide is below kMinMapPixels (40); 40 × 40 is accepted.
  EXPECT_EQ(WorldFromDareImage(Filled(39, 60, kDareStartMarker), "narrow").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WorldFromDareImage(Filled(60, 39, kDareStartMarker), "short").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(WorldFromDareImage(Filled(40, 40, kDareStartMarker), "edge").ok());
}

TEST(WorldTest, InconsistentPixelBufferIsRejected) {
  GrayImage image = Filled(60, 60, kDareStartMarker);
  image.pixels.pop_back();
  EXPECT_EQ(WorldFromDareImage(image, "short-buffer").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(WorldTest, MissingMarkerIsRejected) {
  absl::StatusOr<World> world = WorldFromDareImage(Filled(60, 60, kDareFree), "nomarker");
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(MessageHas(world.status(), "start marker"));
  EXPECT_TRUE(MessageHas(world.status(), "nomarker"));
}

TEST(WorldTest, TooSmallMarkerIsRejected) {
  // 6 × 4 px of 208 → 3 × 2 = 6 marker cells (fewer than 11); an odd-aligned 3 × 3 px patch
  // leaves only one 208 cell.
  GrayImage image = Filled(60, 60, kDareFree);
  FillRect(&image, 20, 20, 6, 4, kDareStartMarker);
  FillRect(&image, 41, 41, 3, 3, kDareStartMarker);
  absl::StatusOr<World> world = WorldFromDareImage(image, "small-marker");
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(MessageHas(world.status(), "start marker"));
}

TEST(WorldTest, LoadMissingFile) {
  const std::string path = TempPath("does_not_exist.png");
  std::remove(path.c_str());
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(MessageHas(world.status(), "does_not_exist.png"));
}

TEST(WorldTest, LoadTextFileIsInvalid) {
  const std::string path = TempPath("not_a_png.png");
  {
    std::ofstream out(path, std::ios::trunc);
    out << "this is not a PNG file\n";
  }
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(MessageHas(world.status(), "not_a_png.png"));
}

TEST(WorldTest, LoadRgbPngIsInvalid) {
  const std::string path = TempPath("rgb.png");
  RgbImage rgb;
  rgb.width = 60;
  rgb.height = 60;
  rgb.pixels.assign(60 * 60 * 3, 195);
  ASSERT_TRUE(WriteRgbPng(path, rgb).ok());
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(WorldTest, LoadGrayPngRoundTrip) {
  const std::string path = TempPath("room.png");
  ASSERT_TRUE(WriteGrayPng(path, RoomImage(14, 14)).ok());
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name, "world_test_room.png");  // the file name, not the path
  EXPECT_EQ(world->start_cell, (Cell{17, 7}));
  EXPECT_EQ(world->free_cells, 400);
}

TEST(WorldTest, LoadGrayPngWithoutMarkerIsInvalid) {
  const std::string path = TempPath("nomarker.png");
  ASSERT_TRUE(WriteGrayPng(path, Filled(60, 60, kDareFree)).ok());
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_FALSE(world.ok());
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(MessageHas(world.status(), "start marker"));
}

TEST(WorldTest, GeneratedWorlds) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    absl::StatusOr<World> world = GenerateWorld(seed);
    ASSERT_TRUE(world.ok()) << "seed " << seed << ": " << world.status();
    EXPECT_EQ(world->name, "dungeon-seed-" + std::to_string(seed));
    EXPECT_EQ(world->name, GeneratedWorldName(seed));
    const Grid& gt = world->ground_truth;
    EXPECT_EQ(gt.width(), 250);
    EXPECT_EQ(gt.height(), 250);
    EXPECT_EQ(gt.at(world->start_cell.c, world->start_cell.r), kFree) << seed;
    EXPECT_EQ(world->start(), (Point2{0.0, 0.0})) << seed;
    EXPECT_EQ(gt.Count(kFree), world->free_cells);
    EXPECT_EQ(gt.Count(kFree) + gt.Count(kOccupied), 250 * 250);
    // The wall border: the outer tile ring (12 cells) is wall.
    for (int i = 0; i < 250; ++i) {
      EXPECT_EQ(gt.at(i, 0), kOccupied);
      EXPECT_EQ(gt.at(0, i), kOccupied);
      EXPECT_EQ(gt.at(i, 249), kOccupied);
      EXPECT_EQ(gt.at(249, i), kOccupied);
    }
  }
}

TEST(WorldTest, GeneratedWorldIsDeterministic) {
  absl::StatusOr<World> a = GenerateWorld(7);
  absl::StatusOr<World> b = GenerateWorld(7);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->ground_truth.cells(), b->ground_truth.cells());
  EXPECT_EQ(a->start_cell, b->start_cell);
}

TEST(WorldTest, SharedDareMapOne) {
  const char* shared = std::getenv("HELM_SHARED_DIR");
  if (shared == nullptr || *shared == '\0') GTEST_SKIP() << "HELM_SHARED_DIR not set";
  const std::string path = std::string(shared) + "/maps/dare_train/1.png";
  if (!std::ifstream(path).good()) GTEST_SKIP() << path << " not found";
  absl::StatusOr<World> world = LoadDareMap(path);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name, "1.png");
  EXPECT_EQ(world->start_cell, (Cell{160, 150}));
  EXPECT_EQ(world->ground_truth.origin_x(), -64.0);
  EXPECT_EQ(world->ground_truth.origin_y(), -60.0);
  EXPECT_EQ(world->ground_truth.width(), 250);
  EXPECT_EQ(world->ground_truth.height(), 250);
  EXPECT_EQ(world->free_cells, 22557);
  EXPECT_EQ(world->start(), (Point2{0.0, 0.0}));
}

}  // namespace
}  // namespace helm
