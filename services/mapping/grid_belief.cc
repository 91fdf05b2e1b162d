#include "services/mapping/grid_belief.h"

namespace helm {

int GridBelief::Integrate(const Scan& scan, BeliefDelta* changes) {
  int changed = 0;
  for (size_t i = 0; i < scan.cells.size(); ++i) {
    const Cell& cell = scan.cells[i];
    if (!grid_.Contains(cell.c, cell.r) || grid_.at(cell.c, cell.r) != kUnknown) continue;
    const uint8_t v = scan.values[i];
    if (v == kUnknown) continue;
    grid_.set(cell.c, cell.r, v);
    ++changed;
    if (changes) changes->Add(static_cast<uint32_t>(cell.r * grid_.width() + cell.c), v);
    if (v == kFree) ++free_;
    if (v == kOccupied) ++occupied_;
  }
  return changed;
}

void GridBelief::Restore(const Grid& belief) {
  grid_ = belief;
  free_ = grid_.Count(kFree);
  occupied_ = grid_.Count(kOccupied);
}

}  // namespace helm
