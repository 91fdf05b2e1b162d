// The benchmark environment in one process: ground truth + LiDAR (simulation), grid belief
// (mapping) and the exploration graph (graph), stepped exactly as DARE's test loop (§9): the
// robot jumps along one graph edge per decision and senses only on arrival.
#ifndef HELM_SERVICES_MISSION_ENVIRONMENT_H_
#define HELM_SERVICES_MISSION_ENVIRONMENT_H_

#include <vector>

#include "absl/status/status.h"
#include "common/grid.h"
#include "services/graph/exploration_graph.h"
#include "services/mapping/grid_belief.h"
#include "services/simulation/world.h"

namespace helm {

// Coverage test of §9: at most this many ground-truth free cells still unknown.
inline constexpr int kCoverageDoneRemaining = 250;

// The per-step figures of the reference traces (§13), plus the explored ratio.
struct StepState {
  int step = 0;
  Point2 pose;
  double travel_distance = 0.0;  // metres, exact sum of Euclidean edge lengths
  int belief_free = 0;
  int belief_occupied = 0;
  int remaining_free = 0;  // ground-truth free − belief free
  double window_x0 = 0.0;
  double window_y0 = 0.0;
  int window_w = 0;
  int window_h = 0;
  int window_frontiers = 0;
  int global_frontiers = 0;
  GraphTotals totals;
  double explored_ratio = 0.0;  // belief free / ground-truth free, after the scan
};

class ExplorationEnv {
 public:
  // Builds the environment for `world` (kept by reference; must outlive this), scans at the start
  // (twice, as the original) and runs the first graph update (travel 0).
  explicit ExplorationEnv(const World& world);

  // One move: jump to `target`, scan there, update the graph (which adds ‖p_prev − p‖ to the
  // travel distance). INVALID_ARGUMENT if the target is outside the map or not free ground truth.
  absl::Status MoveTo(const Point2& target);

  StepState State() const;
  bool CoverageDone() const { return RemainingFree() <= kCoverageDoneRemaining; }
  bool UtilityDone() const { return graph_.UtilityDone(); }
  int RemainingFree() const { return world_.free_cells - belief_.free_cells(); }

  const World& world() const { return world_; }
  const GridBelief& belief() const { return belief_; }
  const ExplorationGraph& graph() const { return graph_; }
  const Point2& robot() const { return robot_; }
  double travel_distance() const { return travel_; }
  int step() const { return step_; }
  const std::vector<Point2>& trajectory() const { return trajectory_; }

 private:
  void SenseAt(const Point2& p);

  const World& world_;
  GridBelief belief_;
  ExplorationGraph graph_;
  Point2 robot_;
  double travel_ = 0.0;
  int step_ = 0;
  std::vector<Point2> trajectory_;
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_ENVIRONMENT_H_
