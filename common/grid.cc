#include "common/grid.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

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

absl::Status CheckCellValues(const uint8_t* values, size_t n, absl::string_view field) {
  for (size_t k = 0; k < n; ++k) {
    const uint8_t v = values[k];
    if (v != kFree && v != kOccupied && v != kUnknown) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", k, "]: ", static_cast<int>(v),
                       " is not a cell value (255 free, 1 occupied, 127 unknown)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace helm
