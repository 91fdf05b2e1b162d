#include "services/mission/episode_render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/grid.h"
#include "common/image.h"
#include "common/raster.h"

namespace helm {
namespace {

constexpr Rgb kBackground{255, 255, 255};
constexpr Rgb kInk{20, 20, 20};
constexpr Rgb kFreeColour{255, 255, 255};
constexpr Rgb kOccupiedColour{35, 35, 35};
constexpr Rgb kUnknownColour{165, 165, 165};
constexpr Rgb kPathColour{30, 90, 230};
constexpr Rgb kZeroUtilityColour{115, 115, 115};
constexpr Rgb kVisitedOutline{0, 0, 0};
constexpr Rgb kStartColour{0, 175, 0};
constexpr Rgb kEndColour{225, 0, 0};
constexpr Rgb kRegionColour{150, 0, 190};
constexpr Rgb kExploredColour{120, 200, 120};
constexpr Rgb kUnexploredColour{235, 95, 80};

// The map area is capped at this many pixels by lowering pixels_per_cell (never below 1).
constexpr int64_t kMaxMapPixels = int64_t{64} << 20;

Rgb CellColour(uint8_t v) {
  switch (v) {
    case kFree:
      return kFreeColour;
    case kOccupied:
      return kOccupiedColour;
    case kUnknown:
      return kUnknownColour;
    default:
      return Rgb{v, v, v};
  }
}

Rgb Mix(Rgb a, Rgb b, double t) {
  const auto lerp = [t](uint8_t x, uint8_t y) {
    return static_cast<uint8_t>(std::lround(x + (static_cast<double>(y) - x) * t));
  };
  return Rgb{lerp(a.r, b.r), lerp(a.g, b.g), lerp(a.b, b.b)};
}

// Utility ramp for t in [0, 1]: yellow -> orange -> red.
Rgb Ramp(double t) {
  constexpr Rgb kLow{255, 220, 0};
  constexpr Rgb kMid{250, 130, 0};
  constexpr Rgb kHigh{200, 0, 0};
  t = std::clamp(t, 0.0, 1.0);
  return t < 0.5 ? Mix(kLow, kMid, 2.0 * t) : Mix(kMid, kHigh, 2.0 * t - 1.0);
}

Rgb UtilityColour(int utility, int max_utility) {
  if (utility <= 0) return kZeroUtilityColour;
  if (max_utility <= 1) return Ramp(1.0);
  return Ramp(static_cast<double>(utility - 1) / (max_utility - 1));
}

Rgb Darker(Rgb c) { return Mix(c, Rgb{0, 0, 0}, 0.45); }

// A double pixel coordinate to int, or false when it is not finite. Far-away values are clamped
// to a range the raster primitives clip cheaply.
bool ToPixel(double v, int& out) {
  if (!std::isfinite(v)) return false;
  out = static_cast<int>(std::floor(std::clamp(v, -1.0e7, 1.0e7)));
  return true;
}

std::string MetreLabel(double v) { return absl::StrCat(static_cast<int64_t>(std::lround(v))); }

// Tick values: the multiples of step in [lo, hi].
std::vector<double> Ticks(double lo, double hi, double step) {
  std::vector<double> out;
  for (double k = std::ceil(lo / step); k * step <= hi; k += 1.0) {
    out.push_back(k * step);
    if (out.size() > 10000) break;
  }
  return out;
}

// Layout and world -> image mapping of the map area.
struct MapFrame {
  int left = 0;  // image x of the map's first column
  int top = 0;   // image y of the map's top row (largest world y)
  int width_cells = 0;
  int height_cells = 0;
  int ppc = 1;
  Point2 origin;  // world coordinates of cell (0, 0)

  double PixelX(double x) const { return left + ((x - origin.x) / kCellSize + 0.5) * ppc; }
  double PixelY(double y) const {
    return top + (height_cells - 0.5 - (y - origin.y) / kCellSize) * ppc;
  }
  bool ToImage(const Point2& p, int& x, int& y) const {
    return ToPixel(PixelX(p.x), x) && ToPixel(PixelY(p.y), y);
  }
};

void DrawStartMarker(RgbImage& image, int x, int y, int half) {
  FillRect(image, x - half, y - half, 2 * half + 1, 2 * half + 1, kStartColour);
  DrawRect(image, x - half, y - half, 2 * half + 1, 2 * half + 1, Darker(kStartColour));
}

void DrawEndMarker(RgbImage& image, int x, int y, int half) {
  DrawLine(image, x - half, y - half, x + half, y + half, kEndColour, 2);
  DrawLine(image, x - half, y + half, x + half, y - half, kEndColour, 2);
}

void DrawNode(RgbImage& image, int x, int y, int radius, Rgb fill, bool visited) {
  if (visited) {  // a bold dark ring around a slightly smaller disc
    FillCircle(image, x, y, radius + 1, kVisitedOutline);
    FillCircle(image, x, y, radius - 1, fill);
  } else {
    FillCircle(image, x, y, radius, fill);
    DrawCircle(image, x, y, radius, Darker(fill), 1);
  }
}

RgbImage RenderBlank(const std::string& title) {
  const int pad = 4;
  const int width = std::max(160, TextWidth(title) + 2 * pad);
  const int height = 2 * pad + 2 * TextHeight() + 12;
  RgbImage image = MakeImage(width, height, kBackground);
  DrawText(image, pad, pad, title, kInk);
  DrawText(image, pad, pad + TextHeight() + 8, "(no map)", kZeroUtilityColour);
  return image;
}

}  // namespace

RgbImage RenderEpisode(const EpisodeRenderInput& input) {
  const Grid* belief = input.belief;
  if (belief == nullptr || belief->width() <= 0 || belief->height() <= 0 ||
      belief->cells().size() < static_cast<size_t>(belief->width()) * belief->height()) {
    return RenderBlank(input.title);
  }
  const int w = belief->width();
  const int h = belief->height();
  int ppc = std::clamp(input.pixels_per_cell, 1, 32);
  while (ppc > 1 && static_cast<int64_t>(w) * h * ppc * ppc > kMaxMapPixels) --ppc;
  const int map_w = w * ppc;
  const int map_h = h * ppc;

  // Text and marker sizes.
  const int ts = std::min(map_w, map_h) >= 600 ? 2 : 1;
  const int pad = 4 * ts;
  const int th = TextHeight(ts);
  const int tick_len = 4 * ts;
  const int node_r = std::clamp(ppc, 2, 8);
  const int marker_half = node_r + 2;
  const int marker_size = 2 * marker_half + 1;

  MapFrame frame;
  frame.width_cells = w;
  frame.height_cells = h;
  frame.ppc = ppc;
  frame.origin = belief->WorldOf(0, 0);

  // World extent of the map area (cell edges, not centres).
  const double x_lo = frame.origin.x - 0.5 * kCellSize;
  const double x_hi = frame.origin.x + (w - 0.5) * kCellSize;
  const double y_lo = frame.origin.y - 0.5 * kCellSize;
  const double y_hi = frame.origin.y + (h - 0.5) * kCellSize;

  // Tick step: the smallest 1-2-5 step (>= 1 m, so labels are integers) whose ticks are far
  // enough apart for their labels.
  int label_w = 0;
  for (double v : {x_lo, x_hi, y_lo, y_hi}) {
    label_w = std::max(label_w, TextWidth(MetreLabel(v), ts));
  }
  const double min_spacing = std::max(50.0 * ts, label_w + 10.0 * ts);
  const double px_per_m = ppc / kCellSize;
  double step = 1.0;
  for (double decade = 1.0; decade < 1e9; decade *= 10.0) {
    bool found = false;
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade * px_per_m >= min_spacing) {
        step = m * decade;
        found = true;
        break;
      }
    }
    if (found) break;
  }
  const std::vector<double> x_ticks = Ticks(x_lo, x_hi, step);
  const std::vector<double> y_ticks = Ticks(y_lo, y_hi, step);
  int y_label_w = TextWidth("y (m)", ts) / 2;
  for (double v : y_ticks) y_label_w = std::max(y_label_w, TextWidth(MetreLabel(v), ts));

  // Margins.
  const int left = pad + y_label_w + pad + tick_len + 2;
  const int top = pad + th + pad + th + pad;
  int right = 2 * pad;
  if (!x_ticks.empty()) {
    right = std::max(right, TextWidth(MetreLabel(x_ticks.back()), ts) / 2 + pad);
  }
  const int axis_bottom = top + map_h + 1 + tick_len + pad / 2 + th + pad + th + pad;
  const int legend_row_h = std::max(th, marker_size);
  const int legend_top = axis_bottom + pad;
  const int height = legend_top + 2 * legend_row_h + pad + 2 * pad;

  // Legend contents (to size the image).
  int max_utility = 0;
  for (const RenderNode& n : input.nodes) max_utility = std::max(max_utility, n.utility);
  const std::string max_label = absl::StrCat(std::max(max_utility, 1));
  const int gap = 3 * ts;
  const int item_gap = 12 * ts;
  const int ramp_w = 50 * ts;
  const int legend_row1_w = marker_size + gap + TextWidth("start", ts) + item_gap + marker_size +
                            gap + TextWidth("end", ts) + item_gap + marker_size + gap +
                            TextWidth("path", ts) + item_gap + marker_size + gap +
                            TextWidth("visited", ts);
  const int legend_row2_w = TextWidth("utility", ts) + gap + marker_size + gap +
                            TextWidth("0", ts) + item_gap + TextWidth("1", ts) + gap + ramp_w +
                            gap + TextWidth(max_label, ts);
  const int width = std::max({left + map_w + right, 2 * pad + legend_row1_w,
                              2 * pad + legend_row2_w, 2 * pad + TextWidth(input.title, ts)});

  RgbImage image = MakeImage(width, height, kBackground);
  frame.left = left;
  frame.top = top;

  // Title and the map.
  DrawText(image, pad, pad, input.title, kInk, ts);
  for (int r = 0; r < h; ++r) {
    const int y = top + (h - 1 - r) * ppc;
    for (int c = 0; c < w; ++c) {
      FillRect(image, left + c * ppc, y, ppc, ppc,
               input.cell_colour ? input.cell_colour(c, r) : CellColour(belief->at(c, r)));
    }
  }
  DrawRect(image, left - 1, top - 1, map_w + 2, map_h + 2, kInk);

  // Axes: ticks outside the frame, labels in metres.
  const int x_tick_y = top + map_h + 1;
  for (double v : x_ticks) {
    int x = 0;
    if (!ToPixel(frame.PixelX(v), x)) continue;
    x = std::clamp(x, left, left + map_w - 1);
    DrawLine(image, x, x_tick_y, x, x_tick_y + tick_len - 1, kInk, ts);
    const std::string label = MetreLabel(v);
    DrawText(image, x - TextWidth(label, ts) / 2, x_tick_y + tick_len + pad / 2, label, kInk, ts);
  }
  const std::string x_title = "x (m)";
  DrawText(image, left + map_w / 2 - TextWidth(x_title, ts) / 2,
           x_tick_y + tick_len + pad / 2 + th + pad, x_title, kInk, ts);
  const int y_tick_x = left - 2;
  for (double v : y_ticks) {
    int y = 0;
    if (!ToPixel(frame.PixelY(v), y)) continue;
    y = std::clamp(y, top, top + map_h - 1);
    DrawLine(image, y_tick_x - tick_len + 1, y, y_tick_x, y, kInk, ts);
    const std::string label = MetreLabel(v);
    DrawText(image, y_tick_x - tick_len - pad / 2 - TextWidth(label, ts), y - th / 2, label, kInk,
             ts);
  }
  const std::string y_title = "y (m)";
  DrawText(image, std::max(pad, left - TextWidth(y_title, ts) / 2), top - pad - th, y_title, kInk,
           ts);

  // Region outlines (clipped to the map area).
  for (const EpisodeRenderInput::Box& b : input.boxes) {
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    if (!ToPixel(frame.PixelX(b.x0), x0) || !ToPixel(frame.PixelX(b.x1), x1) ||
        !ToPixel(frame.PixelY(b.y1), y0) || !ToPixel(frame.PixelY(b.y0), y1)) {
      continue;
    }
    x0 = std::clamp(x0, left, left + map_w - 1);
    x1 = std::clamp(x1, left, left + map_w - 1);
    y0 = std::clamp(y0, top, top + map_h - 1);
    y1 = std::clamp(y1, top, top + map_h - 1);
    DrawRect(image, x0, y0, x1 - x0 + 1, y1 - y0 + 1, kRegionColour, ts + 1);
  }

  // Trajectory.
  bool have_prev = false;
  int prev_x = 0;
  int prev_y = 0;
  for (const Point2& p : input.trajectory) {
    int x = 0;
    int y = 0;
    if (!frame.ToImage(p, x, y)) {
      have_prev = false;
      continue;
    }
    if (have_prev) DrawLine(image, prev_x, prev_y, x, y, kPathColour, 2);
    prev_x = x;
    prev_y = y;
    have_prev = true;
  }

  // Nodes, low utility first so the interesting ones stay on top.
  std::vector<const RenderNode*> nodes;
  nodes.reserve(input.nodes.size());
  for (const RenderNode& n : input.nodes) nodes.push_back(&n);
  std::stable_sort(nodes.begin(), nodes.end(), [](const RenderNode* a, const RenderNode* b) {
    return std::max(a->utility, 0) < std::max(b->utility, 0);
  });
  for (const RenderNode* n : nodes) {
    int x = 0;
    int y = 0;
    if (!frame.ToImage(n->position, x, y)) continue;
    DrawNode(image, x, y, node_r, UtilityColour(n->utility, max_utility), n->visited);
  }

  // Start and end.
  if (!input.trajectory.empty()) {
    int x = 0;
    int y = 0;
    if (frame.ToImage(input.trajectory.front(), x, y)) DrawStartMarker(image, x, y, marker_half);
    if (input.trajectory.size() > 1 && frame.ToImage(input.trajectory.back(), x, y)) {
      DrawEndMarker(image, x, y, marker_half);
    }
  }

  // Legend, two rows below the x axis.
  const auto text_y = [&](int row_top) { return row_top + (legend_row_h - th) / 2; };
  const auto mid_y = [&](int row_top) { return row_top + legend_row_h / 2; };
  int row = legend_top;
  int x = pad;
  DrawStartMarker(image, x + marker_half, mid_y(row), marker_half);
  x += marker_size + gap;
  DrawText(image, x, text_y(row), "start", kInk, ts);
  x += TextWidth("start", ts) + item_gap;
  DrawEndMarker(image, x + marker_half, mid_y(row), marker_half);
  x += marker_size + gap;
  DrawText(image, x, text_y(row), "end", kInk, ts);
  x += TextWidth("end", ts) + item_gap;
  DrawLine(image, x, mid_y(row), x + marker_size - 1, mid_y(row), kPathColour, 2);
  x += marker_size + gap;
  DrawText(image, x, text_y(row), "path", kInk, ts);
  x += TextWidth("path", ts) + item_gap;
  DrawNode(image, x + marker_half, mid_y(row), node_r, Ramp(0.5), true);
  x += marker_size + gap;
  DrawText(image, x, text_y(row), "visited", kInk, ts);

  row += legend_row_h + pad;
  x = pad;
  DrawText(image, x, text_y(row), "utility", kInk, ts);
  x += TextWidth("utility", ts) + gap;
  DrawNode(image, x + marker_half, mid_y(row), node_r, kZeroUtilityColour, false);
  x += marker_size + gap;
  DrawText(image, x, text_y(row), "0", kInk, ts);
  x += TextWidth("0", ts) + item_gap;
  DrawText(image, x, text_y(row), "1", kInk, ts);
  x += TextWidth("1", ts) + gap;
  for (int i = 0; i < ramp_w; ++i) {
    FillRect(image, x + i, text_y(row), 1, th, Ramp(static_cast<double>(i) / (ramp_w - 1)));
  }
  x += ramp_w + gap;
  DrawText(image, x, text_y(row), max_label, kInk, ts);

  return image;
}

RgbImage RenderPreferenceFigure(const PreferenceFigureInput& input) {
  EpisodeRenderInput top;
  top.belief = input.belief;
  top.trajectory = input.trajectory;
  top.boxes = input.regions;
  top.title = input.title;
  const RgbImage upper = RenderEpisode(top);
  const Grid* gt = input.ground_truth;
  const Grid* belief = input.belief;
  if (gt == nullptr || belief == nullptr || gt->width() != belief->width() ||
      gt->height() != belief->height()) {
    return upper;
  }
  EpisodeRenderInput bottom;
  bottom.belief = gt;
  bottom.trajectory = input.trajectory;
  bottom.boxes = input.regions;
  bottom.title = input.subtitle;
  bottom.cell_colour = [gt, belief](int c, int r) {
    if (gt->at(c, r) != kFree) return kOccupiedColour;
    return belief->at(c, r) == kUnknown ? kUnexploredColour : kExploredColour;
  };
  const RgbImage lower = RenderEpisode(bottom);
  RgbImage out =
      MakeImage(std::max(upper.width, lower.width), upper.height + lower.height, kBackground);
  for (int y = 0; y < upper.height; ++y) {
    std::copy_n(&upper.pixels[3 * static_cast<size_t>(y) * upper.width], 3 * upper.width,
                &out.pixels[3 * static_cast<size_t>(y) * out.width]);
  }
  for (int y = 0; y < lower.height; ++y) {
    std::copy_n(&lower.pixels[3 * static_cast<size_t>(y) * lower.width], 3 * lower.width,
                &out.pixels[3 * static_cast<size_t>(upper.height + y) * out.width]);
  }
  return out;
}

}  // namespace helm
