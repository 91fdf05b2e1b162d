#include "common/grid.h"

#include <algorithm>

namespace helm {

int Grid::Count(uint8_t v) const {
  return static_cast<int>(std::count(cells_.begin(), cells_.end(), v));
}

Grid Grid::SubGrid(int c0, int r0, int c1, int r1, double origin_x, double origin_y) const {
  const int w = c1 - c0 + 1;
  const int h = r1 - r0 + 1;
  Grid out(w, h, kUnknown, origin_x, origin_y);
  for (int r = 0; r < h; ++r) {
    std::copy_n(cells_.begin() + static_cast<size_t>(r0 + r) * width_ + c0, w,
                out.cells_.begin() + static_cast<size_t>(r) * w);
  }
  return out;
}

}  // namespace helm
