// Renders one exploration episode as a picture in the spirit of the HELM paper's figures:
// the belief map, the trajectory, the graph nodes coloured by utility, start and end marked.
// +y is drawn upward (image row 0 is the largest world y); axes are labelled in metres.
#ifndef HELM_SERVICES_MISSION_EPISODE_RENDER_H_
#define HELM_SERVICES_MISSION_EPISODE_RENDER_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/grid.h"
#include "common/image.h"
#include "common/raster.h"

namespace helm {

struct RenderNode {
  Point2 position;  // world frame, metres
  int utility = 0;  // observable frontier count; 0 = nothing left to see there
  bool visited = false;
};

struct EpisodeRenderInput {
  // Belief grid in the world frame (values kFree / kOccupied / kUnknown); cell (c, r) is centred
  // at grid.WorldOf(c, r).
  const Grid* belief = nullptr;
  std::vector<Point2> trajectory;  // robot positions in visiting order (first = start)
  std::vector<RenderNode> nodes;   // graph nodes to draw
  std::string title;               // drawn at the top, e.g. "1.png  nearest  653.2 m  141 moves"
  int pixels_per_cell = 3;         // scale of the map area
  // Rectangles (world metres, x0 ≤ x1, y0 ≤ y1) outlined over the map, e.g. preferred regions.
  struct Box {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  std::vector<Box> boxes;
  // When set, the colour of cell (c, r) instead of the belief's value colours.
  std::function<Rgb(int c, int r)> cell_colour;
};

// The HELM paper's preference figure: on top, the trajectory so far over the belief, with the
// preferred regions outlined; below, the ground truth coloured by what the belief knows (free
// cells explored green, unexplored red; walls dark), the same regions outlined. Both +y up.
struct PreferenceFigureInput {
  const Grid* belief = nullptr;        // at the moment drawn
  const Grid* ground_truth = nullptr;  // same frame and size as the belief
  std::vector<Point2> trajectory;      // up to that moment
  std::vector<EpisodeRenderInput::Box> regions;
  std::string title;     // top panel
  std::string subtitle;  // bottom panel
};
RgbImage RenderPreferenceFigure(const PreferenceFigureInput& input);

// Draws the picture. Never fails for a non-null belief with positive size; a null or empty belief
// gives a small blank image with the title.
RgbImage RenderEpisode(const EpisodeRenderInput& input);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_EPISODE_RENDER_H_
