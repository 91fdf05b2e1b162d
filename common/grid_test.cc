#include "common/grid.h"

#include <cstdint>

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(GridTest, ConstructorFillsAndStoresFrame) {
  const Grid g(5, 3, kUnknown, -1.2, 2.0);
  EXPECT_EQ(g.width(), 5);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.origin_x(), -1.2);
  EXPECT_EQ(g.origin_y(), 2.0);
  EXPECT_EQ(g.cells().size(), 15u);
  EXPECT_EQ(g.Count(kUnknown), 15);
  EXPECT_EQ(g.Count(kFree), 0);
}

TEST(GridTest, RowMajorStorage) {
  Grid g(4, 3, kFree);
  g.set(3, 1, kOccupied);  // column 3, row 1 → index 1 * 4 + 3 = 7
  EXPECT_EQ(g.cells()[7], kOccupied);
  EXPECT_EQ(g.at(3, 1), kOccupied);
  EXPECT_EQ(g.at(1, 3 - 2), kFree);
}

TEST(GridTest, ContainsChecksAllFourEdges) {
  const Grid g(4, 3, kFree);
  EXPECT_TRUE(g.Contains(0, 0));
  EXPECT_TRUE(g.Contains(3, 2));
  EXPECT_FALSE(g.Contains(-1, 0));
  EXPECT_FALSE(g.Contains(0, -1));
  EXPECT_FALSE(g.Contains(4, 0));
  EXPECT_FALSE(g.Contains(0, 3));
}

TEST(GridTest, WorldOfWithReferenceOrigin) {
  // Map 1.png: start cell (160, 150), origin (-64.0, -60.0) → the start is world (0, 0).
  const Grid g(250, 250, kFree, -64.0, -60.0);
  const Point2 start = g.WorldOf(160, 150);
  EXPECT_EQ(start.x, 0.0);
  EXPECT_EQ(start.y, 0.0);
  const Point2 corner = g.WorldOf(0, 0);
  EXPECT_EQ(corner.x, -64.0);
  EXPECT_EQ(corner.y, -60.0);
  const Point2 p = g.WorldOf(161, 140);  // r1(64.4 - 64) = 0.4, r1(56 - 60) = -4.0
  EXPECT_EQ(p.x, 0.4);
  EXPECT_EQ(p.y, -4.0);
  const Point2 far = g.WorldOf(249, 249);  // r1(99.6 - 64) = 35.6, r1(99.6 - 60) = 39.6
  EXPECT_EQ(far.x, 35.6);
  EXPECT_EQ(far.y, 39.6);
}

TEST(GridTest, CellOfWithReferenceOrigin) {
  const Grid g(250, 250, kFree, -64.0, -60.0);
  EXPECT_EQ(g.CellOf({0.0, 0.0}), (Cell{160, 150}));
  EXPECT_EQ(g.CellOf({-4.0, 16.0}), (Cell{150, 190}));
  EXPECT_EQ(g.CellOf({-64.0, -60.0}), (Cell{0, 0}));
  // Rounds to the nearest cell: 0.15 m is 0.375 cells → 160; 0.25 m is 0.625 cells → 161.
  EXPECT_EQ(g.CellOf({0.15, 0.0}).c, 160);
  EXPECT_EQ(g.CellOf({0.25, 0.0}).c, 161);
  // Outside the grid is reported, not clamped.
  const Cell out = g.CellOf({-64.4, 40.0});
  EXPECT_EQ(out.c, -1);
  EXPECT_EQ(out.r, 250);
  EXPECT_FALSE(g.Contains(out.c, out.r));
}

TEST(GridTest, CellWorldRoundTripOverWholeGrid) {
  const Grid g(250, 250, kFree, -64.0, -60.0);
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      const Point2 w = g.WorldOf(c, r);
      ASSERT_EQ(g.CellOf(w), (Cell{c, r})) << "cell " << c << "," << r;
    }
  }
}

TEST(GridTest, RoundTripWithFractionalOrigin) {
  // Origin -r1(37 * 0.4) = -14.8 (x) and -r1(93 * 0.4) = -37.2 (y).
  const Grid g(120, 130, kFree, -14.8, -37.2);
  EXPECT_EQ(g.WorldOf(37, 93), (Point2{0.0, 0.0}));
  EXPECT_EQ(g.CellOf({0.0, 0.0}), (Cell{37, 93}));
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      ASSERT_EQ(g.CellOf(g.WorldOf(c, r)), (Cell{c, r}));
    }
  }
}

TEST(GridTest, SubGridCopiesCellsAndSetsOrigin) {
  Grid g(6, 5, kFree, -2.0, -1.6);
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 6; ++c) g.set(c, r, static_cast<uint8_t>(10 * r + c));
  }
  const Grid s = g.SubGrid(2, 1, 4, 3, -1.2, -1.2);
  ASSERT_EQ(s.width(), 3);
  ASSERT_EQ(s.height(), 3);
  EXPECT_EQ(s.origin_x(), -1.2);
  EXPECT_EQ(s.origin_y(), -1.2);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(s.at(c, r), 10 * (r + 1) + (c + 2)) << c << "," << r;
    }
  }
  // The sub-grid's cell (0, 0) is the same world point as the parent's cell (2, 1).
  EXPECT_EQ(s.WorldOf(0, 0), g.WorldOf(2, 1));
  // Copy, not a view.
  g.set(2, 1, 99);
  EXPECT_EQ(s.at(0, 0), 12);
}

TEST(GridTest, SubGridSingleCellAndFullGrid) {
  Grid g(3, 2, kUnknown);
  g.set(2, 1, kOccupied);
  const Grid one = g.SubGrid(2, 1, 2, 1, 0.8, 0.4);
  ASSERT_EQ(one.width(), 1);
  ASSERT_EQ(one.height(), 1);
  EXPECT_EQ(one.at(0, 0), kOccupied);
  const Grid all = g.SubGrid(0, 0, 2, 1, 0.0, 0.0);
  EXPECT_EQ(all.cells(), g.cells());
}

TEST(GridTest, CountCountsEachValue) {
  Grid g(4, 4, kUnknown);
  g.set(0, 0, kFree);
  g.set(1, 0, kFree);
  g.set(3, 3, kFree);
  g.set(2, 2, kOccupied);
  EXPECT_EQ(g.Count(kFree), 3);
  EXPECT_EQ(g.Count(kOccupied), 1);
  EXPECT_EQ(g.Count(kUnknown), 12);
  EXPECT_EQ(g.Count(42), 0);
}

TEST(GridTest, DistanceAndDecimetreKey) {
  EXPECT_EQ(Distance({0.0, 0.0}, {3.0, 4.0}), 5.0);
  EXPECT_EQ(DecimetreKey({0.4, -4.0}), DecimetreKey({R1(0.1 + 0.3), R1(-3.6 - 0.4)}));
  EXPECT_NE(DecimetreKey({0.4, -4.0}), DecimetreKey({-4.0, 0.4}));
  EXPECT_NE(DecimetreKey({0.0, -0.1}), DecimetreKey({0.0, 0.0}));
  EXPECT_NE(DecimetreKey({-0.1, 0.0}), DecimetreKey({0.0, 0.0}));
}

}  // namespace
}  // namespace helm
