// `optimal` ≈ DARE's GroundTruthPlanner (protocol §10.3): the §10.2 sampling on a graph built
// once from the ground truth, whose frontier sets shrink as the belief learns the walls. It knows
// the map: a reference for the benchmark only.
#include <unordered_map>

#include "absl/strings/str_format.h"
#include "services/graph/geometry.h"
#include "services/graph/planner/internal.h"
#include "services/graph/planner/viewpoint_sampler.h"

namespace helm::planner_internal {
namespace {

constexpr int kFreshRounds = 10;
constexpr double kGtVoxel = kCellSize;  // 0.4 m thinning of the ground-truth frontier points

std::vector<int64_t> SortedKeys(const std::vector<Point2>& points) {
  std::vector<int64_t> keys;
  keys.reserve(points.size());
  for (const Point2& p : points) keys.push_back(DecimetreKey(p));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

class OptimalPlanner final : public PlannerInterface {
 public:
  explicit OptimalPlanner(uint64_t seed) : sampler_(seed) {}
  std::string name() const override { return "optimal"; }

  absl::Status Reset(const PlannerContext& ctx) override {
    if (ctx.ground_truth == nullptr) {
      return absl::FailedPreconditionError(
          "the optimal planner needs the ground truth (it is a benchmark reference only)");
    }
    const Grid& gt = *ctx.ground_truth;
    // G: FREE kept, every obstacle replaced by UNKNOWN.
    plan_grid_ = Grid(gt.width(), gt.height(), kUnknown, gt.origin_x(), gt.origin_y());
    for (size_t i = 0; i < gt.cells().size(); ++i) {
      if (gt.cells()[i] == kFree) plan_grid_.mutable_cells()[i] = kFree;
    }
    // Quirk (§10.3): 0.4 m thinning still merges neighbouring cells through the float keys.
    const std::vector<Point2> points = Frontiers(plan_grid_, kGtVoxel);
    store_ = NodeStore();
    frontiers_.clear();
    for (const Point2& v : LatticeCandidates(plan_grid_)) {
      const Cell c = plan_grid_.CellOf(v);
      if (!plan_grid_.Contains(c.c, c.r) || plan_grid_.at(c.c, c.r) != kFree) continue;
      store_.Add(v);
      std::vector<Point2> seen;
      for (const Point2& f : points) {
        if (Distance(f, v) < kUtilityRange && !Blocked(v, f, plan_grid_)) seen.push_back(f);
      }
      frontiers_.push_back(SortedKeys(seen));  // initial count not thresholded
    }
    for (int a = 0; a < store_.size(); ++a) {
      const Point2 v = store_.node(a).position;
      for (int i = -kBlockRadius; i <= kBlockRadius; ++i) {
        for (int j = -kBlockRadius; j <= kBlockRadius; ++j) {
          const int b = store_.Find({R1(v.x + i * kNodeResolution), R1(v.y + j * kNodeResolution)});
          if (b <= a) continue;  // each pair once
          if (!Blocked(v, store_.node(b).position, plan_grid_)) store_.Link(a, b);
        }
      }
    }
    trees_.clear();
    trees_.reserve(store_.size());
    for (int a = 0; a < store_.size(); ++a) trees_.push_back(Dijkstra(store_.adjacency(), a));
    positions_ = Positions(store_);
    sampler_.Reset();
    previous_global_ = SortedKeys(Frontiers(ctx.belief));
    return absl::OkStatus();
  }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) override {
    if (store_.size() == 0) return absl::FailedPreconditionError("optimal planner not reset");
    const int robot = store_.Find(ctx.robot);
    if (robot < 0) return Stay(ctx, "robot is not on a ground-truth node");

    // 1. Walls the belief knows become OCCUPIED in G; the remaining GT points are wall-adjacent
    //    free cells whose walls are unseen, minus those the belief already knows as free.
    const Grid& belief = ctx.belief;
    for (size_t i = 0; i < belief.cells().size(); ++i) {
      if (belief.cells()[i] == kOccupied) plan_grid_.mutable_cells()[i] = kOccupied;
    }
    std::vector<Point2> points = Frontiers(plan_grid_, kGtVoxel);
    std::erase_if(points, [&](const Point2& p) {
      const Cell c = belief.CellOf(p);
      return belief.Contains(c.c, c.r) && belief.at(c.c, c.r) == kFree;
    });
    const std::vector<int64_t> current = SortedKeys(points);

    // 2. Shrink each node's set to the current points and add the belief node's observable
    //    frontiers. Nodes at 0 stay 0.
    const NodeStore& bstore = ctx.graph.store();
    SamplerInput in;
    in.robot = robot;
    in.positions = positions_;
    for (int v = 0; v < store_.size(); ++v) {
      std::vector<int64_t>& f = frontiers_[v];
      if (f.empty()) continue;
      std::vector<int64_t> kept;
      std::set_intersection(f.begin(), f.end(), current.begin(), current.end(),
                            std::back_inserter(kept));
      const Point2 pos = store_.node(v).position;
      const int b = bstore.Find(pos);
      if (b >= 0) {
        for (const Point2& q : bstore.node(b).frontiers) {
          if (Distance(q, pos) < kUtilityRange && !Blocked(pos, q, belief)) {
            kept.push_back(DecimetreKey(q));
          }
        }
        std::sort(kept.begin(), kept.end());
        kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
      }
      if (kept.size() <= 1) kept.clear();
      f = std::move(kept);
      // Candidate weights are taken here, before the robot's node is marked visited.
      if (!f.empty()) {
        in.candidates.push_back(v);
        in.weights.push_back(static_cast<int>(f.size()));
      }
    }
    // 3. The robot's node is visited. Quirk (§10.3): its weight was already taken, so it can still
    //    be sampled; it covers nothing and costs 0.
    frontiers_[robot].clear();
    for (int c : in.candidates) in.frontiers.push_back(frontiers_[c]);
    in.distance_cm = [this](int a, int b) { return trees_[a].dist_cm[b]; };

    // 4. Did the (belief) global frontier set change since the last call?
    std::vector<int64_t> global = SortedKeys(Frontiers(belief));
    const bool map_changed = global != previous_global_;
    previous_global_ = std::move(global);

    // Warm-start subtraction < 40 m in both phases; an unchanged map reuses the warm start.
    const SampledRoute best =
        sampler_.Plan(in, kFreshRounds, {nullptr, false, false}, !map_changed);

    const std::vector<int> viewpoints = RouteViewpoints(best, robot);
    if (!best.feasible || viewpoints.empty()) {
      return Stay(ctx, "no ground-truth viewpoint left; staying");
    }
    const std::vector<int> path = trees_[robot].PathTo(viewpoints.front());
    return Decision{store_.node(FirstStep(path)).position,
                    absl::StrFormat("ground-truth route over %d viewpoints, %d m",
                                    static_cast<int>(viewpoints.size()), best.cost)};
  }

 private:
  RouteSampler sampler_;
  Grid plan_grid_;
  NodeStore store_;
  std::vector<std::vector<int64_t>> frontiers_;  // F_v per GT node, sorted keys
  std::vector<ShortestPathTree> trees_;          // all-pairs shortest paths, built once
  std::vector<Point2> positions_;
  std::vector<int64_t> previous_global_;
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeOptimal(uint64_t seed) {
  return std::make_unique<OptimalPlanner>(seed);
}

}  // namespace helm::planner_internal
