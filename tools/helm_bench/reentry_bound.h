// The fewest re-entries into stage 1 that any planner could make on a map (a lower bound), for a
// two-stage preference whose regions hold every viewpoint (the left half, then the right half).
//
// The robot stands only on the §7 lattice points of known free space and moves along edges of at
// most 11.3 m (§8); the graph it ever has is part of the one built on the ground truth. Split that
// graph's nodes by stage into parts (connected within the stage). Getting from one part of a stage
// to another takes a node of the other stage, so after the first entry into stage 2:
// - every part of stage 1 visited, beyond the first, is one more entry into stage 1;
// - every move between two parts of stage 2 passes through stage 1: one entry per part of stage 2
//   visited beyond the first (the start's part, where the robot starts in stage 2, not counted).
// A part need not be visited where what only its nodes could scan (the §4 LiDAR on the ground
// truth) fits in what the coverage test (§11) leaves unknown, together with what no node sees and
// what the other skipped parts alone see. The bound takes, per stage, the parts that alone see
// least, as many as fit; it never exceeds what a planner that reaches the coverage test makes.
#ifndef HELM_TOOLS_HELM_BENCH_REENTRY_BOUND_H_
#define HELM_TOOLS_HELM_BENCH_REENTRY_BOUND_H_

#include <optional>

#include "common/grid.h"
#include "services/preference/preference.h"

namespace helm::bench {

struct ReentryBound {
  int bound = 0;         // the fewest re-entries possible
  int stage1_parts = 0;  // parts of each stage on the ground-truth graph (reachable nodes)
  int stage2_parts = 0;
};

// None unless `preference` has at least two stages and the regions of the first two hold every
// node reachable from `start` (otherwise a move between parts may avoid both stages).
std::optional<ReentryBound> ReentryLowerBound(const StructuredPreference& preference,
                                              const Grid& ground_truth, const Point2& start);

}  // namespace helm::bench

#endif  // HELM_TOOLS_HELM_BENCH_REENTRY_BOUND_H_
