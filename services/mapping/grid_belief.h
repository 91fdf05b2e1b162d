// The `grid` belief backend: the protocol's exact 2D semantics (§4.5). Every cell starts
// UNKNOWN and changes at most once, to its ground-truth value, when a scan sees it.
#ifndef HELM_SERVICES_MAPPING_GRID_BELIEF_H_
#define HELM_SERVICES_MAPPING_GRID_BELIEF_H_

#include "common/grid.h"
#include "common/scan.h"

namespace helm {

// The protocol's belief rule, on any grid: every cell the scan saw that is still UNKNOWN takes the
// value seen; known cells never change; cells outside the grid are skipped. Returns the number of
// cells that changed, appends them to `changes` and counts the new free / occupied cells into
// `free_cells` / `occupied_cells` (each only if given). A consumer holding a copy of a `grid`
// belief can apply a scan with it and get exactly the change the mapping service makes.
int IntegrateFirstSeen(const Scan& scan, Grid* belief, BeliefDelta* changes = nullptr,
                       int* free_cells = nullptr, int* occupied_cells = nullptr);

class GridBelief {
 public:
  // An all-UNKNOWN belief with the size and world frame of `frame`.
  explicit GridBelief(const Grid& frame)
      : grid_(frame.width(), frame.height(), kUnknown, frame.origin_x(), frame.origin_y()) {}

  // Writes the scan's observations into UNKNOWN cells; known cells never change.
  // Returns the number of cells that changed; appends them to `changes` if given.
  int Integrate(const Scan& scan, BeliefDelta* changes = nullptr);

  // Replaces the belief with `belief` (same size; recovery after a restart).
  void Restore(const Grid& belief);

  const Grid& grid() const { return grid_; }
  int free_cells() const { return free_; }
  int occupied_cells() const { return occupied_; }

 private:
  Grid grid_;
  int free_ = 0;
  int occupied_ = 0;
};

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_GRID_BELIEF_H_
