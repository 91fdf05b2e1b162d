// `compiled`: the structured preference drives a fast planner every step. The base is `greedy`
// (utility per metre of path). Stages take precedence in order:
// - heading for a stage that no goal sees into yet: the square root of the unknown cells a scan
//   from the goal could see (an opening onto unknown space, not a crumb of it next to the robot)
//   per metre of the path plus three times the remaining distance to the stage's regions;
// - in a stage: the unknown cells of its regions a scan from the goal could see (rays through
//   unknown space, stopped by known obstacles; region weights multiply), plus a tenth of all
//   unknown cells in view, per metre^0.7 of path in the first stage (a sub-linear distance term:
//   a large unseen part of the region further away beats a sliver next door, so the region is
//   covered sooner) and per metre² in later ones (nearest first: the robot comes from the earlier
//   stages and crosses the stage once instead of back and forth);
// - a stage ends when the robot has stood in it and no goal sees at least max(16, 3 % of its
//   known cells; 12 % for the last of several stages) of its unknown cells, or its known cells
//   stopped growing for 40 decisions (long enough for the transit to a far part of it); a finished
//   stage is never returned to on purpose;
// - with several stages, moves into the other stages' regions cost three times their length, a
//   goal in another stage's regions is taken only when nothing else is left, and stepping into a
//   later stage's regions after standing in the current one commits to that later stage.
// After the last stage the whole map is explored, no stage favoured (utility per metre; with
// prioritize_unknown, all unknown cells in view per metre). Goals inside an avoid region are taken
// only when no other goal is left, and moves into them cost three times their length; with
// avoid_revisit a goal already visited counts half.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_format.h"
#include "common/scan.h"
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
    mask_stage_ = -1;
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
    const bool multi = stages.size() > 1;
    if (multi && stage_ < stages.size() && reached_ &&
        !AnyRegionContains(stages[stage_].regions, bounds, ctx.robot)) {
      for (size_t j = stage_ + 1; j < stages.size(); ++j) {
        if (AnyRegionContains(stages[j].regions, bounds, ctx.robot)) {
          Advance(j);
          break;
        }
      }
    }
    // Per goal: the stage's unknown cells in view (weighted) and all unknown cells in view, from
    // one ray cast each.
    std::vector<double> gain(goals.size(), 0.0), in_view(goals.size(), 0.0);
    double best_gain = 0;
    double min_gain = kMinStageGain;
    while (stage_ < stages.size()) {
      const std::vector<float>& weight = StageMask(ctx.belief, bounds, static_cast<int>(stage_));
      int known = 0;
      for (size_t k = 0; k < weight.size(); ++k) {
        known += weight[k] > 0 && ctx.belief.cells()[k] != kUnknown;
      }
      if (!reached_ && AnyRegionContains(stages[stage_].regions, bounds, ctx.robot)) {
        reached_ = true;
      }
      if (known > known_) {
        known_ = known;
        stall_ = 0;
      } else {
        ++stall_;
      }
      best_gain = 0;
      for (size_t k = 0; k < goals.size(); ++k) {
        const View v = VisibleUnknown(ctx.belief, store.node(goals[k]).position, &weight);
        gain[k] = v.region;
        in_view[k] = v.all;
        best_gain = std::max(best_gain, gain[k]);
      }
      const bool last_of_several = multi && stage_ + 1 == stages.size();
      min_gain = std::max(kMinStageGain,
                          (last_of_several ? kLastStageGainShare : kMinStageGainShare) * known);
      const bool teaching = best_gain >= min_gain && stall_ < kStall;
      if (!goals.empty() && (!reached_ || teaching)) break;
      Advance(stage_ + 1);
    }
    const bool staged = stage_ < stages.size();
    const bool seeing = staged && best_gain >= min_gain;
    ShortestPathTree weighted;
    const bool detour_stages = multi;
    const bool detour_avoid = p_ && !p_->avoid.empty();
    if (detour_stages || detour_avoid) {
      std::vector<double> factor(store.size(), 1.0);
      for (size_t i = 0; i < factor.size(); ++i) {
        const Point2& q = store.node(static_cast<int>(i)).position;
        if ((detour_stages && InOtherStage(stages, bounds, q)) ||
            (detour_avoid && AnyRegionContains(p_->avoid, bounds, q))) {
          factor[i] = kDetour;
        }
      }
      weighted = Dijkstra(store.adjacency(), robot, factor);
    }
    const ShortestPathTree& route = weighted.source >= 0 ? weighted : tree;
    int best = -1;
    double best_score = 0;
    int best_rank = 0;
    for (size_t k = 0; k < goals.size(); ++k) {
      const int i = goals[k];
      const GraphNode& n = store.node(i);
      const double d = route.dist_cm[i] / 100.0;
      double score;
      if (seeing) {
        const double exponent = stage_ == 0 ? kDistanceExponent : kLaterStageDistanceExponent;
        score = (gain[k] + kAllUnknownShare * in_view[k]) / std::pow(d, exponent);
      } else if (staged) {
        const double to_region = DistanceToRegions(stages[stage_].regions, bounds, n.position);
        // (The 1e-3: with nothing in view anywhere, the nearest way towards the regions.)
        score = (std::sqrt(in_view[k]) + 1e-3) / (d + kHeadingDistanceWeight * to_region);
      } else if (p_ && p_->prioritize_unknown) {
        score = VisibleUnknown(ctx.belief, n.position, nullptr).all / d;
      } else {
        score = n.utility / d;
      }
      if (p_ && p_->avoid_revisit && n.visited) score = score > 0 ? score * 0.5 : score * 2.0;
      // Lexicographic: goals outside avoid regions first, then (several stages) goals not in
      // another stage's regions, then the score.
      const bool avoided = p_ && AnyRegionContains(p_->avoid, bounds, n.position);
      const bool elsewhere = multi && InOtherStage(stages, bounds, n.position);
      const int rank = (avoided ? 2 : 0) + (elsewhere ? 1 : 0);
      if (best < 0 || rank < best_rank || (rank == best_rank && score > best_score)) {
        best = i;
        best_score = score;
        best_rank = rank;
      }
    }
    if (best < 0) return Stay(ctx, "no reachable node with utility; staying");
    const GraphNode& g = store.node(best);
    const std::string why =
        staged
            ? absl::StrFormat("stage %d of %d (%s%s)", stage_ + 1, stages.size(),
                              stages[stage_].regions.front().name, seeing ? "" : ", heading there")
            : (stages.empty() ? std::string("no stage") : std::string("stages done"));
    return Decision{
        store.node(FirstStep(route.PathTo(best))).position,
        absl::StrFormat("%s: (%.1f, %.1f) u=%d at %.2f m%s", why, g.position.x, g.position.y,
                        g.utility, tree.dist_cm[best] / 100.0,
                        best_rank >= 2 ? " (in an avoided region: nothing else left)" : "")};
  }

 private:
  // A stage stays open while some goal sees at least this many of its unknown cells (16 cells:
  // about 2.6 m²) and this share of its known cells.
  static constexpr double kMinStageGain = 16;
  static constexpr double kMinStageGainShare = 0.03;
  // The last of several stages ends sooner: only the rest of the map comes after it, which the
  // free exploration then takes nearest first. Left-then-right: 3 % → 24.3 % distance overhead
  // and 139 maps at the re-entry bound, 8 % → 22.0 % / 142, 12 % → 21.1 % / 144, 25 % → 21.2 % /
  // 139 (right-then-left and top-then-bottom alike); a single stage keeps 3 % (5 % took the
  // top-right corner's D95 ratio over 0.6).
  static constexpr double kLastStageGainShare = 0.12;
  // Decisions without a new known cell in the stage before it is given up (a guard: rays through
  // unknown space may promise cells that turn out to be walls). 12 gave up during transits of
  // 12 edges and more to the stage's far side, which then waited for the end of the episode.
  static constexpr int kStall = 40;
  // Heading for a stage: weight of the straight-line distance still left from the goal to the
  // stage's regions against the path to the goal.
  static constexpr double kHeadingDistanceWeight = 3.0;
  static constexpr double kAllUnknownShare = 0.1;
  static constexpr double kDistanceExponent = 0.7;
  // Stages after the first: left-then-right on the 200 maps, 36.7 % distance overhead at 0.7,
  // 28.7 % at 1.5, 25.3 % at 2 and 26.5 % at 2.5, the left half's D95 unchanged (0.77).
  static constexpr double kLaterStageDistanceExponent = 2.0;
  // Cost factor of moves into other stages' regions and into avoid regions.
  static constexpr double kDetour = 3.0;
  static constexpr int kRays = 360;

  void Advance(size_t stage) {
    stage_ = stage;
    reached_ = false;
    known_ = 0;
    stall_ = 0;
  }

  // Whether p lies in the regions of a stage other than the current one, and not in its own.
  bool InOtherStage(const std::vector<PreferenceStage>& stages, const MapBounds& b,
                    const Point2& p) const {
    // After the stages no region is another's: the leftovers are fetched nearest first. (Keeping
    // the last stage current, its leftovers before the earlier stages', cost left-then-right 1
    // point of overhead and 3 maps at the re-entry bound.)
    if (stage_ >= stages.size()) return false;
    if (AnyRegionContains(stages[stage_].regions, b, p)) return false;
    for (size_t j = 0; j < stages.size(); ++j) {
      if (j != stage_ && AnyRegionContains(stages[j].regions, b, p)) return true;
    }
    return false;
  }

  // Per cell of the belief, the weight of the stage's region it lies in, relative to the stage's
  // heaviest region (0 outside them; the largest where regions overlap). Cached per stage: the
  // map's bounds do not change.
  const std::vector<float>& StageMask(const Grid& belief, const MapBounds& b, int stage) {
    if (mask_stage_ == stage && mask_.size() == belief.cells().size()) return mask_;
    mask_.assign(belief.cells().size(), 0.0f);
    double heaviest = 0;
    for (const PreferenceRegion& region : p_->stages[stage].regions) {
      heaviest = std::max(heaviest, region.weight);
    }
    if (!(heaviest > 0)) heaviest = 1;  // (validated preferences weigh > 0)
    for (int r = 0; r < belief.height(); ++r) {
      for (int c = 0; c < belief.width(); ++c) {
        const Point2 q = belief.WorldOf(c, r);
        for (const PreferenceRegion& region : p_->stages[stage].regions) {
          if (RegionContains(region, b, q)) {
            float& m = mask_[static_cast<size_t>(r) * belief.width() + c];
            m = std::max(m, static_cast<float>(std::max(region.weight / heaviest, 1e-3)));
          }
        }
      }
    }
    mask_stage_ = stage;
    return mask_;
  }

  // The unknown cells a scan from p could see (rays every degree out to the sensor's range,
  // stopped by known obstacles, passing through unknown space: an optimistic estimate), each
  // counted once: `all` of them, and `region` weighted by `weight` (null: all count 1).
  struct View {
    double region = 0;
    double all = 0;
  };
  View VisibleUnknown(const Grid& belief, const Point2& p, const std::vector<float>* weight) {
    if (seen_.size() != belief.cells().size()) {
      seen_.assign(belief.cells().size(), 0);
      tag_ = 0;
    }
    if (++tag_ == 0) {
      std::fill(seen_.begin(), seen_.end(), 0);
      tag_ = 1;
    }
    const Cell o = belief.CellOf(p);
    const int steps = kSensorRangeCells;
    static const std::vector<Point2> kDirections = [] {
      std::vector<Point2> d(kRays);
      for (int a = 0; a < kRays; ++a) {
        const double th = 2.0 * M_PI * a / kRays;
        d[a] = {std::cos(th), std::sin(th)};
      }
      return d;
    }();
    View view;
    for (const Point2& dir : kDirections) {
      const double dc = dir.x, dr = dir.y;
      int pc = o.c, pr = o.r;
      for (int t = 1; t <= steps; ++t) {
        const int c = o.c + static_cast<int>(std::lround(t * dc));
        const int r = o.r + static_cast<int>(std::lround(t * dr));
        if (!belief.Contains(c, r)) break;
        // A diagonal step between two obstacles touching at their corners is blocked.
        if (c != pc && r != pr && belief.at(c, pr) == kOccupied && belief.at(pc, r) == kOccupied) {
          break;
        }
        pc = c;
        pr = r;
        const size_t k = static_cast<size_t>(r) * belief.width() + c;
        const uint8_t v = belief.cells()[k];
        if (v == kOccupied) break;
        if (v != kUnknown || seen_[k] == tag_) continue;
        seen_[k] = tag_;
        view.region += weight ? (*weight)[k] : 1.0f;
        view.all += 1;
      }
    }
    return view;
  }

  std::shared_ptr<const StructuredPreference> p_;
  size_t stage_ = 0;
  bool reached_ = false;  // the robot has stood in the current stage's regions
  int known_ = 0;         // the most known cells in them so far
  int stall_ = 0;         // decisions since that grew
  int mask_stage_ = -1;   // the stage mask_ belongs to
  std::vector<float> mask_;
  std::vector<uint32_t> seen_;  // VisibleUnknown's visit stamps
  uint32_t tag_ = 0;
};

}  // namespace

std::unique_ptr<PlannerInterface> MakeCompiled(std::shared_ptr<const StructuredPreference> p) {
  return std::make_unique<CompiledPlanner>(std::move(p));
}

}  // namespace helm::planner_internal
