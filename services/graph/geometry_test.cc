#include "services/graph/geometry.h"

#include <cstdint>
#include <vector>

#include "common/grid.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

// A 5 × 5 OCCUPIED grid whose centre (2, 2) is FREE and whose first `unknown` neighbours (in a
// fixed order) are UNKNOWN.
Grid CentreWithUnknownNeighbours(int unknown) {
  Grid g(5, 5, kOccupied, -0.8, -0.8);
  g.set(2, 2, kFree);
  const int offsets[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int k = 0; k < unknown; ++k) g.set(2 + offsets[k][0], 2 + offsets[k][1], kUnknown);
  return g;
}

// ---------------------------------------------------------------- frontier cells (§6)

TEST(GeometryTest, FrontierNeedsTwoToSevenUnknownNeighbours) {
  for (int k = 0; k <= 8; ++k) {
    const std::vector<Point2> f = FrontierCells(CentreWithUnknownNeighbours(k));
    if (k >= 2 && k <= 7) {
      ASSERT_EQ(f.size(), 1u) << k;
      // Cell (2, 2) of a grid with origin (-0.8, -0.8) is world (0, 0).
      EXPECT_EQ(f[0], (Point2{0.0, 0.0})) << k;
    } else {
      EXPECT_TRUE(f.empty()) << k;
    }
  }
}

TEST(GeometryTest, OnlyFreeCellsAreFrontiers) {
  // An OCCUPIED or UNKNOWN cell with 4 UNKNOWN neighbours is not a frontier.
  Grid g = CentreWithUnknownNeighbours(4);
  g.set(2, 2, kOccupied);
  EXPECT_TRUE(FrontierCells(g).empty());
  g.set(2, 2, kUnknown);
  EXPECT_TRUE(FrontierCells(g).empty());
}

TEST(GeometryTest, NeighboursOutsideTheGridAreNotUnknown) {
  // Corner (0, 0) of a 3 × 3 OCCUPIED grid: one UNKNOWN in-grid neighbour is not enough (the five
  // outside neighbours do not count), two are.
  Grid g(3, 3, kOccupied);
  g.set(0, 0, kFree);
  g.set(1, 0, kUnknown);
  EXPECT_TRUE(FrontierCells(g).empty());
  g.set(0, 1, kUnknown);
  const std::vector<Point2> f = FrontierCells(g);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0], (Point2{0.0, 0.0}));
  // A lone FREE cell (1 × 1 grid) has no neighbours at all.
  EXPECT_TRUE(FrontierCells(Grid(1, 1, kFree)).empty());
}

TEST(GeometryTest, FrontierEnumerationIsColumnMajor) {
  // An all-UNKNOWN 5 × 4 grid with origin (1.0, -2.0) and FREE border cells: corners have 3
  // UNKNOWN neighbours, edge cells 5, so all are frontiers.
  Grid g(5, 4, kUnknown, 1.0, -2.0);
  g.set(4, 0, kFree);
  g.set(0, 3, kFree);
  g.set(2, 0, kFree);
  g.set(0, 0, kFree);
  g.set(4, 3, kFree);
  const std::vector<Point2> f = FrontierCells(g);
  const std::vector<Point2> expected = {
      {1.0, -2.0},  // (0, 0)
      {1.0, -0.8},  // (0, 3)
      {1.8, -2.0},  // (2, 0)
      {2.6, -2.0},  // (4, 0)
      {2.6, -0.8},  // (4, 3)
  };
  EXPECT_EQ(f, expected);
}

// ---------------------------------------------------------------- voxel thinning (§6)

TEST(GeometryTest, ThinningKeyZeroIsTwiceAsWide) {
  // -1.2 / 1.6 and 1.2 / 1.6 both truncate to 0: one key, anchor (0, 0), equal distances → the
  // earlier point stays.
  EXPECT_EQ(ThinPoints({{-1.2, 0.0}, {1.2, 0.0}}), (std::vector<Point2>{{-1.2, 0.0}}));
  EXPECT_EQ(ThinPoints({{1.2, 0.0}, {-1.2, 0.0}}), (std::vector<Point2>{{1.2, 0.0}}));
  // 1.6 / 1.6 = 1 is the next key.
  EXPECT_EQ(ThinPoints({{1.2, 0.0}, {1.6, 0.0}}).size(), 2u);
}

TEST(GeometryTest, ThinningClosestToAnchorWins) {
  // Key (0, 0), anchor (0, 0): -0.4 is closer than 1.2 and replaces it in its slot.
  EXPECT_EQ(ThinPoints({{1.2, 0.0}, {-0.4, 0.0}}), (std::vector<Point2>{{-0.4, 0.0}}));
  // Key (1, 1), anchor (1.6, 1.6): (2.0, 2.0) at 0.566 beats (2.8, 1.6) at 1.2 and (1.6, 2.8).
  EXPECT_EQ(ThinPoints({{2.8, 1.6}, {1.6, 2.8}, {2.0, 2.0}}), (std::vector<Point2>{{2.0, 2.0}}));
}

TEST(GeometryTest, ThinningFloatErrorMovesPointDownAKey) {
  // 4.8 / 1.6 = 2.9999999999999996 → key 2 (anchor 3.2), like 3.6 / 1.6 = 2.25; 4.9 → key 3.
  EXPECT_EQ(ThinPoints({{4.8, 0.0}, {3.6, 0.0}}), (std::vector<Point2>{{3.6, 0.0}}));
  EXPECT_EQ(ThinPoints({{4.8, 0.0}, {4.9, 0.0}}).size(), 2u);
  // Mirrored: -4.8 → key -2 (anchor -3.2), shared with -3.3 (0.1 from the anchor).
  EXPECT_EQ(ThinPoints({{-4.8, 0.0}, {-3.3, 0.0}}), (std::vector<Point2>{{-3.3, 0.0}}));
  // Voxel 0.4 (Optimal planner's GT points): 1.2 / 0.4 = 2.9999999999999996 → key 2 like 0.8.
  EXPECT_EQ(ThinPoints({{1.2, 0.0}, {0.8, 0.0}}, 0.4), (std::vector<Point2>{{0.8, 0.0}}));
  EXPECT_EQ(ThinPoints({{1.2, 0.0}, {1.6, 0.0}}, 0.4).size(), 2u);
}

TEST(GeometryTest, ThinningKeepsOrderOfFirstAppearanceOfKeys) {
  // Keys: (2,0), (0,0), (2,0) again → [winner of (2,0), (0,0)].
  const std::vector<Point2> out = ThinPoints({{4.0, 0.0}, {0.4, 0.4}, {3.2, 0.4}});
  EXPECT_EQ(out, (std::vector<Point2>{{3.2, 0.4}, {0.4, 0.4}}));
  // Different y keys are different voxels.
  EXPECT_EQ(ThinPoints({{1.0, 1.0}, {1.0, 2.0}}).size(), 2u);
  EXPECT_TRUE(ThinPoints({}).empty());
}

TEST(GeometryTest, FrontiersThinsFrontierCells) {
  // A FREE column x = 0 (cells c = 0 … 4 at origin 0) next to an UNKNOWN column: five frontier
  // cells at y = 0, 0.4, 0.8, 1.2, 1.6 → y keys 0, 0, 0, 0, 1.
  Grid g(2, 5, kUnknown);
  for (int r = 0; r < 5; ++r) g.set(0, r, kFree);
  // Cells (0, 0) and (0, 4) have 2 UNKNOWN neighbours, the others 3.
  ASSERT_EQ(FrontierCells(g).size(), 5u);
  EXPECT_EQ(Frontiers(g), (std::vector<Point2>{{0.0, 0.0}, {0.0, 1.6}}));
}

// ---------------------------------------------------------------- is_frontier (§6)

TEST(GeometryTest, IsFrontierOnGlobalGrid) {
  // 6 × 6 grid at origin (-1.2, -1.2); cell (3, 3) is world (0, 0).
  Grid g(6, 6, kOccupied, -1.2, -1.2);
  g.set(3, 3, kFree);
  EXPECT_FALSE(IsFrontier(g, {0.0, 0.0}));  // 0 unknown
  g.set(2, 2, kUnknown);
  EXPECT_FALSE(IsFrontier(g, {0.0, 0.0}));  // 1
  g.set(4, 4, kUnknown);
  EXPECT_TRUE(IsFrontier(g, {0.0, 0.0}));  // 2
  for (int r = 2; r <= 4; ++r) {
    for (int c = 2; c <= 4; ++c) {
      if (c != 3 || r != 3) g.set(c, r, kUnknown);
    }
  }
  EXPECT_FALSE(IsFrontier(g, {0.0, 0.0}));  // 8
  g.set(4, 4, kFree);
  EXPECT_TRUE(IsFrontier(g, {0.0, 0.0}));  // 7
  // Not FREE → not a frontier; outside → not a frontier.
  EXPECT_FALSE(IsFrontier(g, {-0.4, -0.4}));
  EXPECT_FALSE(IsFrontier(g, {5.0, 0.0}));
  EXPECT_FALSE(IsFrontier(g, {-1.6, 0.0}));
}

TEST(GeometryTest, IsFrontierClipsAtTheBorder) {
  Grid g(3, 3, kOccupied);
  g.set(0, 0, kFree);
  g.set(1, 1, kUnknown);
  EXPECT_FALSE(IsFrontier(g, {0.0, 0.0}));
  g.set(0, 1, kUnknown);
  EXPECT_TRUE(IsFrontier(g, {0.0, 0.0}));
}

// ---------------------------------------------------------------- line of sight (§7)

TEST(GeometryTest, BlockedAlongAStraightWalk) {
  Grid g(10, 10, kFree);     // origin (0, 0): cell (c, r) is (0.4c, 0.4r)
  const Point2 a{0.4, 0.4};  // cell (1, 1)
  const Point2 b{3.2, 0.4};  // cell (8, 1)
  EXPECT_FALSE(Blocked(a, b, g));
  g.set(4, 1, kOccupied);
  EXPECT_TRUE(Blocked(a, b, g));
  EXPECT_TRUE(Blocked(b, a, g));
  g.set(4, 1, kUnknown);  // unknown blocks too
  EXPECT_TRUE(Blocked(a, b, g));
  g.set(4, 1, kFree);
  g.set(4, 2, kOccupied);  // next to the line, not on it
  EXPECT_FALSE(Blocked(a, b, g));
}

TEST(GeometryTest, BlockedTestsStartCellButNeverEndCell) {
  Grid g(10, 10, kFree);
  const Point2 a{0.4, 0.4};
  const Point2 b{3.2, 0.4};
  g.set(8, 1, kOccupied);  // cell(b)
  EXPECT_FALSE(Blocked(a, b, g));
  g.set(8, 1, kUnknown);
  EXPECT_FALSE(Blocked(a, b, g));
  g.set(1, 1, kOccupied);  // cell(a)
  EXPECT_TRUE(Blocked(a, b, g));
  // a == b: the first cell visited is cell(b), so it is never tested.
  EXPECT_FALSE(Blocked(a, a, g));
}

TEST(GeometryTest, BlockedUsesFourConnectedWalkStartingWithY) {
  // From cell (0, 0) to (2, 2): e = 0 → y step first; visits (0,0) (0,1) (1,1) (1,2) (2,2).
  Grid g(4, 4, kFree);
  const Point2 a{0.0, 0.0};
  const Point2 b{0.8, 0.8};
  g.set(1, 0, kOccupied);
  g.set(2, 1, kOccupied);
  EXPECT_FALSE(Blocked(a, b, g));  // (1, 0) and (2, 1) are not on the walk
  g.set(0, 1, kOccupied);
  EXPECT_TRUE(Blocked(a, b, g));
  g.set(0, 1, kFree);
  g.set(1, 2, kUnknown);
  EXPECT_TRUE(Blocked(a, b, g));
}

TEST(GeometryTest, LeavingTheGridIsClear) {
  Grid g(10, 10, kFree);
  // cell(b) = (15, 1) is outside: the walk leaves the grid at (10, 1) and reports clear.
  EXPECT_FALSE(Blocked({0.4, 0.4}, {6.0, 0.4}, g));
  g.set(5, 1, kOccupied);
  EXPECT_TRUE(Blocked({0.4, 0.4}, {6.0, 0.4}, g));
}

TEST(GeometryTest, BlockedWithWorldOrigin) {
  // Origin (-2.0, -2.0): world (0, 0) is cell (5, 5), (2.0, 0.0) is cell (10, 5).
  Grid g(12, 12, kFree, -2.0, -2.0);
  g.set(7, 5, kOccupied);
  EXPECT_TRUE(Blocked({0.0, 0.0}, {2.0, 0.0}, g));
  EXPECT_FALSE(Blocked({0.0, 0.4}, {2.0, 0.4}, g));
}

// ---------------------------------------------------------------- window (§5)

TEST(GeometryTest, UnclippedWindow) {
  // 400 × 400 grid at origin (-80, -80); p = (0, 0): o = -48 → (-48 // 0.4 + 1)·0.4 = -47.6,
  // t = 48 → (48 // 0.4)·0.4 = 47.6 → cells 81…319.
  Grid belief(400, 400, kUnknown, -80.0, -80.0);
  belief.set(81, 81, kFree);
  belief.set(319, 319, kOccupied);
  belief.set(80, 81, kOccupied);
  const Window w = CutWindow(belief, {0.0, 0.0});
  EXPECT_EQ(w.grid.width(), 239);
  EXPECT_EQ(w.grid.height(), 239);
  EXPECT_EQ(w.grid.origin_x(), -47.6);
  EXPECT_EQ(w.grid.origin_y(), -47.6);
  EXPECT_EQ(w.c0, 81);
  EXPECT_EQ(w.r0, 81);
  EXPECT_EQ(w.grid.at(0, 0), kFree);
  EXPECT_EQ(w.grid.at(238, 238), kOccupied);
  EXPECT_EQ(w.grid.Count(kOccupied), 1);
  EXPECT_EQ(w.grid.WorldOf(0, 0), belief.WorldOf(81, 81));
}

TEST(GeometryTest, UnclippedWindowAwayFromOrigin) {
  Grid belief(400, 400, kUnknown, -80.0, -80.0);
  // p = (4, -8): origin p - 47.6 = (-43.6, -55.6), global cell (91, 61), 239 × 239.
  const Window a = CutWindow(belief, {4.0, -8.0});
  EXPECT_EQ(a.grid.origin_x(), -43.6);
  EXPECT_EQ(a.grid.origin_y(), -55.6);
  EXPECT_EQ(a.c0, 91);
  EXPECT_EQ(a.r0, 61);
  EXPECT_EQ(a.grid.width(), 239);
  EXPECT_EQ(a.grid.height(), 239);
  // p = (1.2, -3.6): the float details give (-46.4, -51.2) and 240 × 239 cells
  // (-46.8 // 0.4 = -117, 49.2 // 0.4 = 123).
  const Window b = CutWindow(belief, {1.2, -3.6});
  EXPECT_EQ(b.grid.origin_x(), -46.4);
  EXPECT_EQ(b.grid.origin_y(), -51.2);
  EXPECT_EQ(b.c0, 84);
  EXPECT_EQ(b.r0, 72);
  EXPECT_EQ(b.grid.width(), 240);
  EXPECT_EQ(b.grid.height(), 239);
}

TEST(GeometryTest, WindowClippedAtLowEdgeStartsOneCellInside) {
  // 200 × 200 grid at (-20, -30): o is clipped to the grid origin, then snapped one cell inside.
  Grid belief(200, 200, kUnknown, -20.0, -30.0);
  for (int i = 0; i < 200; ++i) {
    belief.set(0, i, kOccupied);
    belief.set(i, 0, kOccupied);
  }
  const Window w = CutWindow(belief, {0.0, 0.0});
  EXPECT_EQ(w.grid.origin_x(), -19.6);
  EXPECT_EQ(w.grid.origin_y(), -29.6);
  EXPECT_EQ(w.c0, 1);
  EXPECT_EQ(w.r0, 1);
  EXPECT_EQ(w.grid.width(), 169);         // columns 1 … 169 (t = 47.6)
  EXPECT_EQ(w.grid.height(), 194);        // rows 1 … 194 (t = 47.6)
  EXPECT_EQ(w.grid.Count(kOccupied), 0);  // row 0 and column 0 are never in the window
  // Same with an origin that is not a multiple of the 4 m lattice.
  const Grid other(200, 200, kUnknown, -20.4, -30.8);
  const Window v = CutWindow(other, {0.0, 0.0});
  EXPECT_EQ(v.grid.origin_x(), -20.0);
  EXPECT_EQ(v.grid.origin_y(), -30.4);
  EXPECT_EQ(v.c0, 1);
  EXPECT_EQ(v.r0, 1);
  EXPECT_EQ(v.grid.width(), 170);
  EXPECT_EQ(v.grid.height(), 196);
}

TEST(GeometryTest, WindowClippedOnAllSides) {
  // 120 × 150 grid at (-20, -30): max (27.6, 29.6), both below p + 48.
  const Grid belief(120, 150, kUnknown, -20.0, -30.0);
  const Window w = CutWindow(belief, {0.0, 0.0});
  EXPECT_EQ(w.grid.origin_x(), -19.6);
  EXPECT_EQ(w.grid.origin_y(), -29.6);
  EXPECT_EQ(w.grid.width(), 118);   // columns 1 … 118 (27.6 // 0.4 = 68 → 27.2 → cell 118)
  EXPECT_EQ(w.grid.height(), 148);  // rows 1 … 148
}

TEST(GeometryTest, ReferenceWindowOfMapOne) {
  // 1.png: 250 × 250 cells, origin (-64, -60), robot at (0, 0): window (-47.6, -47.6), 209 × 219.
  const Grid belief(250, 250, kUnknown, -64.0, -60.0);
  const Window w = CutWindow(belief, {0.0, 0.0});
  EXPECT_EQ(w.grid.origin_x(), -47.6);
  EXPECT_EQ(w.grid.origin_y(), -47.6);
  EXPECT_EQ(w.grid.width(), 209);
  EXPECT_EQ(w.grid.height(), 219);
  EXPECT_EQ(w.c0, 41);
  EXPECT_EQ(w.r0, 31);
  // 10.png: origin (-34.0, -65.2): clipped in x only → (-33.6, -47.6), 204 × 206.
  const Window v = CutWindow(Grid(250, 250, kUnknown, -34.0, -65.2), {0.0, 0.0});
  EXPECT_EQ(v.grid.origin_x(), -33.6);
  EXPECT_EQ(v.grid.origin_y(), -47.6);
  EXPECT_EQ(v.grid.width(), 204);
  EXPECT_EQ(v.grid.height(), 206);
}

// ---------------------------------------------------------------- lattice (§7)

TEST(GeometryTest, LatticeOfReferenceWindow) {
  // x: -47.6 → -44 … 35.6 → 32 (20 values); y: -47.6 → -44 … 39.6 → 36 (21 values).
  const Grid win(209, 219, kUnknown, -47.6, -47.6);
  const std::vector<Point2> c = LatticeCandidates(win);
  ASSERT_EQ(c.size(), 20u * 21u);
  EXPECT_EQ(c.front(), (Point2{-44.0, -44.0}));
  EXPECT_EQ(c[1], (Point2{-44.0, -40.0}));
  EXPECT_EQ(c[20], (Point2{-44.0, 36.0}));
  EXPECT_EQ(c[21], (Point2{-40.0, -44.0}));
  EXPECT_EQ(c.back(), (Point2{32.0, 36.0}));
  // (0, 0) is a candidate: x index 11, y index 11.
  EXPECT_EQ(c[11 * 21 + 11], (Point2{0.0, 0.0}));
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c[i].x, -44.0 + 4.0 * static_cast<double>(i / 21)) << i;
    EXPECT_EQ(c[i].y, -44.0 + 4.0 * static_cast<double>(i % 21)) << i;
  }
}

TEST(GeometryTest, LatticeIncludesBoundsOnMultiplesOfFour) {
  // x from -8.0 to -8 + 20·0.4 = 0.0, both multiples of 4 → -8, -4, 0; y 4.0 … 8.0 → 4, 8.
  const Grid g(21, 11, kUnknown, -8.0, 4.0);
  const std::vector<Point2> c = LatticeCandidates(g);
  const std::vector<Point2> expected = {{-8.0, 4.0}, {-8.0, 8.0}, {-4.0, 4.0},
                                        {-4.0, 8.0}, {0.0, 4.0},  {0.0, 8.0}};
  EXPECT_EQ(c, expected);
  // One cell shorter in x: -8 … -0.4 → -8, -4.
  EXPECT_EQ(LatticeCandidates(Grid(20, 11, kUnknown, -8.0, 4.0)).size(), 4u);
  // A window narrower than the lattice spacing between two multiples: no candidates.
  EXPECT_TRUE(LatticeCandidates(Grid(5, 5, kUnknown, 0.4, 0.4)).empty());
}

TEST(GeometryTest, LatticeOfClippedWindow) {
  // The 10.png window: (-33.6, -47.6), 204 × 206 → x -32 … 44 (20), y -44 … 32 (20).
  const std::vector<Point2> c = LatticeCandidates(Grid(204, 206, kUnknown, -33.6, -47.6));
  ASSERT_EQ(c.size(), 400u);
  EXPECT_EQ(c.front(), (Point2{-32.0, -44.0}));
  EXPECT_EQ(c.back(), (Point2{44.0, 32.0}));
}

// ---------------------------------------------------------------- connectivity (§7)

TEST(GeometryTest, ConnectedFreeUsesEightConnectivity) {
  Grid g(5, 5, kOccupied);
  g.set(0, 0, kFree);
  g.set(1, 1, kFree);  // diagonal to (0, 0)
  g.set(2, 2, kFree);
  g.set(2, 3, kFree);
  g.set(3, 3, kUnknown);  // unknown never connects
  g.set(4, 4, kFree);
  g.set(4, 0, kFree);  // isolated
  const std::vector<uint8_t> m = ConnectedFree(g, {0, 0});
  ASSERT_EQ(m.size(), 25u);
  auto in = [&](int c, int r) { return m[static_cast<size_t>(r) * 5 + c] != 0; };
  EXPECT_TRUE(in(0, 0));
  EXPECT_TRUE(in(1, 1));
  EXPECT_TRUE(in(2, 2));
  EXPECT_TRUE(in(2, 3));
  EXPECT_FALSE(in(3, 3));
  EXPECT_FALSE(in(4, 4));
  EXPECT_FALSE(in(4, 0));
  int total = 0;
  for (uint8_t v : m) total += v != 0;
  EXPECT_EQ(total, 4);
  // Seeding the isolated cell marks only it.
  const std::vector<uint8_t> iso = ConnectedFree(g, {4, 4});
  int n = 0;
  for (uint8_t v : iso) n += v != 0;
  EXPECT_EQ(n, 1);
  EXPECT_NE(iso[24], 0);
}

TEST(GeometryTest, ConnectedFreeWithBadSeedIsEmpty) {
  Grid g(4, 4, kFree);
  g.set(1, 1, kOccupied);
  g.set(2, 2, kUnknown);
  for (const Cell seed : {Cell{1, 1}, Cell{2, 2}, Cell{-1, 0}, Cell{4, 0}}) {
    const std::vector<uint8_t> m = ConnectedFree(g, seed);
    ASSERT_EQ(m.size(), 16u);
    for (uint8_t v : m) EXPECT_EQ(v, 0);
  }
  const std::vector<uint8_t> all = ConnectedFree(g, {0, 0});
  int n = 0;
  for (uint8_t v : all) n += v != 0;
  EXPECT_EQ(n, 14);
}

}  // namespace
}  // namespace helm
