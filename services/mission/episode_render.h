// Renders one exploration episode as a picture in the spirit of the HELM paper's figures:
// the belief map, the trajectory, the graph nodes coloured by utility, start and end marked.
// +y is drawn upward (image row 0 is the largest world y); axes are labelled in metres.
#ifndef HELM_SERVICES_MISSION_EPISODE_RENDER_H_
#define HELM_SERVICES_MISSION_EPISODE_RENDER_H_

#include <string>
#include <vector>

#include "common/grid.h"
#include "common/image.h"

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
};

// Draws the picture. Never fails for a non-null belief with positive size; a null or empty belief
// gives a small blank image with the title.
RgbImage RenderEpisode(const EpisodeRenderInput& input);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_EPISODE_RENDER_H_
