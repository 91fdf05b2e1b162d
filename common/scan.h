// One LiDAR scan: the cells it saw with their ground-truth values. Produced by the simulation's
// sensor, consumed by the mapping backends.
#ifndef HELM_COMMON_SCAN_H_
#define HELM_COMMON_SCAN_H_

#include <cstdint>
#include <vector>

#include "common/grid.h"

namespace helm {

struct Scan {
  Cell origin;                  // the cell the scan was taken from
  std::vector<Cell> cells;      // each cell appears once
  std::vector<uint8_t> values;  // kFree / kOccupied, one per cell
};

}  // namespace helm

#endif  // HELM_COMMON_SCAN_H_
