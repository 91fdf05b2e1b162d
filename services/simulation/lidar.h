// The 2D LiDAR of the benchmark protocol (§4): 720 rays at 0.5° steps, 50 cells (20 m) long,
// 4-connected error walk, each ray records every cell from its start up to and including the first
// occupied cell, never its end cell. No noise.
#ifndef HELM_SERVICES_SIMULATION_LIDAR_H_
#define HELM_SERVICES_SIMULATION_LIDAR_H_

#include <cstdint>
#include <vector>

#include "common/grid.h"
#include "common/scan.h"

namespace helm {

// Casts the 720 rays of §4 from `origin` (a cell of `ground_truth`) against the ground truth.
// Thread-compatible (no shared state); cost O(rays × range).
Scan CastScan(const Grid& ground_truth, Cell origin, int range_cells = kSensorRangeCells);

}  // namespace helm

#endif  // HELM_SERVICES_SIMULATION_LIDAR_H_
