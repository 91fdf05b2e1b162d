#include "services/mission/environment.h"

#include "absl/strings/str_cat.h"
#include "services/graph/geometry.h"
#include "services/simulation/lidar.h"

namespace helm {

ExplorationEnv::ExplorationEnv(const World& world)
    : world_(world), belief_(world.ground_truth), robot_(world.start()) {
  // The original applies the start scan twice; harmless, reproduced for fidelity.
  SenseAt(robot_);
  SenseAt(robot_);
  graph_.Update(belief_.grid(), robot_);
  trajectory_.push_back(robot_);
}

void ExplorationEnv::SenseAt(const Point2& p) {
  belief_.Integrate(CastScan(world_.ground_truth, world_.ground_truth.CellOf(p)));
}

absl::Status ExplorationEnv::MoveTo(const Point2& target) {
  const Cell cell = world_.ground_truth.CellOf(target);
  if (!world_.ground_truth.Contains(cell.c, cell.r) ||
      world_.ground_truth.at(cell.c, cell.r) != kFree) {
    return absl::InvalidArgumentError(absl::StrCat("move target (", target.x, ", ", target.y,
                                                   ") is not a free cell of map '", world_.name,
                                                   "'"));
  }
  SenseAt(target);
  travel_ += Distance(robot_, target);
  robot_ = target;
  graph_.Update(belief_.grid(), robot_);
  ++step_;
  trajectory_.push_back(robot_);
  return absl::OkStatus();
}

StepState ExplorationEnv::State() const {
  StepState s;
  s.step = step_;
  s.pose = robot_;
  s.travel_distance = travel_;
  s.belief_free = belief_.free_cells();
  s.belief_occupied = belief_.occupied_cells();
  s.remaining_free = RemainingFree();
  const Window& w = graph_.window();
  s.window_x0 = w.grid.origin_x();
  s.window_y0 = w.grid.origin_y();
  s.window_w = w.grid.width();
  s.window_h = w.grid.height();
  s.window_frontiers = static_cast<int>(graph_.window_frontiers().size());
  s.global_frontiers = static_cast<int>(Frontiers(belief_.grid()).size());
  s.totals = graph_.Totals();
  s.explored_ratio =
      world_.free_cells > 0 ? static_cast<double>(belief_.free_cells()) / world_.free_cells : 0.0;
  return s;
}

}  // namespace helm
