// Occupancy grids and the world frame of the benchmark protocol (§3).
#ifndef HELM_COMMON_GRID_H_
#define HELM_COMMON_GRID_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "common/pyfloat.h"

namespace helm {

// Cell values of the protocol (§1). Ground truth uses only kFree / kOccupied.
inline constexpr uint8_t kFree = 255;
inline constexpr uint8_t kOccupied = 1;
inline constexpr uint8_t kUnknown = 127;

// INVALID_ARGUMENT naming `field` and the first offending index unless every value is one of the
// three above.
absl::Status CheckCellValues(const uint8_t* values, size_t n, absl::string_view field);

inline constexpr double kCellSize = 0.4;  // metres per cell

// A point in the world frame, metres. +x = increasing column, +y = increasing row (§3).
struct Point2 {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const Point2& a, const Point2& b) { return a.x == b.x && a.y == b.y; }
};

inline double Distance(const Point2& a, const Point2& b) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

// Exact key of a coordinate that went through R1 (a multiple of 0.1 m): two R1 results are the
// same double iff their keys are equal.
inline int64_t DecimetreKey(const Point2& p) {
  const int64_t kx = static_cast<int64_t>(std::nearbyint(p.x * 10.0));
  const int64_t ky = static_cast<int64_t>(std::nearbyint(p.y * 10.0));
  return (kx << 32) ^ (ky & 0xffffffffLL);
}

struct Cell {
  int c = 0;  // column (x index)
  int r = 0;  // row (y index)
  friend bool operator==(const Cell& a, const Cell& b) { return a.c == b.c && a.r == b.r; }
};

// A row-major grid of cell values with a world origin: cell (c, r) has world coordinates
// (R1(c*0.4 + origin_x), R1(r*0.4 + origin_y)). Value type; cheap to move.
class Grid {
 public:
  Grid() = default;
  Grid(int width, int height, uint8_t fill, double origin_x = 0.0, double origin_y = 0.0)
      : width_(width),
        height_(height),
        origin_x_(origin_x),
        origin_y_(origin_y),
        cells_(static_cast<size_t>(width) * height, fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  double origin_x() const { return origin_x_; }
  double origin_y() const { return origin_y_; }
  void set_origin(double x, double y) {
    origin_x_ = x;
    origin_y_ = y;
  }

  bool Contains(int c, int r) const { return c >= 0 && r >= 0 && c < width_ && r < height_; }
  uint8_t at(int c, int r) const { return cells_[static_cast<size_t>(r) * width_ + c]; }
  void set(int c, int r, uint8_t v) { cells_[static_cast<size_t>(r) * width_ + c] = v; }
  const std::vector<uint8_t>& cells() const { return cells_; }
  std::vector<uint8_t>& mutable_cells() { return cells_; }

  // World → cell (§3): rint((x − ox)/0.4). May lie outside the grid; check with Contains().
  Cell CellOf(const Point2& p) const {
    return {static_cast<int>(Rint((p.x - origin_x_) / kCellSize)),
            static_cast<int>(Rint((p.y - origin_y_) / kCellSize))};
  }
  // Cell → world (§3): multiply, add, round to one decimal.
  Point2 WorldOf(int c, int r) const {
    return {R1(c * kCellSize + origin_x_), R1(r * kCellSize + origin_y_)};
  }

  // Number of cells equal to v.
  int Count(uint8_t v) const;

  // Inclusive sub-grid [c0..c1] × [r0..r1] with the given world origin.
  Grid SubGrid(int c0, int r0, int c1, int r1, double origin_x, double origin_y) const;

 private:
  int width_ = 0;
  int height_ = 0;
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
  std::vector<uint8_t> cells_;
};

}  // namespace helm

#endif  // HELM_COMMON_GRID_H_
