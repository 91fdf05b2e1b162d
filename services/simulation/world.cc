#include "services/simulation/world.h"

#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "services/simulation/dungeon_generator.h"

namespace helm {
namespace {

// §2 step 2: 2×2 minimum downsampling; a partial edge block is padded with 0 (= obstacle).
std::vector<uint8_t> Downsample(const GrayImage& image, int* w, int* h) {
  *w = (image.width + 1) / 2;
  *h = (image.height + 1) / 2;
  std::vector<uint8_t> out(static_cast<size_t>(*w) * *h);
  for (int r = 0; r < *h; ++r) {
    for (int c = 0; c < *w; ++c) {
      uint8_t m = 255;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const int x = 2 * c + dx;
          const int y = 2 * r + dy;
          const uint8_t v = (x < image.width && y < image.height)
                                ? image.pixels[static_cast<size_t>(y) * image.width + x]
                                : 0;
          m = std::min(m, v);
        }
      }
      out[static_cast<size_t>(r) * *w + c] = m;
    }
  }
  return out;
}

// §2 step 4: free iff value > 150 or 50 <= value <= 80.
bool IsFreeValue(uint8_t v) { return v > 150 || (v >= 50 && v <= 80); }

}  // namespace

std::string GeneratedWorldName(uint64_t seed) { return absl::StrCat("dungeon-seed-", seed); }

absl::StatusOr<World> WorldFromDareImage(const GrayImage& image, const std::string& name) {
  if (image.width < kMinMapPixels || image.height < kMinMapPixels || image.width > kMaxMapPixels ||
      image.height > kMaxMapPixels) {
    return absl::InvalidArgumentError(absl::StrCat(
        "map '", name, "' is ", image.width, "x", image.height, " px; a DARE map must be between ",
        kMinMapPixels, " and ", kMaxMapPixels, " px per side (the benchmark maps are 500x500)"));
  }
  if (image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
    return absl::InvalidArgumentError(
        absl::StrCat("map '", name, "': pixel buffer does not match its size"));
  }
  int w = 0;
  int h = 0;
  const std::vector<uint8_t> cells = Downsample(image, &w, &h);

  // §2 step 3: the 11th cell (row-major) whose downsampled value is exactly 208.
  int seen = 0;
  Cell start{-1, -1};
  for (int r = 0; r < h && start.c < 0; ++r) {
    for (int c = 0; c < w; ++c) {
      if (cells[static_cast<size_t>(r) * w + c] == kDareStartMarker) {
        if (seen == kStartMarkerIndex) {
          start = {c, r};
          break;
        }
        ++seen;
      }
    }
  }
  if (start.c < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "map '", name, "' has no start marker: ", seen,
        " cells of value 208 after 2x2 downsampling, need at least ", kStartMarkerIndex + 1,
        " (a 25x25 px block of value 208 marks the start area)"));
  }

  World world;
  world.name = name;
  world.start_cell = start;
  // §3: origin = -r1(start * 0.4), so the start cell is world (0, 0).
  world.ground_truth = Grid(w, h, kOccupied, -R1(start.c * kCellSize), -R1(start.r * kCellSize));
  auto& gt = world.ground_truth.mutable_cells();
  for (size_t i = 0; i < cells.size(); ++i) {
    if (IsFreeValue(cells[i])) {
      gt[i] = kFree;
      ++world.free_cells;
    }
  }
  if (world.ground_truth.at(start.c, start.r) != kFree) {
    return absl::InvalidArgumentError(
        absl::StrCat("map '", name, "': start cell (", start.c, ", ", start.r, ") is not free"));
  }
  return world;
}

absl::StatusOr<World> LoadDareMap(const std::string& path) {
  absl::StatusOr<GrayImage> image = ReadGrayPng(path, kMaxMapPixels);
  if (!image.ok()) return image.status();
  return WorldFromDareImage(*image, std::filesystem::path(path).filename().string());
}

absl::StatusOr<World> GenerateWorld(uint64_t seed) {
  return WorldFromDareImage(GenerateDungeon(seed), GeneratedWorldName(seed));
}

}  // namespace helm
