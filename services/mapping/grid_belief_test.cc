#include "services/mapping/grid_belief.h"

#include <cstdint>

#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/simulation/lidar.h"

namespace helm {
namespace {

// 120 × 120 ground truth with origin (-20.0, -20.0), FREE everywhere, and an OCCUPIED ring on
// columns/rows 40 and 60 around a 19 × 19 room.
Grid RoomWorld() {
  Grid g(120, 120, kFree, -20.0, -20.0);
  for (int i = 40; i <= 60; ++i) {
    g.set(i, 40, kOccupied);
    g.set(i, 60, kOccupied);
    g.set(40, i, kOccupied);
    g.set(60, i, kOccupied);
  }
  return g;
}

TEST(GridBeliefTest, StartsUnknownWithTheFrameOfTheGroundTruth) {
  const Grid gt = RoomWorld();
  const GridBelief belief(gt);
  EXPECT_EQ(belief.grid().width(), 120);
  EXPECT_EQ(belief.grid().height(), 120);
  EXPECT_EQ(belief.grid().origin_x(), -20.0);
  EXPECT_EQ(belief.grid().origin_y(), -20.0);
  EXPECT_EQ(belief.grid().Count(kUnknown), 120 * 120);
  EXPECT_EQ(belief.free_cells(), 0);
  EXPECT_EQ(belief.occupied_cells(), 0);
}

TEST(GridBeliefTest, IntegrateHandMadeScan) {
  const Grid frame(5, 5, kFree);
  GridBelief belief(frame);
  Scan scan;
  scan.origin = {2, 2};
  scan.cells = {{2, 2}, {3, 2}, {4, 2}, {2, 3}};
  scan.values = {kFree, kFree, kOccupied, kFree};
  EXPECT_EQ(belief.Integrate(scan), 4);
  EXPECT_EQ(belief.free_cells(), 3);
  EXPECT_EQ(belief.occupied_cells(), 1);
  EXPECT_EQ(belief.grid().at(2, 2), kFree);
  EXPECT_EQ(belief.grid().at(4, 2), kOccupied);
  EXPECT_EQ(belief.grid().at(2, 3), kFree);
  EXPECT_EQ(belief.grid().at(0, 0), kUnknown);
  EXPECT_EQ(belief.grid().Count(kUnknown), 21);
}

TEST(GridBeliefTest, KnownCellsNeverChange) {
  GridBelief belief(Grid(5, 5, kFree));
  Scan first;
  first.cells = {{1, 1}, {2, 1}};
  first.values = {kFree, kOccupied};
  ASSERT_EQ(belief.Integrate(first), 2);
  // A contradicting observation of both known cells and one new cell: only the new one changes.
  Scan second;
  second.cells = {{1, 1}, {2, 1}, {3, 1}};
  second.values = {kOccupied, kFree, kOccupied};
  EXPECT_EQ(belief.Integrate(second), 1);
  EXPECT_EQ(belief.grid().at(1, 1), kFree);
  EXPECT_EQ(belief.grid().at(2, 1), kOccupied);
  EXPECT_EQ(belief.grid().at(3, 1), kOccupied);
  EXPECT_EQ(belief.free_cells(), 1);
  EXPECT_EQ(belief.occupied_cells(), 2);
}

TEST(GridBeliefTest, UnknownObservationChangesNothing) {
  GridBelief belief(Grid(4, 4, kFree));
  Scan scan;
  scan.cells = {{1, 1}};
  scan.values = {kUnknown};
  EXPECT_EQ(belief.Integrate(scan), 0);
  EXPECT_EQ(belief.grid().at(1, 1), kUnknown);
  EXPECT_EQ(belief.free_cells() + belief.occupied_cells(), 0);
}

TEST(GridBeliefTest, IntegrateRoomScanMatchesGroundTruth) {
  const Grid gt = RoomWorld();
  GridBelief belief(gt);
  const Scan scan = CastScan(gt, {50, 50});
  const int changed = belief.Integrate(scan);
  // The room scan sees the 19 × 19 room and the 4 × 19 non-corner wall cells.
  EXPECT_EQ(changed, 19 * 19 + 4 * 19);
  EXPECT_EQ(changed, static_cast<int>(scan.cells.size()));
  EXPECT_EQ(belief.free_cells(), 19 * 19);
  EXPECT_EQ(belief.occupied_cells(), 4 * 19);
  EXPECT_EQ(belief.grid().Count(kFree), belief.free_cells());
  EXPECT_EQ(belief.grid().Count(kOccupied), belief.occupied_cells());
  for (int r = 0; r < 120; ++r) {
    for (int c = 0; c < 120; ++c) {
      const uint8_t b = belief.grid().at(c, r);
      if (b == kUnknown) continue;
      EXPECT_EQ(b, gt.at(c, r)) << c << "," << r;
    }
  }
  EXPECT_EQ(belief.grid().at(40, 40), kUnknown);  // ring corner
  EXPECT_EQ(belief.grid().at(39, 50), kUnknown);  // behind the wall
}

TEST(GridBeliefTest, SecondIdenticalScanChangesNothing) {
  const Grid gt = RoomWorld();
  GridBelief belief(gt);
  const Scan scan = CastScan(gt, {50, 50});
  ASSERT_GT(belief.Integrate(scan), 0);
  const Grid before = belief.grid();
  const int free_before = belief.free_cells();
  const int occupied_before = belief.occupied_cells();
  EXPECT_EQ(belief.Integrate(scan), 0);
  EXPECT_EQ(belief.grid().cells(), before.cells());
  EXPECT_EQ(belief.free_cells(), free_before);
  EXPECT_EQ(belief.occupied_cells(), occupied_before);
}

TEST(GridBeliefTest, OverlappingScansCountOnlyNewCells) {
  const Grid gt = RoomWorld();
  GridBelief belief(gt);
  const int first = belief.Integrate(CastScan(gt, {45, 50}));
  const int second = belief.Integrate(CastScan(gt, {55, 50}));
  EXPECT_GT(first, 0);
  // Both positions see the whole room; the second scan adds only walls the first one missed.
  EXPECT_EQ(belief.free_cells(), 19 * 19);
  EXPECT_EQ(first + second, belief.free_cells() + belief.occupied_cells());
  EXPECT_EQ(belief.grid().Count(kUnknown), 120 * 120 - first - second);
  EXPECT_LE(belief.occupied_cells(), 4 * 19);
}

}  // namespace
}  // namespace helm
