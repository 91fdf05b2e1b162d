#include "services/mapping/grid_belief.h"

namespace helm {

int IntegrateFirstSeen(const Scan& scan, Grid* belief, BeliefDelta* changes, int* free_cells,
                       int* occupied_cells) {
  int changed = 0;
  for (size_t i = 0; i < scan.cells.size(); ++i) {
    const Cell& cell = scan.cells[i];
    if (!belief->Contains(cell.c, cell.r) || belief->at(cell.c, cell.r) != kUnknown) continue;
    const uint8_t v = scan.values[i];
    if (v == kUnknown) continue;
    belief->set(cell.c, cell.r, v);
    ++changed;
    if (changes) changes->Add(static_cast<uint32_t>(cell.r * belief->width() + cell.c), v);
    if (v == kFree && free_cells) ++*free_cells;
    if (v == kOccupied && occupied_cells) ++*occupied_cells;
  }
  return changed;
}

int GridBelief::Integrate(const Scan& scan, BeliefDelta* changes) {
  return IntegrateFirstSeen(scan, &grid_, changes, &free_, &occupied_);
}

void GridBelief::Restore(const Grid& belief) {
  grid_ = belief;
  free_ = grid_.Count(kFree);
  occupied_ = grid_.Count(kOccupied);
}

}  // namespace helm
