#include "services/simulation/dungeon_generator.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "common/image.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

constexpr uint8_t kWall = 127;
constexpr uint8_t kFree = 195;
constexpr uint8_t kMarker = 208;

uint8_t At(const GrayImage& image, int x, int y) {
  return image.pixels[static_cast<size_t>(y) * image.width + x];
}

bool IsFreePixel(uint8_t v) { return v == kFree || v == kMarker; }

int CountFree(const GrayImage& image) {
  int n = 0;
  for (uint8_t v : image.pixels) n += IsFreePixel(v) ? 1 : 0;
  return n;
}

// Number of 8-connected components of free pixels.
int CountFreeComponents(const GrayImage& image) {
  std::vector<uint8_t> seen(image.pixels.size(), 0);
  std::vector<int> stack;
  int components = 0;
  for (int start = 0; start < static_cast<int>(image.pixels.size()); ++start) {
    if (!IsFreePixel(image.pixels[start]) || seen[start]) continue;
    ++components;
    seen[start] = 1;
    stack.assign(1, start);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % image.width;
      const int y = i / image.width;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= image.width || ny >= image.height) continue;
          const int j = ny * image.width + nx;
          if (IsFreePixel(image.pixels[j]) && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
    }
  }
  return components;
}

// Checks every documented invariant of GenerateDungeon except the free fraction.
testing::AssertionResult SatisfiesInvariants(const GrayImage& image,
                                             const DungeonOptions& options) {
  const int tp = options.tile_px;
  if (image.width != options.tiles_x * tp || image.height != options.tiles_y * tp ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
    return testing::AssertionFailure() << "size " << image.width << "x" << image.height;
  }
  for (uint8_t v : image.pixels) {
    if (v != kWall && v != kFree && v != kMarker) {
      return testing::AssertionFailure() << "unexpected pixel value " << static_cast<int>(v);
    }
  }
  // Tiles are uniform; border tiles are wall.
  for (int ty = 0; ty < options.tiles_y; ++ty) {
    for (int tx = 0; tx < options.tiles_x; ++tx) {
      const uint8_t v = At(image, tx * tp, ty * tp);
      for (int y = ty * tp; y < (ty + 1) * tp; ++y) {
        for (int x = tx * tp; x < (tx + 1) * tp; ++x) {
          if (At(image, x, y) != v) {
            return testing::AssertionFailure() << "tile (" << tx << "," << ty << ") not uniform";
          }
        }
      }
      const bool border =
          tx == 0 || ty == 0 || tx == options.tiles_x - 1 || ty == options.tiles_y - 1;
      if (border && v != kWall) {
        return testing::AssertionFailure() << "border tile (" << tx << "," << ty << ") is free";
      }
    }
  }
  // Exactly one marker block: tp × tp pixels, tile-aligned, its 8 neighbour tiles free.
  int marker_count = 0;
  int min_x = image.width, min_y = image.height, max_x = -1, max_y = -1;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (At(image, x, y) != kMarker) continue;
      ++marker_count;
      min_x = std::min(min_x, x);
      min_y = std::min(min_y, y);
      max_x = std::max(max_x, x);
      max_y = std::max(max_y, y);
    }
  }
  if (marker_count != tp * tp || max_x - min_x + 1 != tp || max_y - min_y + 1 != tp ||
      min_x % tp != 0 || min_y % tp != 0) {
    return testing::AssertionFailure() << "marker: " << marker_count << " px, box (" << min_x << ","
                                       << min_y << ")-(" << max_x << "," << max_y << ")";
  }
  const int mx = min_x / tp;
  const int my = min_y / tp;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      if (At(image, (mx + dx) * tp, (my + dy) * tp) != kFree) {
        return testing::AssertionFailure() << "marker neighbour tile not free";
      }
    }
  }
  // No two free tiles touch only at a corner.
  for (int ty = 0; ty + 1 < options.tiles_y; ++ty) {
    for (int tx = 0; tx + 1 < options.tiles_x; ++tx) {
      const bool a = IsFreePixel(At(image, tx * tp, ty * tp));
      const bool b = IsFreePixel(At(image, (tx + 1) * tp, ty * tp));
      const bool c = IsFreePixel(At(image, tx * tp, (ty + 1) * tp));
      const bool d = IsFreePixel(At(image, (tx + 1) * tp, (ty + 1) * tp));
      if ((a && d && !b && !c) || (b && c && !a && !d)) {
        return testing::AssertionFailure()
               << "diagonal-only contact at (" << tx << "," << ty << ")";
      }
    }
  }
  const int components = CountFreeComponents(image);
  if (components != 1) {
    return testing::AssertionFailure() << components << " free components";
  }
  return testing::AssertionSuccess();
}

// Holes of the free space at tile level: 8-connected wall components off the border.
int CountHoles(const GrayImage& image, const DungeonOptions& options) {
  const int tx = options.tiles_x;
  const int ty = options.tiles_y;
  const int tp = options.tile_px;
  std::vector<uint8_t> wall(static_cast<size_t>(tx) * ty);
  for (int y = 0; y < ty; ++y) {
    for (int x = 0; x < tx; ++x) wall[y * tx + x] = At(image, x * tp, y * tp) == kWall;
  }
  std::vector<uint8_t> seen(wall.size(), 0);
  int holes = 0;
  for (int start = 0; start < static_cast<int>(wall.size()); ++start) {
    if (!wall[start] || seen[start]) continue;
    bool border = false;
    seen[start] = 1;
    std::vector<int> stack = {start};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % tx;
      const int y = i / tx;
      if (x == 0 || y == 0 || x == tx - 1 || y == ty - 1) border = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= tx || ny >= ty) continue;
          const int j = ny * tx + nx;
          if (wall[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
    }
    if (!border) ++holes;
  }
  return holes;
}

TEST(DungeonGeneratorTest, DefaultOptionsAreValid) {
  EXPECT_TRUE(ValidateDungeonOptions(DungeonOptions{}).ok());
}

TEST(DungeonGeneratorTest, DefaultMapIs500By500WithDareValues) {
  const GrayImage image = GenerateDungeon(7);
  EXPECT_EQ(image.width, 500);
  EXPECT_EQ(image.height, 500);
  ASSERT_EQ(image.pixels.size(), 500u * 500u);
  for (uint8_t v : image.pixels) {
    ASSERT_TRUE(v == kWall || v == kFree || v == kMarker) << static_cast<int>(v);
  }
}

TEST(DungeonGeneratorTest, BorderRingOfTilesIsWall) {
  const GrayImage image = GenerateDungeon(3);
  for (int y = 0; y < 500; ++y) {
    for (int x = 0; x < 500; ++x) {
      if (x < 25 || y < 25 || x >= 475 || y >= 475) {
        ASSERT_EQ(At(image, x, y), kWall) << x << "," << y;
      }
    }
  }
}

TEST(DungeonGeneratorTest, MarkerIsOneTileAlignedBlockOf625Pixels) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const GrayImage image = GenerateDungeon(seed);
    int count = 0;
    int first_x = -1;
    int first_y = -1;
    for (int y = 0; y < 500; ++y) {
      for (int x = 0; x < 500; ++x) {
        if (At(image, x, y) != kMarker) continue;
        if (count++ == 0) {
          first_x = x;
          first_y = y;
        }
      }
    }
    ASSERT_EQ(count, 625) << "seed " << seed;
    EXPECT_EQ(first_x % 25, 0) << "seed " << seed;
    EXPECT_EQ(first_y % 25, 0) << "seed " << seed;
    for (int y = first_y; y < first_y + 25; ++y) {
      for (int x = first_x; x < first_x + 25; ++x) {
        ASSERT_EQ(At(image, x, y), kMarker) << "seed " << seed;
      }
    }
  }
}

TEST(DungeonGeneratorTest, DefaultMapsSatisfyInvariants) {
  const DungeonOptions options;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    EXPECT_TRUE(SatisfiesInvariants(GenerateDungeon(seed, options), options)) << "seed " << seed;
  }
  const uint64_t big = std::numeric_limits<uint64_t>::max();
  EXPECT_TRUE(SatisfiesInvariants(GenerateDungeon(big, options), options));
}

TEST(DungeonGeneratorTest, FreePixelsFormOne8ConnectedComponent) {
  for (uint64_t seed = 100; seed < 110; ++seed) {
    EXPECT_EQ(CountFreeComponents(GenerateDungeon(seed)), 1) << "seed " << seed;
  }
}

TEST(DungeonGeneratorTest, FreeFractionWithinDareRange) {
  int min_free = 500 * 500;
  int max_free = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const int free = CountFree(GenerateDungeon(seed));
    EXPECT_GE(free, 75000) << "seed " << seed;   // 0.30
    EXPECT_LE(free, 125000) << "seed " << seed;  // 0.50
    min_free = std::min(min_free, free);
    max_free = std::max(max_free, free);
  }
  // Not all maps alike in density.
  EXPECT_LT(min_free, max_free);
}

TEST(DungeonGeneratorTest, DefaultMapsHaveExactlyOneLoop) {
  const DungeonOptions options;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    EXPECT_EQ(CountHoles(GenerateDungeon(seed, options), options), 1) << "seed " << seed;
  }
}

TEST(DungeonGeneratorTest, SameSeedGivesIdenticalPixels) {
  for (uint64_t seed : {0ull, 1ull, 42ull, 0xDEADBEEFCAFEull}) {
    const GrayImage a = GenerateDungeon(seed);
    const GrayImage b = GenerateDungeon(seed);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.pixels, b.pixels) << "seed " << seed;
  }
}

// Pins the maps of two seeds (FNV-1a over the pixels) so that a platform- or compiler-dependent
// result shows up. Any intended change to the algorithm changes these values: update them then.
TEST(DungeonGeneratorTest, MapsAreTheSameOnEveryPlatform) {
  auto fingerprint = [](const GrayImage& image) {
    uint64_t h = 14695981039346656037ULL;
    for (uint8_t v : image.pixels) {
      h ^= v;
      h *= 1099511628211ULL;
    }
    return h;
  };
  EXPECT_EQ(fingerprint(GenerateDungeon(0)), 0xe49dd27c01c200f2ULL);
  EXPECT_EQ(fingerprint(GenerateDungeon(12345)), 0xc48418dfd602e520ULL);
}

TEST(DungeonGeneratorTest, DifferentSeedsGiveDifferentMaps) {
  std::set<std::string> distinct;  // (a set of vectors trips a GCC 12 -Wstringop-overread)
  for (uint64_t seed = 0; seed < 16; ++seed) {
    const std::vector<uint8_t> px = GenerateDungeon(seed).pixels;
    distinct.insert(std::string(px.begin(), px.end()));
  }
  EXPECT_EQ(distinct.size(), 16u);
}

TEST(DungeonGeneratorTest, NonDefaultOptionsSatisfyInvariants) {
  DungeonOptions options;
  options.tiles_x = 12;
  options.tiles_y = 16;
  options.tile_px = 10;
  ASSERT_TRUE(ValidateDungeonOptions(options).ok());
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const GrayImage image = GenerateDungeon(seed, options);
    EXPECT_EQ(image.width, 120);
    EXPECT_EQ(image.height, 160);
    EXPECT_TRUE(SatisfiesInvariants(image, options)) << "seed " << seed;
  }
}

TEST(DungeonGeneratorTest, SmallestAndLargerGridsSatisfyInvariants) {
  DungeonOptions smallest;
  smallest.tiles_x = 5;
  smallest.tiles_y = 5;
  smallest.tile_px = 2;
  DungeonOptions large;
  large.tiles_x = 60;
  large.tiles_y = 40;
  large.tile_px = 4;
  DungeonOptions rooms;
  rooms.min_room_tiles = 1;
  rooms.max_room_tiles = 7;
  rooms.loops = 3;
  for (const DungeonOptions& options : {smallest, large, rooms}) {
    ASSERT_TRUE(ValidateDungeonOptions(options).ok());
    for (uint64_t seed = 0; seed < 5; ++seed) {
      EXPECT_TRUE(SatisfiesInvariants(GenerateDungeon(seed, options), options))
          << options.tiles_x << "x" << options.tiles_y << " seed " << seed;
    }
  }
}

TEST(DungeonGeneratorTest, ValidateRejectsBadOptionsNamingTheField) {
  struct Case {
    DungeonOptions options;
    std::string field;
  };
  std::vector<Case> cases;
  auto add = [&cases](const std::string& field, auto mutate) {
    DungeonOptions options;
    mutate(options);
    cases.push_back({options, field});
  };
  add("tiles_x", [](DungeonOptions& o) { o.tiles_x = 4; });
  add("tiles_x", [](DungeonOptions& o) { o.tiles_x = -1; });
  add("tiles_x", [](DungeonOptions& o) { o.tiles_x = 257; });
  add("tiles_y", [](DungeonOptions& o) { o.tiles_y = 0; });
  add("tiles_y", [](DungeonOptions& o) { o.tiles_y = 1000; });
  add("tile_px", [](DungeonOptions& o) { o.tile_px = 1; });
  add("tile_px", [](DungeonOptions& o) { o.tile_px = 0; });
  add("tile_px", [](DungeonOptions& o) { o.tile_px = 1000; });
  add("min_room_tiles", [](DungeonOptions& o) { o.min_room_tiles = 0; });
  add("max_room_tiles", [](DungeonOptions& o) { o.max_room_tiles = 1; });
  add("max_room_tiles", [](DungeonOptions& o) { o.max_room_tiles = 65; });
  add("min_free_permille", [](DungeonOptions& o) { o.min_free_permille = -1; });
  add("max_free_permille", [](DungeonOptions& o) { o.max_free_permille = 200; });
  add("max_free_permille", [](DungeonOptions& o) { o.max_free_permille = 1001; });
  add("loops", [](DungeonOptions& o) { o.loops = -1; });
  for (const Case& c : cases) {
    const absl::Status status = ValidateDungeonOptions(c.options);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(std::string(status.message()).find(c.field), std::string::npos)
        << c.field << ": " << status.message();
  }
}

}  // namespace
}  // namespace helm
