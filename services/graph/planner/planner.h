// Planners: one interface, chosen by name (nearest, greedy, tare_local, optimal, compiled). A
// planner picks the next node each decision step; the environment jumps there (one graph edge per
// step, §9).
#ifndef HELM_SERVICES_MISSION_PLANNER_PLANNER_H_
#define HELM_SERVICES_MISSION_PLANNER_PLANNER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "services/graph/exploration_graph.h"
#include "services/preference/preference.h"

namespace helm {

// What a planner may look at in one step. `ground_truth` (kFree / kOccupied, in the belief's
// frame) may be null; only `optimal` reads it, and fails with FAILED_PRECONDITION without it.
struct PlannerContext {
  const Grid* ground_truth;
  const Grid& belief;
  const ExplorationGraph& graph;
  Point2 robot;
  int step = 0;
};

struct Decision {
  Point2 target;       // next position: a neighbour of the robot's node, or the node itself
  std::string reason;  // one line, for logs and events
};

class PlannerInterface {
 public:
  virtual ~PlannerInterface() = default;
  PlannerInterface(const PlannerInterface&) = delete;
  PlannerInterface& operator=(const PlannerInterface&) = delete;

  virtual std::string name() const = 0;
  // Called once at the start of an episode, after the first scan and graph update.
  virtual absl::Status Reset(const PlannerContext& context) = 0;
  // Chooses the next move. Errors are the planner's internal failures (never "no target": then
  // it stays in place and says so).
  virtual absl::StatusOr<Decision> Decide(const PlannerContext& context) = 0;

 protected:
  PlannerInterface() = default;
};

struct PlannerOptions {
  uint64_t seed = 1;  // for the randomised planners (tare_local, optimal)
  // For `compiled`: the person's preference, compiled (null: plain greedy exploration).
  std::shared_ptr<const StructuredPreference> preference;
};

// The names CreatePlanner accepts, in display order.
const std::vector<std::string>& PlannerNames();

// INVALID_ARGUMENT naming the unknown planner and listing the known ones.
absl::StatusOr<std::unique_ptr<PlannerInterface>> CreatePlanner(const std::string& name,
                                                                const PlannerOptions& options);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_PLANNER_PLANNER_H_
