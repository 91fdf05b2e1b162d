// Shared helpers and constructors of the planner implementations (not part of the public API).
#ifndef HELM_SERVICES_MISSION_PLANNER_INTERNAL_H_
#define HELM_SERVICES_MISSION_PLANNER_INTERNAL_H_

#include <memory>
#include <vector>

#include "services/graph/planner/planner.h"
#include "services/graph/shortest_path.h"

namespace helm::planner_internal {

// The node one edge along `path` (path[1]), or path[0] when the path has a single node.
inline int FirstStep(const std::vector<int>& path) { return path.size() > 1 ? path[1] : path[0]; }

// Stay at the robot's node.
Decision Stay(const PlannerContext& ctx, const char* why);

// §10.1: the u > 0 node with the smallest graph distance 0 < d < ∞ (ties: store order), or -1.
int NearestUtilityNode(const NodeStore& store, const ShortestPathTree& tree);

std::unique_ptr<PlannerInterface> MakeNearest();
std::unique_ptr<PlannerInterface> MakeGreedy();
std::unique_ptr<PlannerInterface> MakeTareLocal(uint64_t seed);
std::unique_ptr<PlannerInterface> MakeOptimal(uint64_t seed);
std::unique_ptr<PlannerInterface> MakeCompiled(std::shared_ptr<const StructuredPreference> p);

}  // namespace helm::planner_internal

#endif  // HELM_SERVICES_MISSION_PLANNER_INTERNAL_H_
