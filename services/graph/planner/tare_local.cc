// `tare_local` ≈ DARE's ExpertPlanner on the belief graph (protocol §10.2): randomised greedy set
// cover of the observable frontiers, 5 fresh rounds plus a warm start, each priced by the TSP of
// §10.4; the robot moves one edge towards the first stop of the cheapest route.
#include <unordered_map>

#include "absl/strings/str_format.h"
#include "services/graph/planner/internal.h"
#include "services/graph/planner/viewpoint_sampler.h"

namespace helm::planner_internal {
namespace {

constexpr int kFreshRounds = 5;

std::vector<int64_t> SortedKeys(const std::vector<Point2>& points) {
  std::vector<int64_t> keys;
  keys.reserve(points.size());
  for (const Point2& p : points) keys.push_back(DecimetreKey(p));
  std::sort(keys.begin(), keys.end());
  return keys;
}

class TareLocalPlanner final : public PlannerInterface {
 public:
  explicit TareLocalPlanner(uint64_t seed) : sampler_(seed) {}
  std::string name() const override { return "tare_local"; }
  absl::Status Reset(const PlannerContext&) override {
    sampler_.Reset();
    return absl::OkStatus();
  }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) override {
    const NodeStore& store = ctx.graph.store();
    const int robot = ctx.graph.robot_node();
    if (robot < 0) return Stay(ctx, "robot is not on a graph node");

    std::unordered_map<int, ShortestPathTree> trees;
    auto tree_of = [&](int source) -> const ShortestPathTree& {
      auto it = trees.find(source);
      if (it == trees.end()) it = trees.emplace(source, Dijkstra(store.adjacency(), source)).first;
      return it->second;
    };

    SamplerInput in;
    in.robot = robot;
    in.positions = Positions(store);
    for (int i = 0; i < store.size(); ++i) {
      const GraphNode& n = store.node(i);
      if (n.utility <= 0) continue;
      in.candidates.push_back(i);
      in.weights.push_back(n.utility);
      in.frontiers.push_back(SortedKeys(n.frontiers));
    }
    in.distance_cm = [&](int a, int b) { return tree_of(a).dist_cm[b]; };

    // Warm start: replay subtraction < 40 m, sampling subtraction ≤ 40 m (§10.2 step 3).
    const SampledRoute best = sampler_.Plan(in, kFreshRounds, {nullptr, false, true}, false);

    const std::vector<int> viewpoints = RouteViewpoints(best, robot);
    if (best.feasible && !viewpoints.empty()) {
      const std::vector<int> path = tree_of(robot).PathTo(viewpoints.front());
      const GraphNode& g = store.node(viewpoints.front());
      return Decision{store.node(FirstStep(path)).position,
                      absl::StrFormat("route over %d viewpoints, %d m; next stop (%.1f, %.1f) u=%d",
                                      static_cast<int>(viewpoints.size()), best.cost, g.position.x,
                                      g.position.y, g.utility)};
    }
    // Reachable candidates always give a round viewpoints, so no feasible route means every
    // round exceeded the cap: §10.4 says the robot then does not move this step.
    if (!best.feasible && HasReachableCandidate(in, tree_of(robot))) {
      return Stay(ctx, "every sampled route exceeds the 1000 m cap; staying");
    }
    // No viewpoint: fall back to the nearest utility node via A*.
    const int goal = NearestUtilityNode(store, tree_of(robot));
    if (goal < 0) return Stay(ctx, "no reachable node with utility; staying");
    const std::optional<Path> path = AStar(store.adjacency(), in.positions, robot, goal);
    if (!path) return Stay(ctx, "no path to the nearest utility node; staying");
    return Decision{store.node(FirstStep(path->nodes)).position, "no route; nearest utility node"};
  }

 private:
  static bool HasReachableCandidate(const SamplerInput& in, const ShortestPathTree& tree) {
    for (int c : in.candidates) {
      if (tree.Reachable(c) && c != in.robot) return true;
    }
    return false;
  }

  RouteSampler sampler_;
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeTareLocal(uint64_t seed) {
  return std::make_unique<TareLocalPlanner>(seed);
}

}  // namespace helm::planner_internal
