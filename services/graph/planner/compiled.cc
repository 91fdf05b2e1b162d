// `compiled`: the structured preference drives a fast planner every step. The base is `greedy`
// (utility per metre of path). Stages take precedence in order: the robot heads for the current
// stage's regions (path plus three times the remaining distance), then explores them through the
// goals that can see their frontier, and moves on when none is left and the regions stopped
// growing; a finished stage is never returned to on purpose. After the last stage the whole map is
// explored. Goals inside an avoid region are taken only when no other goal is left; with
// avoid_revisit a goal already visited counts half.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_format.h"
#include "services/graph/geometry.h"
#include "services/graph/planner/internal.h"

namespace helm::planner_internal {
namespace {

class CompiledPlanner final : public PlannerInterface {
 public:
  explicit CompiledPlanner(std::shared_ptr<const StructuredPreference> p) : p_(std::move(p)) {}
  std::string name() const override { return "compiled"; }
  absl::Status Reset(const PlannerContext&) override {
    stage_ = 0;
    reached_ = false;
    known_ = 0;
    stall_ = 0;
    return absl::OkStatus();
  }

  absl::StatusOr<Decision> Decide(const PlannerContext& ctx) override {
    const NodeStore& store = ctx.graph.store();
    const int robot = ctx.graph.robot_node();
    if (robot < 0) return Stay(ctx, "robot is not on a graph node");
    const ShortestPathTree tree = Dijkstra(store.adjacency(), robot);
    const MapBounds bounds = BoundsOf(ctx.belief);
    std::vector<int> goals;
    for (int i : store.QuadtreeOrder()) {
      const int64_t d = tree.dist_cm[i];
      if (store.node(i).utility > 0 && d > 0 && d != kUnreachable) goals.push_back(i);
    }
    const std::vector<PreferenceStage> empty;
    const std::vector<PreferenceStage>& stages = p_ ? p_->stages : empty;
    // A stage lasts while the robot has not stood in its regions yet (it is heading there), or
    // some goal can see frontier inside them, or heading for them still teaches something about
    // them (their known cells grew within the last kStall decisions: their unexplored parts may
    // be reached through frontier outside them). Then it is done for good; what is left there
    // goes to the free exploration after the stages.
    constexpr int kStall = 6;
    std::vector<int> serving;
    while (stage_ < stages.size()) {
      int known = 0;
      const std::vector<Point2> frontier =
          RegionFrontier(ctx.belief, bounds, stages[stage_], &known);
      if (!reached_ && AnyRegionContains(stages[stage_].regions, bounds, ctx.robot)) {
        reached_ = true;
      }
      if (known > known_) {
        known_ = known;
        stall_ = 0;
      } else {
        ++stall_;
      }
      serving = Serving(goals, store, frontier);
      if (!goals.empty() && (!reached_ || !serving.empty() || stall_ < kStall)) break;
      ++stage_;
      reached_ = false;
      known_ = 0;
      stall_ = 0;
    }
    const bool staged = stage_ < stages.size();
    // In a stage that goals can see into, only those goals; otherwise all.
    const std::vector<int>& pool = staged && !serving.empty() ? serving : goals;
    int best = -1;
    double best_score = 0;
    bool best_avoided = true;
    for (int i : pool) {
      const GraphNode& n = store.node(i);
      const double d = tree.dist_cm[i] / 100.0;
      const bool avoided = p_ && AnyRegionContains(p_->avoid, bounds, n.position);
      // In a stage: the stage's frontier in range per metre. Heading for a stage nobody can see
      // into yet: the path plus three times the remaining distance to its regions (utility
      // breaking ties). Otherwise utility per metre.
      double score = n.utility / d;
      if (staged && serving.empty()) {
        score = -(d + 3.0 * DistanceToRegions(stages[stage_].regions, bounds, n.position)) +
                1e-3 * n.utility;
      }
      if (p_ && p_->avoid_revisit && n.visited) score = score > 0 ? score * 0.5 : score * 2.0;
      // An avoided goal only when nothing else is left.
      if (best < 0 || (best_avoided && !avoided) ||
          (avoided == best_avoided && score > best_score)) {
        best = i;
        best_score = score;
        best_avoided = avoided;
      }
    }
    if (best < 0) return Stay(ctx, "no reachable node with utility; staying");
    const GraphNode& g = store.node(best);
    const std::string why =
        staged ? absl::StrFormat("stage %d of %d (%s)", stage_ + 1, stages.size(),
                                 stages[stage_].regions.front().name)
               : (stages.empty() ? std::string("no stage") : std::string("stages done"));
    return Decision{
        store.node(FirstStep(tree.PathTo(best))).position,
        absl::StrFormat("%s: (%.1f, %.1f) u=%d at %.2f m%s", why, g.position.x, g.position.y,
                        g.utility, tree.dist_cm[best] / 100.0,
                        best_avoided ? " (in an avoided region: nothing else left)" : "")};
  }

 private:
  // Metres from p to the nearest of the regions (0 inside one).
  static double DistanceToRegions(const std::vector<PreferenceRegion>& regions, const MapBounds& b,
                                  const Point2& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const PreferenceRegion& r : regions) {
      double d;
      if (r.shape == PreferenceRegion::Shape::kDisc) {
        d = std::max(0.0, std::hypot(p.x - r.cx, p.y - r.cy) - r.radius);
      } else {
        double x0 = r.x0, x1 = r.x1, y0 = r.y0, y1 = r.y1;
        if (r.frame == PreferenceRegion::Frame::kExtent) {
          const double w = b.x1 - b.x0, h = b.y1 - b.y0;
          x0 = b.x0 + r.x0 * w;
          x1 = b.x0 + r.x1 * w;
          y0 = b.y0 + r.y0 * h;
          y1 = b.y0 + r.y1 * h;
        }
        const double dx = std::max({x0 - p.x, 0.0, p.x - x1});
        const double dy = std::max({y0 - p.y, 0.0, p.y - y1});
        d = std::hypot(dx, dy);
      }
      best = std::min(best, d);
    }
    return best;
  }

  // Frontier within this distance of a stage's regions counts as theirs (0: inside only; 6 and
  // 12 m were measured and did not help the D95 ratio, they only added distance).
  static constexpr double kFrontierMarginM = 0.0;

  // The frontier cells (known free cells next to unknown ones) in or next to the stage's regions.
  // `known` receives the number of known cells in them.
  static std::vector<Point2> RegionFrontier(const Grid& belief, const MapBounds& b,
                                            const PreferenceStage& stage, int* known) {
    std::vector<Point2> out;
    *known = 0;
    for (int r = 0; r < belief.height(); ++r) {
      for (int c = 0; c < belief.width(); ++c) {
        const uint8_t v = belief.at(c, r);
        if (v != kUnknown && AnyRegionContains(stage.regions, b, belief.WorldOf(c, r))) ++*known;
        if (v != kFree) continue;
        if (!((c > 0 && belief.at(c - 1, r) == kUnknown) ||
              (c + 1 < belief.width() && belief.at(c + 1, r) == kUnknown) ||
              (r > 0 && belief.at(c, r - 1) == kUnknown) ||
              (r + 1 < belief.height() && belief.at(c, r + 1) == kUnknown))) {
          continue;
        }
        const Point2 p = belief.WorldOf(c, r);
        if (DistanceToRegions(stage.regions, b, p) <= kFrontierMarginM) out.push_back(p);
      }
    }
    return out;
  }

  // The goals that can see into the stage: within utility range of one of its frontier cells
  // (line of sight not checked).
  static std::vector<int> Serving(const std::vector<int>& goals, const NodeStore& store,
                                  const std::vector<Point2>& frontier) {
    std::vector<int> out;
    for (int i : goals) {
      const Point2& q = store.node(i).position;
      if (std::any_of(frontier.begin(), frontier.end(), [&](const Point2& f) {
            return std::hypot(f.x - q.x, f.y - q.y) < kUtilityRange;
          })) {
        out.push_back(i);
      }
    }
    return out;
  }

  std::shared_ptr<const StructuredPreference> p_;
  size_t stage_ = 0;
  bool reached_ = false;  // the robot has stood in the current stage's regions
  int known_ = 0;         // the most known cells in them so far
  int stall_ = 0;         // decisions since that grew
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeCompiled(std::shared_ptr<const StructuredPreference> p) {
  return std::make_unique<CompiledPlanner>(std::move(p));
}

}  // namespace helm::planner_internal
