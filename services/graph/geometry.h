// Grid geometry of the protocol shared by the graph modules: the local window (§5), frontier
// cells and voxel thinning (§6), line of sight (§7) and the viewpoint lattice (§7).
#ifndef HELM_SERVICES_GRAPH_GEOMETRY_H_
#define HELM_SERVICES_GRAPH_GEOMETRY_H_

#include <vector>

#include "common/grid.h"

namespace helm {

inline constexpr double kNodeResolution = 4.0;           // lattice spacing, m
inline constexpr double kFrontierVoxel = 4 * kCellSize;  // 1.6 m (computed as 4·0.4)
inline constexpr double kUpdatingMapSize = 96.0;         // window side before clipping, m
inline constexpr double kUtilityRange = 16.0;            // 0.8 · sensor range, strict <
inline constexpr double kUtilityRefreshRadius = 40.0;    // ≤
inline constexpr double kEdgeRefreshRadius = 24.0;       // strict <
inline constexpr int kMinUtility = 1;                    // u ≤ 1 is set to 0

// The local window of §5: a copy of the belief around `p` with its own world origin, plus where
// it sits in the global grid.
struct Window {
  Grid grid;
  int c0 = 0;  // global column of the window's column 0
  int r0 = 0;  // global row of the window's row 0
};
Window CutWindow(const Grid& belief, const Point2& p, double size = kUpdatingMapSize);

// Frontier cells of §6 (FREE with 2…7 UNKNOWN among the 8 neighbours, outside counts as not
// unknown), in column-major order, as world coordinates of the grid's own origin.
std::vector<Point2> FrontierCells(const Grid& grid);

// Voxel thinning of §6: key (trunc(x/s), trunc(y/s)); per key the point closest to key·s,
// ties keep the earliest. Returned in order of first appearance of each key.
std::vector<Point2> ThinPoints(const std::vector<Point2>& points, double voxel = kFrontierVoxel);

// F = thinned frontier cells of a grid (F_win on a window, F_glob on the whole belief).
inline std::vector<Point2> Frontiers(const Grid& grid, double voxel = kFrontierVoxel) {
  return ThinPoints(FrontierCells(grid), voxel);
}

// §6 is_frontier(q): q's cell is FREE and its 3 × 3 block (clipped at the border) holds 2…7
// UNKNOWN cells. Points outside the grid are not frontiers.
bool IsFrontier(const Grid& grid, const Point2& q);

// §7 line of sight: 4-connected walk from cell(a) to cell(b); leaving the grid or reaching
// cell(b) → clear; any other visited cell (cell(a) included) OCCUPIED or UNKNOWN → blocked.
bool Blocked(const Point2& a, const Point2& b, const Grid& grid);

// §7 lattice candidates of a grid: multiples of 4 m inside its extent, x-major (for each x, all
// y ascending), R1-rounded.
std::vector<Point2> LatticeCandidates(const Grid& grid);

// 8-connected labelling of FREE cells; returns, per cell, 1 where the cell is in the component
// containing `seed` (all 0 if the seed is not a FREE cell of the grid).
std::vector<uint8_t> ConnectedFree(const Grid& grid, const Cell& seed);

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_GEOMETRY_H_
