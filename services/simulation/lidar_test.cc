#include "services/simulation/lidar.h"

#include <cmath>
#include <cstdint>
#include <set>
#include <utility>

#include "common/grid.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

// All cells of a scan as (c, r) pairs; fails the test if a cell is listed twice.
std::set<std::pair<int, int>> CellSet(const Scan& scan) {
  std::set<std::pair<int, int>> out;
  for (const Cell& cell : scan.cells) {
    EXPECT_TRUE(out.insert({cell.c, cell.r}).second) << "duplicate " << cell.c << "," << cell.r;
  }
  return out;
}

// A 120 × 120 ground truth, FREE everywhere, with a closed ring of OCCUPIED cells on columns and
// rows 40 and 60 (a 19 × 19 room, cells 41…59, inside). Outside the ring is FREE too, so any
// write there would be a ray passing through a wall.
Grid RoomWorld() {
  Grid g(120, 120, kFree);
  for (int i = 40; i <= 60; ++i) {
    g.set(i, 40, kOccupied);
    g.set(i, 60, kOccupied);
    g.set(40, i, kOccupied);
    g.set(60, i, kOccupied);
  }
  return g;
}

TEST(LidarTest, ScanRecordsOriginAndUniqueCellsWithTrueValues) {
  const Grid gt = RoomWorld();
  const Scan scan = CastScan(gt, {50, 50});
  EXPECT_EQ(scan.origin, (Cell{50, 50}));
  ASSERT_EQ(scan.cells.size(), scan.values.size());
  CellSet(scan);
  for (size_t i = 0; i < scan.cells.size(); ++i) {
    EXPECT_EQ(scan.values[i], gt.at(scan.cells[i].c, scan.cells[i].r));
  }
}

TEST(LidarTest, SeesWholeSmallRoomAndItsWallsButNothingBehind) {
  const Grid gt = RoomWorld();
  const auto seen = CellSet(CastScan(gt, {50, 50}));
  // Every free cell of the room (at most 12.8 cells away) is seen.
  for (int r = 41; r <= 59; ++r) {
    for (int c = 41; c <= 59; ++c) EXPECT_TRUE(seen.count({c, r})) << c << "," << r;
  }
  // Every wall cell that borders the room is seen (and it is occupied).
  for (int i = 41; i <= 59; ++i) {
    EXPECT_TRUE(seen.count({i, 40})) << i << ",40";
    EXPECT_TRUE(seen.count({i, 60})) << i << ",60";
    EXPECT_TRUE(seen.count({40, i})) << "40," << i;
    EXPECT_TRUE(seen.count({60, i})) << "60," << i;
  }
  // The ring's corners can only be entered from another wall cell (the walk is 4-connected),
  // so they stay unseen.
  EXPECT_FALSE(seen.count({40, 40}));
  EXPECT_FALSE(seen.count({60, 40}));
  EXPECT_FALSE(seen.count({40, 60}));
  EXPECT_FALSE(seen.count({60, 60}));
  // Nothing outside the ring.
  for (const auto& [c, r] : seen) {
    EXPECT_TRUE(c >= 40 && c <= 60 && r >= 40 && r <= 60) << c << "," << r;
  }
  // 19 × 19 room cells + 4 × 19 wall cells.
  EXPECT_EQ(seen.size(), 19u * 19u + 4u * 19u);
}

TEST(LidarTest, FirstOccupiedCellStopsTheRay) {
  // A free field with one vertical wall of two layers at columns 70 and 71; the robot at (50, 60).
  Grid gt(140, 120, kFree);
  for (int r = 0; r < 120; ++r) {
    gt.set(70, r, kOccupied);
    gt.set(71, r, kOccupied);
  }
  const auto seen = CellSet(CastScan(gt, {50, 60}));
  EXPECT_TRUE(seen.count({70, 60}));   // the first wall layer straight ahead is written
  EXPECT_FALSE(seen.count({71, 60}));  // the second one never
  for (const auto& [c, r] : seen) EXPECT_LE(c, 70);
}

TEST(LidarTest, EndCellOfRayIsNotWritten) {
  // A one-cell-wide corridor along +x (row 60, columns 50…119) between walls on rows 59 and 61;
  // the robot at its start (50, 60). Only rays ending at (100, 60) reach column 100 of the
  // corridor: every other ray leaves row 60 earlier and stops on a wall.
  Grid gt(120, 120, kOccupied);
  for (int c = 50; c < 120; ++c) gt.set(c, 60, kFree);
  const auto seen = CellSet(CastScan(gt, {50, 60}));
  for (int c = 50; c <= 99; ++c) EXPECT_TRUE(seen.count({c, 60})) << c;
  EXPECT_FALSE(seen.count({100, 60}));  // 50 cells away: the ray's end cell
  EXPECT_FALSE(seen.count({101, 60}));
  // The walls along the corridor are seen where rays hit them, never beyond column 100.
  for (const auto& [c, r] : seen) EXPECT_LT(c, 100) << c << "," << r;
  // Backwards (−x) the robot faces the wall cell (49, 60) directly.
  EXPECT_TRUE(seen.count({49, 60}));
  EXPECT_FALSE(seen.count({48, 60}));
}

TEST(LidarTest, OpenFieldRangeIsFiftyCells) {
  Grid gt(201, 201, kFree);
  const auto seen = CellSet(CastScan(gt, {100, 100}));
  // On the four axes the 49th cell is written, the 50th (end cell) is not.
  EXPECT_TRUE(seen.count({149, 100}));
  EXPECT_FALSE(seen.count({150, 100}));
  EXPECT_TRUE(seen.count({51, 100}));
  EXPECT_FALSE(seen.count({50, 100}));
  EXPECT_TRUE(seen.count({100, 149}));
  EXPECT_FALSE(seen.count({100, 150}));
  EXPECT_TRUE(seen.count({100, 51}));
  EXPECT_FALSE(seen.count({100, 50}));
  EXPECT_TRUE(seen.count({100, 100}));  // the robot's own cell
  // A line-by-line transcription of §4 (720 rays, 4-connected walk, end cell skipped) run on the
  // same field sees exactly 7753 distinct cells, none farther than 49.74 cells.
  EXPECT_EQ(seen.size(), 7753u);
  for (const auto& [c, r] : seen) {
    const int dx = c - 100;
    const int dy = r - 100;
    EXPECT_LE(std::abs(dx), 49) << c << "," << r;
    EXPECT_LE(std::abs(dy), 49) << c << "," << r;
    EXPECT_LT(std::sqrt(static_cast<double>(dx * dx + dy * dy)), 51.0) << c << "," << r;
  }
  // The disc of radius 45 is fully covered in the open.
  for (int r = 55; r <= 145; ++r) {
    for (int c = 55; c <= 145; ++c) {
      const int dx = c - 100;
      const int dy = r - 100;
      if (dx * dx + dy * dy > 45 * 45) continue;
      EXPECT_TRUE(seen.count({c, r})) << c << "," << r;
    }
  }
}

TEST(LidarTest, ShorterRangeParameter) {
  Grid gt(60, 60, kFree);
  const auto seen = CellSet(CastScan(gt, {30, 30}, 10));
  EXPECT_TRUE(seen.count({39, 30}));
  EXPECT_FALSE(seen.count({40, 30}));
  for (const auto& [c, r] : seen) {
    EXPECT_LE(std::abs(c - 30), 9);
    EXPECT_LE(std::abs(r - 30), 9);
  }
}

TEST(LidarTest, RaysStopAtTheMapEdge) {
  // Robot 3 cells from the left edge of an all-free map: nothing outside is reported and the
  // whole edge column near the robot is seen.
  Grid gt(100, 100, kFree);
  const Scan scan = CastScan(gt, {3, 50});
  const auto seen = CellSet(scan);
  for (const auto& [c, r] : seen) EXPECT_TRUE(gt.Contains(c, r));
  for (int r = 45; r <= 55; ++r) EXPECT_TRUE(seen.count({0, r})) << r;
}

TEST(LidarTest, OccupiedOriginIsWrittenAlone) {
  Grid gt(40, 40, kOccupied);
  const Scan scan = CastScan(gt, {20, 20});
  ASSERT_EQ(scan.cells.size(), 1u);
  EXPECT_EQ(scan.cells[0], (Cell{20, 20}));
  EXPECT_EQ(scan.values[0], kOccupied);
}

TEST(LidarTest, ScanIsDeterministic) {
  const Grid gt = RoomWorld();
  const Scan a = CastScan(gt, {45, 52});
  const Scan b = CastScan(gt, {45, 52});
  ASSERT_EQ(a.cells.size(), b.cells.size());
  for (size_t i = 0; i < a.cells.size(); ++i) {
    EXPECT_EQ(a.cells[i], b.cells[i]);
    EXPECT_EQ(a.values[i], b.values[i]);
  }
}

}  // namespace
}  // namespace helm
