#include "services/simulation/lidar.h"

#include <cmath>

#include "common/grid_walk.h"

namespace helm {

Scan CastScan(const Grid& gt, Cell origin, int range_cells) {
  Scan scan;
  scan.origin = origin;
  std::vector<uint8_t> seen(static_cast<size_t>(gt.width()) * gt.height(), 0);
  const double step = (0.5 / 180.0) * M_PI;
  const double x0 = origin.c;
  const double y0 = origin.r;
  // §4.1: angles by repeated addition while < 2π (exactly 720 rays).
  for (double theta = 0.0; theta < 2.0 * M_PI; theta += step) {
    const int x1 = static_cast<int>(std::nearbyint(x0 + std::cos(theta) * range_cells));
    const int y1 = static_cast<int>(std::nearbyint(y0 + std::sin(theta) * range_cells));
    const Cell end{x1, y1};
    bool hit = false;
    uint32_t written = 0;
    WalkCells(origin, end, [&](int x, int y) {
      // §4 step 4: stop outside the map, after the first occupied cell, or at the end cell
      // (which is never written).
      if (!gt.Contains(x, y) || hit || (x == end.c && y == end.r)) return false;
      const uint8_t v = gt.at(x, y);
      const size_t idx = static_cast<size_t>(y) * gt.width() + x;
      if (!seen[idx]) {
        seen[idx] = 1;
        scan.cells.push_back({x, y});
        scan.values.push_back(v);
      }
      hit = v == kOccupied;
      ++written;
      return true;
    });
    if (written > 0) {
      scan.ray_aims.push_back(end);
      scan.ray_lengths.push_back(written);
      scan.ray_hit.push_back(hit ? 1 : 0);
    }
  }
  return scan;
}

}  // namespace helm
