#include "services/simulation/lidar.h"

#include <cmath>
#include <cstdlib>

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
    int x = origin.c;
    int y = origin.r;
    const int dx = std::abs(x1 - x);
    const int dy = std::abs(y1 - y);
    int err = dx - dy;
    const int sx = x1 > x ? 1 : -1;
    const int sy = y1 > y ? 1 : -1;
    bool hit = false;
    for (;;) {
      if (!gt.Contains(x, y)) break;
      if (hit) break;
      if (x == x1 && y == y1) break;  // the end cell is never written
      const uint8_t v = gt.at(x, y);
      const size_t idx = static_cast<size_t>(y) * gt.width() + x;
      if (!seen[idx]) {
        seen[idx] = 1;
        scan.cells.push_back({x, y});
        scan.values.push_back(v);
      }
      if (v == kOccupied) hit = true;
      if (err > 0) {
        x += sx;
        err -= 2 * dy;
      } else {
        y += sy;
        err += 2 * dx;
      }
    }
  }
  return scan;
}

}  // namespace helm
