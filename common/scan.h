// One LiDAR scan: the cells it saw with their ground-truth values. Produced by the simulation's
// sensor, consumed by the mapping backends.
#ifndef HELM_COMMON_SCAN_H_
#define HELM_COMMON_SCAN_H_

#include <cstdint>
#include <vector>

#include "common/grid.h"

namespace helm {

// The protocol's LiDAR range (§4): what the simulation's sensor reaches, and what planners that
// estimate what a scan would see assume.
inline constexpr double kSensorRangeMetres = 20.0;
inline constexpr int kSensorRangeCells = 50;  // rint(20 / 0.4)

struct Scan {
  Cell origin;                  // the cell the scan was taken from
  std::vector<Cell> cells;      // each cell appears once
  std::vector<uint8_t> values;  // kFree / kOccupied, one per cell
  // Per ray, for backends that integrate rays (OctoMap): the cell it aimed at (may lie outside
  // the map), how many cells of its walk towards it were written, and whether the last of them
  // is the obstacle it hit. Empty for scans that do not come from the LiDAR.
  std::vector<Cell> ray_aims;
  std::vector<uint32_t> ray_lengths;
  std::vector<uint8_t> ray_hit;
};

// Cells of a belief that changed, as row-major indices with their new values. Lets a consumer
// keep its own copy of a belief in step without the whole grid every time.
struct BeliefDelta {
  std::vector<uint32_t> index;
  std::vector<uint8_t> value;
  void Add(uint32_t i, uint8_t v) {
    index.push_back(i);
    value.push_back(v);
  }
};

}  // namespace helm

#endif  // HELM_COMMON_SCAN_H_
