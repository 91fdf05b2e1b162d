// Open-path travelling-salesman solver used by the mission planner in place of OR-Tools.
//
// Problem: a square cost matrix M over stops V = {0, ..., n-1}, where index 0 is the robot. A
// route starts at 0 and visits every other stop exactly once; it does not return. Its cost is the
// sum of M[order[t]][order[t+1]] along the path. Column 0 is treated as all zeros ("free return"):
// callers may put anything there, every function here ignores it.
//
// Matrix conventions shared by all functions:
//   * A matrix is malformed if it is empty or not square (any row whose size differs from the
//     number of rows). Malformed input never crashes: solvers return an infeasible result.
//   * Arc costs are expected to be >= 0. Internally every entry is clamped to [0, kMaxArcCost]
//     (negative -> 0, larger -> kMaxArcCost), so huge "unreachable" sentinels such as INT64_MAX are
//     safe and cannot overflow; such an arc simply makes any route using it exceed any sane cap.
//   * Everything is deterministic: equal inputs give equal outputs.
#ifndef HELM_SERVICES_MISSION_PLANNER_TSP_H_
#define HELM_SERVICES_MISSION_PLANNER_TSP_H_

#include <cstdint>
#include <vector>

namespace helm::planner {

using CostMatrix = std::vector<std::vector<int64_t>>;

struct TspResult {
  bool feasible = false;
  int64_t cost = 0;        // open-path cost of `order`; kInfeasibleTourCost when infeasible
  std::vector<int> order;  // visiting order, order[0] == 0 when feasible; empty when infeasible
};

// Cost reported for an infeasible route (over the distance cap, or malformed input).
inline constexpr int64_t kInfeasibleTourCost = 100000000;

// Every matrix entry is clamped to [0, kMaxArcCost] before use (see the file comment).
inline constexpr int64_t kMaxArcCost = int64_t{1} << 40;

// Largest n (robot included) HeldKarpOpenPath accepts: 2^15 * 15 states, about 4 MB.
inline constexpr int kMaxHeldKarpStops = 16;

// Returns the open-path cost of visiting `order` (arcs into stop 0 cost 0; the return to 0 is not
// counted; entries clamped as described above). `order` need not be a permutation. Returns
// INT64_MAX if the matrix is malformed, `order` is empty, or an index is out of range.
int64_t OpenPathCost(const CostMatrix& m, const std::vector<int>& order);

// Exact Held–Karp dynamic programme over subsets of stops 1..n-1 (stop 0 is the fixed start),
// O(2^(n-1) * (n-1)^2) time, O(2^(n-1) * (n-1)) memory. Applies no cap: a well-formed matrix
// always gives feasible = true with the optimal cost.
// Tie rule: among all optimal orders the lexicographically smallest one is returned (the DP is run
// over suffixes and the route is rebuilt forwards, taking at each step the lowest-index next stop
// that still achieves the optimum). E.g. an all-equal matrix gives 0, 1, 2, ..., n-1.
// Returns infeasible for a malformed matrix or n > kMaxHeldKarpStops. n == 1 gives {0}, cost 0.
TspResult HeldKarpOpenPath(const CostMatrix& m);

// Nearest-neighbour construction: from stop 0, repeatedly move to the cheapest unvisited stop,
// taking the lowest index on ties. Applies no cap. Infeasible only for a malformed matrix.
TspResult NearestNeighbourOpenPath(const CostMatrix& m);

// Local search on the open path until no improving move exists. Stop 0 stays first. Moves:
//   * 2-opt: reverse order[i..j] for 1 <= i < j <= n-1;
//   * Or-opt: move a segment of 1..3 consecutive stops to any other position of the path, kept in
//     its orientation or reversed.
// Move deltas are computed exactly (asymmetric costs are handled, including the reversed interior
// of a segment). Best improvement: each round evaluates every move and applies the one with the
// most negative delta; ties go to the first in scan order (all 2-opt moves by i then j, then Or-opt
// by segment length, start, orientation (forward first), insertion point). Only strictly improving
// moves are applied (each chosen move is re-checked by recomputing the whole path cost before it is
// accepted), so the cost never increases and the search terminates.
// The result is a local optimum: no single 2-opt or Or-opt move improves it.
// No-op if `order` is null, the matrix is malformed, or *order is not a permutation of 0..n-1 with
// (*order)[0] == 0.
void ImproveOpenPath(const CostMatrix& m, std::vector<int>* order);

// Solves the open-path problem with a cumulative distance cap:
//   * n <= min(exact_max_stops, kMaxHeldKarpStops): HeldKarpOpenPath (exact);
//   * otherwise NearestNeighbourOpenPath followed by ImproveOpenPath (heuristic).
// If the route's cost exceeds route_cap (cost > route_cap; cost == route_cap is feasible), or the
// matrix is malformed, returns feasible = false, cost = kInfeasibleTourCost and an empty order.
// n == 1 (only the robot) gives feasible, cost 0, order {0} (for any route_cap >= 0).
TspResult SolveOpenPathTsp(const CostMatrix& m, int64_t route_cap = 1000, int exact_max_stops = 13);

}  // namespace helm::planner

#endif  // HELM_SERVICES_MISSION_PLANNER_TSP_H_
