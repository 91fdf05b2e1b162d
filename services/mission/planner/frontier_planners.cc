// `nearest` (protocol §10.1) and `greedy` (ours): one-target planners that move one edge along a
// shortest path to the chosen node each step.
#include <string>

#include "absl/strings/str_format.h"
#include "services/mission/planner/internal.h"

namespace helm::planner_internal {
namespace {

class NearestPlanner final : public PlannerInterface {
 public:
  std::string name() const override { return "nearest"; }
  absl::Status Reset(const PlannerContext&) override { return absl::OkStatus(); }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) override {
    const NodeStore& store = ctx.graph.store();
    const int robot = ctx.graph.robot_node();
    if (robot < 0) return Stay(ctx, "robot is not on a graph node");
    const ShortestPathTree tree = Dijkstra(store.adjacency(), robot);
    const int goal = NearestUtilityNode(store, tree);
    if (goal < 0) return Stay(ctx, "no reachable node with utility; staying");
    const GraphNode& g = store.node(goal);
    return Decision{store.node(FirstStep(tree.PathTo(goal))).position,
                    absl::StrFormat("nearest frontier node (%.1f, %.1f) u=%d at %.2f m", g.position.x,
                                    g.position.y, g.utility, tree.dist_cm[goal] / 100.0)};
  }
};

// Greedy: the node maximising utility per metre of path, u / d (0 < d < ∞); ties store order.
class GreedyPlanner final : public PlannerInterface {
 public:
  std::string name() const override { return "greedy"; }
  absl::Status Reset(const PlannerContext&) override { return absl::OkStatus(); }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) override {
    const NodeStore& store = ctx.graph.store();
    const int robot = ctx.graph.robot_node();
    if (robot < 0) return Stay(ctx, "robot is not on a graph node");
    const ShortestPathTree tree = Dijkstra(store.adjacency(), robot);
    int best = -1;
    double best_score = 0.0;
    for (int i = 0; i < store.size(); ++i) {
      const int64_t d = tree.dist_cm[i];
      if (store.node(i).utility <= 0 || d <= 0 || d == kUnreachable) continue;
      const double score = store.node(i).utility / (d / 100.0);
      if (best < 0 || score > best_score) {
        best = i;
        best_score = score;
      }
    }
    if (best < 0) return Stay(ctx, "no reachable node with utility; staying");
    const GraphNode& g = store.node(best);
    return Decision{store.node(FirstStep(tree.PathTo(best))).position,
                    absl::StrFormat("best utility per metre: (%.1f, %.1f) u=%d at %.2f m (%.2f/m)",
                                    g.position.x, g.position.y, g.utility,
                                    tree.dist_cm[best] / 100.0, best_score)};
  }
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeNearest() { return std::make_unique<NearestPlanner>(); }
std::unique_ptr<PlannerInterface> MakeGreedy() { return std::make_unique<GreedyPlanner>(); }

}  // namespace helm::planner_internal
