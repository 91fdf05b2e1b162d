// `nearest` (protocol §10.1) and `greedy` (ours): one-target planners that pick a goal node from
// the shortest-path tree of the robot's node and move one edge along the path to it each step.
#include <string>

#include "absl/strings/str_format.h"
#include "services/graph/planner/internal.h"

namespace helm::planner_internal {
namespace {

class OneTargetPlanner : public PlannerInterface {
 public:
  absl::Status Reset(const PlannerContext&) override { return absl::OkStatus(); }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) final {
    const NodeStore& store = ctx.graph.store();
    const int robot = ctx.graph.robot_node();
    if (robot < 0) return Stay(ctx, "robot is not on a graph node");
    const ShortestPathTree tree = Dijkstra(store.adjacency(), robot);
    const int goal = ChooseGoal(store, tree);
    if (goal < 0) return Stay(ctx, "no reachable node with utility; staying");
    const GraphNode& g = store.node(goal);
    return Decision{store.node(FirstStep(tree.PathTo(goal))).position,
                    absl::StrFormat("%s (%.1f, %.1f) u=%d at %.2f m", goal_label(), g.position.x,
                                    g.position.y, g.utility, tree.dist_cm[goal] / 100.0)};
  }

 protected:
  // The goal node, or -1 for none. Candidates have u > 0 and 0 < d < ∞.
  virtual int ChooseGoal(const NodeStore& store, const ShortestPathTree& tree) const = 0;
  virtual const char* goal_label() const = 0;
};

class NearestPlanner final : public OneTargetPlanner {
 public:
  std::string name() const override { return "nearest"; }

 private:
  int ChooseGoal(const NodeStore& store, const ShortestPathTree& tree) const override {
    return NearestUtilityNode(store, tree);
  }
  const char* goal_label() const override { return "nearest frontier node"; }
};

// Greedy: the node maximising utility per metre of path, u / d; ties store order.
class GreedyPlanner final : public OneTargetPlanner {
 public:
  std::string name() const override { return "greedy"; }

 private:
  int ChooseGoal(const NodeStore& store, const ShortestPathTree& tree) const override {
    int best = -1;
    double best_score = 0.0;
    for (int i : store.QuadtreeOrder()) {
      const int64_t d = tree.dist_cm[i];
      if (store.node(i).utility <= 0 || d <= 0 || d == kUnreachable) continue;
      const double score = store.node(i).utility / (d / 100.0);
      if (best < 0 || score > best_score) {
        best = i;
        best_score = score;
      }
    }
    return best;
  }
  const char* goal_label() const override { return "best utility per metre"; }
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeNearest() { return std::make_unique<NearestPlanner>(); }
std::unique_ptr<PlannerInterface> MakeGreedy() { return std::make_unique<GreedyPlanner>(); }

}  // namespace helm::planner_internal
