// The protocol's 4-connected error walk between two cells (§4 step 3), shared by the LiDAR rays
// and the line-of-sight test (§7).
#ifndef HELM_COMMON_GRID_WALK_H_
#define HELM_COMMON_GRID_WALK_H_

#include <cstdlib>

#include "common/grid.h"

namespace helm {

// Walks from `from` to `to` never stepping diagonally: e = dx − dy; after visiting a cell, step x
// if e > 0 (e −= 2dy) else step y (e += 2dx). Visits dx + dy + 1 cells and ends on `to`, unless
// `visit(c, r)` returns false, which stops the walk at that cell.
template <typename Visit>
void WalkCells(const Cell& from, const Cell& to, Visit&& visit) {
  int x = from.c;
  int y = from.r;
  const int dx = std::abs(to.c - x);
  const int dy = std::abs(to.r - y);
  int err = dx - dy;
  const int sx = to.c > x ? 1 : -1;
  const int sy = to.r > y ? 1 : -1;
  for (;;) {
    if (!visit(x, y) || (x == to.c && y == to.r)) return;
    if (err > 0) {
      x += sx;
      err -= 2 * dy;
    } else {
      y += sy;
      err += 2 * dx;
    }
  }
}

}  // namespace helm

#endif  // HELM_COMMON_GRID_WALK_H_
