// Worlds of the benchmark: DARE-format dungeon maps (protocol §2–3) and seeded procedural
// dungeons of the same size and character. A World holds the ground truth, the start cell and the
// world frame. Pure C++, no gRPC.
#ifndef HELM_SERVICES_SIMULATION_WORLD_H_
#define HELM_SERVICES_SIMULATION_WORLD_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "common/image.h"

namespace helm {

// Pixel values of the DARE format (§2).
inline constexpr uint8_t kDareWall = 127;
inline constexpr uint8_t kDareFree = 195;
inline constexpr uint8_t kDareStartMarker = 208;
// The start is the 11th (index 10) marker cell in row-major order after downsampling (§2 step 3).
inline constexpr int kStartMarkerIndex = 10;
// Accepted image sizes, pixels per side. The sensor reaches 50 cells (100 px); smaller maps are
// not a DARE-like world.
inline constexpr int kMinMapPixels = 40;
inline constexpr int kMaxMapPixels = 4096;

struct World {
  std::string name;    // file name (e.g. "1.png") or "dungeon-seed-<S>"
  Grid ground_truth;   // kFree / kOccupied cells; origin = world frame of §3
  Cell start_cell;     // start cell; it is world (0, 0)
  int free_cells = 0;  // number of kFree cells in the ground truth

  Point2 start() const { return ground_truth.WorldOf(start_cell.c, start_cell.r); }
};

// Decodes a DARE-format image (§2 decoding steps 2–4 and §3). `name` is used in messages.
// Errors: INVALID_ARGUMENT naming the map for a size outside [kMinMapPixels, kMaxMapPixels], no
// (or too small a) start marker, or a start cell that is not free.
absl::StatusOr<World> WorldFromDareImage(const GrayImage& image, const std::string& name);

// Reads and decodes a DARE map file. Errors name the file: NOT_FOUND if it cannot be opened,
// INVALID_ARGUMENT if it is not an 8-bit grayscale PNG or fails WorldFromDareImage's checks.
absl::StatusOr<World> LoadDareMap(const std::string& path);

// A procedural dungeon (GenerateDungeon) decoded exactly like a map file.
absl::StatusOr<World> GenerateWorld(uint64_t seed);

// Name of a generated world, e.g. "dungeon-seed-7".
std::string GeneratedWorldName(uint64_t seed);

}  // namespace helm

#endif  // HELM_SERVICES_SIMULATION_WORLD_H_
