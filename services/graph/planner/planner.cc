#include "services/graph/planner/planner.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/utf8.h"
#include "services/graph/planner/internal.h"

namespace helm {
namespace planner_internal {

Decision Stay(const PlannerContext& ctx, const char* why) { return {ctx.robot, why}; }

int NearestUtilityNode(const NodeStore& store, const ShortestPathTree& tree) {
  int best = -1;
  for (int i : store.QuadtreeOrder()) {
    if (store.node(i).utility <= 0) continue;
    const int64_t d = tree.dist_cm[i];
    if (d <= 0 || d == kUnreachable) continue;
    if (best < 0 || d < tree.dist_cm[best]) best = i;
  }
  return best;
}

}  // namespace planner_internal

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> kNames = {"nearest", "greedy", "tare_local", "optimal",
                                                  "compiled"};
  return kNames;
}

absl::StatusOr<std::unique_ptr<PlannerInterface>> CreatePlanner(const std::string& name,
                                                                const PlannerOptions& options) {
  using namespace planner_internal;
  if (name == "nearest") return MakeNearest();
  if (name == "greedy") return MakeGreedy();
  if (name == "tare_local") return MakeTareLocal(options.seed);
  if (name == "optimal") return MakeOptimal(options.seed);
  if (name == "compiled") return MakeCompiled(options.preference);
  return absl::InvalidArgumentError(
      absl::StrCat("unknown planner '", Utf8Abbrev(name),
                   "'; known planners: ", absl::StrJoin(PlannerNames(), ", ")));
}

}  // namespace helm
