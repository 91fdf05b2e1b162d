#include "services/graph/geometry.h"

#include <cmath>
#include <cstdlib>
#include <unordered_map>

#include "common/grid_walk.h"

namespace helm {

Window CutWindow(const Grid& belief, const Point2& p, double size) {
  const double half = size / 2;
  double ox = p.x - half;
  double oy = p.y - half;
  double tx = ox + size;
  double ty = oy + size;
  const double min_x = belief.origin_x();
  const double min_y = belief.origin_y();
  const double max_x = belief.origin_x() + kCellSize * (belief.width() - 1);
  const double max_y = belief.origin_y() + kCellSize * (belief.height() - 1);
  if (ox < min_x) ox = min_x;
  if (oy < min_y) oy = min_y;
  if (tx > max_x) tx = max_x;
  if (ty > max_y) ty = max_y;
  // Quirk (§5): the +1 starts the window one cell inside even when already on the grid.
  ox = R1((PyFloorDiv(ox, kCellSize) + 1) * kCellSize);
  oy = R1((PyFloorDiv(oy, kCellSize) + 1) * kCellSize);
  tx = R1(PyFloorDiv(tx, kCellSize) * kCellSize);
  ty = R1(PyFloorDiv(ty, kCellSize) * kCellSize);
  const Cell lo = belief.CellOf({ox, oy});
  const Cell hi = belief.CellOf({tx, ty});
  Window w;
  w.c0 = lo.c;
  w.r0 = lo.r;
  w.grid = belief.SubGrid(lo.c, lo.r, hi.c, hi.r, ox, oy);
  return w;
}

std::vector<Point2> FrontierCells(const Grid& g) {
  std::vector<Point2> out;
  const int w = g.width();
  const int h = g.height();
  const auto& cells = g.cells();
  for (int c = 0; c < w; ++c) {
    for (int r = 0; r < h; ++r) {
      if (cells[static_cast<size_t>(r) * w + c] != kFree) continue;
      int unknown = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        const int rr = r + dr;
        if (rr < 0 || rr >= h) continue;
        for (int dc = -1; dc <= 1; ++dc) {
          const int cc = c + dc;
          if ((dr == 0 && dc == 0) || cc < 0 || cc >= w) continue;
          if (cells[static_cast<size_t>(rr) * w + cc] == kUnknown) ++unknown;
        }
      }
      if (unknown >= 2 && unknown <= 7) out.push_back(g.WorldOf(c, r));
    }
  }
  return out;
}

std::vector<Point2> ThinPoints(const std::vector<Point2>& points, double voxel) {
  struct Kept {
    Point2 point;
    double anchor_x;
    double anchor_y;
  };
  std::vector<Kept> kept;
  std::unordered_map<int64_t, size_t> by_key;
  by_key.reserve(points.size() * 2);
  for (const Point2& p : points) {
    // Quirk (§6): truncation toward zero makes key 0 twice as wide, and float error can move a
    // point down a key (4.8 / 1.6 = 2.9999999999999996 → 2).
    const int64_t kx = Trunc(p.x / voxel);
    const int64_t ky = Trunc(p.y / voxel);
    const int64_t key = (kx << 32) ^ (ky & 0xffffffffLL);
    auto [it, inserted] = by_key.try_emplace(key, kept.size());
    if (inserted) {
      kept.push_back({p, static_cast<double>(kx) * voxel, static_cast<double>(ky) * voxel});
      continue;
    }
    Kept& k = kept[it->second];
    const double nx = p.x - k.anchor_x;
    const double ny = p.y - k.anchor_y;
    const double cx = k.point.x - k.anchor_x;
    const double cy = k.point.y - k.anchor_y;
    if (std::sqrt(nx * nx + ny * ny) < std::sqrt(cx * cx + cy * cy)) k.point = p;
  }
  std::vector<Point2> out;
  out.reserve(kept.size());
  for (const Kept& k : kept) out.push_back(k.point);
  return out;
}

bool IsFrontier(const Grid& g, const Point2& q) {
  const Cell cell = g.CellOf(q);
  if (!g.Contains(cell.c, cell.r) || g.at(cell.c, cell.r) != kFree) return false;
  int unknown = 0;
  for (int r = cell.r - 1; r <= cell.r + 1; ++r) {
    for (int c = cell.c - 1; c <= cell.c + 1; ++c) {
      if (g.Contains(c, r) && g.at(c, r) == kUnknown) ++unknown;
    }
  }
  return unknown >= 2 && unknown <= 7;
}

bool Blocked(const Point2& a, const Point2& b, const Grid& g) {
  const Cell end = g.CellOf(b);
  bool blocked = false;
  WalkCells(g.CellOf(a), end, [&](int x, int y) {
    if (!g.Contains(x, y) || (x == end.c && y == end.r)) return false;  // clear
    const uint8_t v = g.at(x, y);
    blocked = v == kOccupied || v == kUnknown;
    return !blocked;
  });
  return blocked;
}

namespace {

// One axis of the §7 lattice: multiples of 4 within [lo, lo + (n−1)·0.4].
std::vector<double> LatticeAxis(double lo, int n) {
  double mn = lo;
  double mx = lo + (n - 1) * kCellSize;
  if (PyMod(mn, kNodeResolution) != 0) mn = (PyFloorDiv(mn, kNodeResolution) + 1) * kNodeResolution;
  if (PyMod(mx, kNodeResolution) != 0) mx = PyFloorDiv(mx, kNodeResolution) * kNodeResolution;
  // np.arange(mn, mx + 0.1, 4): ceil((stop − start)/step) values start + k·step.
  const double count = std::ceil((mx + 0.1 - mn) / kNodeResolution);
  std::vector<double> out;
  for (int k = 0; k < static_cast<int>(count); ++k) out.push_back(R1(mn + k * kNodeResolution));
  return out;
}

}  // namespace

std::vector<Point2> LatticeCandidates(const Grid& g) {
  const std::vector<double> xs = LatticeAxis(g.origin_x(), g.width());
  const std::vector<double> ys = LatticeAxis(g.origin_y(), g.height());
  std::vector<Point2> out;
  out.reserve(xs.size() * ys.size());
  for (double x : xs) {
    for (double y : ys) out.push_back({x, y});
  }
  return out;
}

std::vector<uint8_t> ConnectedFree(const Grid& g, const Cell& seed) {
  const int w = g.width();
  const int h = g.height();
  std::vector<uint8_t> mark(static_cast<size_t>(w) * h, 0);
  if (!g.Contains(seed.c, seed.r) || g.at(seed.c, seed.r) != kFree) return mark;
  const auto& cells = g.cells();
  std::vector<int> stack;
  stack.push_back(seed.r * w + seed.c);
  mark[stack.back()] = 1;
  while (!stack.empty()) {
    const int idx = stack.back();
    stack.pop_back();
    const int r = idx / w;
    const int c = idx % w;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr;
        const int cc = c + dc;
        if (rr < 0 || rr >= h || cc < 0 || cc >= w) continue;
        const int n = rr * w + cc;
        if (mark[n] || cells[n] != kFree) continue;
        mark[n] = 1;
        stack.push_back(n);
      }
    }
  }
  return mark;
}

}  // namespace helm
