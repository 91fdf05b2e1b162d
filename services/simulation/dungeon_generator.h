// Seeded procedural dungeons in the DARE map format: a grid of square tiles, each all wall (127)
// or all free (195), rectangular rooms joined by 1-tile corridors, a wall border all round, one
// connected free component and one tile-aligned start-area marker tile (208). With the default
// options the image is 500 × 500 px (20 × 20 tiles of 25 px), like the DARE maps.
//
// Generation is deterministic for a seed on every platform: it uses its own PRNG and integer
// arithmetic only.
#ifndef HELM_SERVICES_SIMULATION_DUNGEON_GENERATOR_H_
#define HELM_SERVICES_SIMULATION_DUNGEON_GENERATOR_H_

#include <cstdint>

#include "absl/status/status.h"
#include "common/image.h"

namespace helm {

struct DungeonOptions {
  // Grid size in tiles (the outer ring of tiles is always wall) and tile side in pixels.
  int tiles_x = 20;
  int tiles_y = 20;
  int tile_px = 25;
  // Side lengths of ordinary rooms, in tiles, sampled per side as the mean of two uniform draws
  // rounded down (for 2–4: 2, 3, 4 with probability 1/3, 5/9, 1/9). The start room is always at
  // least 3 × 3 tiles so that the marker tile is surrounded by room space.
  int min_room_tiles = 2;
  int max_room_tiles = 4;
  // Accepted free fraction of the whole image, in permille. The generator aims inside this window
  // (for the defaults at 37–47 %) and retries with derived sub-seeds until the result lies in it;
  // if no attempt does (tiny or odd grids), it returns the attempt closest to the window.
  int min_free_permille = 300;
  int max_free_permille = 500;
  // Independent loops of the free space, counted as wall components (8-connected) that do not
  // reach the border. Every DARE map has exactly one; attempts with another count are retried
  // (the free-fraction window takes precedence).
  int loops = 1;
};

// OK, or INVALID_ARGUMENT with a message naming the offending field: 5 ≤ tiles_x, tiles_y ≤ 256
// (≥ 5 leaves room for a 3 × 3 start room inside the wall border), tile_px ≥ 2 with
// tiles × tile_px ≤ 16384 on each side, 1 ≤ min_room_tiles ≤ max_room_tiles ≤ 64,
// 0 ≤ min_free_permille < max_free_permille ≤ 1000 and 0 ≤ loops ≤ 1000.
absl::Status ValidateDungeonOptions(const DungeonOptions& options);

// Generates the dungeon for `seed`: a (tiles_x·tile_px) × (tiles_y·tile_px) image with values
// 127 (wall) / 195 (free) / 208 (start marker), constant over each tile. Guarantees: border tiles
// are wall; the free tiles (195 and 208) form one 4-connected set of tiles, so the free pixels
// form one 8-connected component, and no two free tiles touch only diagonally; exactly one tile is
// 208, and it and its 8 neighbouring tiles are free and lie in one room. Same seed and options →
// identical pixels. Assumes ValidateDungeonOptions(options) is OK. Thread-safe (no shared state).
GrayImage GenerateDungeon(uint64_t seed, const DungeonOptions& options = {});

}  // namespace helm

#endif  // HELM_SERVICES_SIMULATION_DUNGEON_GENERATOR_H_
