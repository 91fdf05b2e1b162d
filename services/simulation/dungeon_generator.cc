// Tile-level dungeon generator. Outline of one attempt:
//   1. a start room (≥ 3 × 3, near the centre) holding the marker tile, then random rectangular
//      rooms (mostly kept one wall tile apart, sometimes touching) until they cover a sampled
//      share of the sampled free target;
//   2. rooms are joined along a minimum spanning tree of rectangle gaps (straight 1-tile doors or
//      corridors where the rooms face each other, L-shaped corridors otherwise), then
//      `options.loops` extra short links make loops, and extra rooms (each linked to its nearest
//      room) are added while the free target is not reached;
//   3. connectivity is verified by flood fill (and repaired if ever needed), diagonal-only
//      contacts are opened up; attempts whose free fraction lies outside the accepted window, or
//      whose hole count differs from `options.loops`, are retried with derived sub-seeds.
// Every random draw is its own statement (argument evaluation order is unspecified), so the maps
// are the same with every compiler.
#include "services/simulation/dungeon_generator.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "common/image.h"

namespace helm {
namespace {

constexpr uint8_t kWallValue = 127;
constexpr uint8_t kFreeValue = 195;
constexpr uint8_t kMarkerValue = 208;

constexpr int kMinTiles = 5;
constexpr int kMaxTiles = 256;
constexpr int kMinTilePx = 2;
constexpr int kMaxSidePx = 16384;
constexpr int kMaxRoomTiles = 64;
// Attempts per map: 64 for grids up to 20 × 20 tiles, fewer (at least 4) for larger ones.
constexpr int kMaxAttempts = 64;
constexpr int kMinAttempts = 4;
constexpr int64_t kFullAttemptsTiles = 400;

uint64_t SplitMix64(uint64_t& state) {
  state += 0x9E3779B97F4A7C15ULL;
  uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// xoshiro256** seeded through splitmix64; bounded integers by rejection, so the stream of values
// is the same on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (uint64_t& s : state_) s = SplitMix64(seed);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in [lo, hi]; requires lo <= hi.
  int Uniform(int lo, int hi) {
    const uint64_t range = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
    const uint64_t max = std::numeric_limits<uint64_t>::max();
    const uint64_t limit = max - max % range;  // a multiple of range
    uint64_t x = Next();
    while (x >= limit) x = Next();
    return static_cast<int>(static_cast<int64_t>(lo) + static_cast<int64_t>(x % range));
  }

  // True with probability percent / 100.
  bool Percent(int percent) { return Uniform(0, 99) < percent; }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  uint64_t state_[4];
};

// Inclusive tile rectangle.
struct Rect {
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;

  int Width() const { return x1 - x0 + 1; }
  int Height() const { return y1 - y0 + 1; }
  int Area() const { return Width() * Height(); }
};

Rect Grow(const Rect& r, int by) { return {r.x0 - by, r.y0 - by, r.x1 + by, r.y1 + by}; }

// Wall tiles between two disjoint rectangles along each axis (0 where they overlap or touch).
int GapX(const Rect& a, const Rect& b) { return std::max({0, b.x0 - a.x1 - 1, a.x0 - b.x1 - 1}); }
int GapY(const Rect& a, const Rect& b) { return std::max({0, b.y0 - a.y1 - 1, a.y0 - b.y1 - 1}); }

// Tiles to carve to join the rectangles (about: the L of a diagonal pair needs one more).
int LinkCost(const Rect& a, const Rect& b) {
  const int gx = GapX(a, b);
  const int gy = GapY(a, b);
  const bool overlap_x = a.x0 <= b.x1 && b.x0 <= a.x1;
  const bool overlap_y = a.y0 <= b.y1 && b.y0 <= a.y1;
  if (overlap_x || overlap_y) return gx + gy;
  return gx + gy + 1;
}

// Rooms that share a side (or overlap) are one open space.
bool Touch(const Rect& a, const Rect& b) {
  const bool overlap_x = a.x0 <= b.x1 && b.x0 <= a.x1;
  const bool overlap_y = a.y0 <= b.y1 && b.y0 <= a.y1;
  return (overlap_x && GapY(a, b) == 0) || (overlap_y && GapX(a, b) == 0);
}

class DisjointSets {
 public:
  int Add() {
    parent_.push_back(static_cast<int>(parent_.size()));
    return parent_.back();
  }
  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  // Returns false when already joined.
  bool Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    if (a < b) std::swap(a, b);
    parent_[a] = b;
    return true;
  }

 private:
  std::vector<int> parent_;
};

// The tile map of one attempt.
struct Layout {
  int tiles_x = 0;
  int tiles_y = 0;
  std::vector<uint8_t> free;  // row-major, 1 = free
  int free_count = 0;
  int marker_x = 0;
  int marker_y = 0;
};

class Builder {
 public:
  Builder(const DungeonOptions& options, uint64_t seed) : options_(options), rng_(seed) {
    layout_.tiles_x = options.tiles_x;
    layout_.tiles_y = options.tiles_y;
    layout_.free.assign(static_cast<size_t>(options.tiles_x) * options.tiles_y, 0);
    room_mask_.assign(layout_.free.size(), 0);
  }

  Layout Build() {
    const int64_t total = static_cast<int64_t>(options_.tiles_x) * options_.tiles_y;
    const int span = options_.max_free_permille - options_.min_free_permille;
    const int aim_lo = options_.min_free_permille + span * 35 / 100;
    const int aim_hi = std::max(aim_lo, options_.max_free_permille - span * 15 / 100);
    target_ = static_cast<int>(total * rng_.Uniform(aim_lo, aim_hi) / 1000);
    const int room_target = target_ * rng_.Uniform(85, 100) / 100;

    PlaceStartRoom();
    int room_tiles = rooms_[0].Area();
    for (int failures = 0; room_tiles < room_target && failures < 40;) {
      const int w = SampleSide(options_.min_room_tiles, options_.max_room_tiles, InteriorX());
      const int h = SampleSide(options_.min_room_tiles, options_.max_room_tiles, InteriorY());
      Rect room;
      if (TryPlaceRoom(w, h, /*allow_touch=*/rng_.Percent(5), &room)) {
        AddRoom(room);
        room_tiles += room.Area();
        failures = 0;
      } else {
        ++failures;
      }
    }

    ConnectRooms();
    AddExtraRooms();
    RepairConnectivity();
    OpenDiagonalContacts();
    return std::move(layout_);
  }

 private:
  int InteriorX() const { return options_.tiles_x - 2; }
  int InteriorY() const { return options_.tiles_y - 2; }

  bool IsFree(int x, int y) const {
    return layout_.free[static_cast<size_t>(y) * layout_.tiles_x + x] != 0;
  }

  void Carve(int x, int y) {
    uint8_t& tile = layout_.free[static_cast<size_t>(y) * layout_.tiles_x + x];
    if (tile == 0) {
      tile = 1;
      ++layout_.free_count;
    }
  }

  void CarveRect(const Rect& r) {
    for (int y = r.y0; y <= r.y1; ++y) {
      for (int x = r.x0; x <= r.x1; ++x) Carve(x, y);
    }
  }

  void CarveHorizontal(int xa, int xb, int y) {
    for (int x = std::min(xa, xb); x <= std::max(xa, xb); ++x) Carve(x, y);
  }

  void CarveVertical(int x, int ya, int yb) {
    for (int y = std::min(ya, yb); y <= std::max(ya, yb); ++y) Carve(x, y);
  }

  // L-shaped 4-connected path between two tiles, leg order at random.
  void CarveL(int xa, int ya, int xb, int yb) {
    if (rng_.Percent(50)) {
      CarveHorizontal(xa, xb, ya);
      CarveVertical(xb, ya, yb);
    } else {
      CarveVertical(xa, ya, yb);
      CarveHorizontal(xa, xb, yb);
    }
  }

  // Side length in [lo, hi] biased to the middle and low end (mean of two draws rounded down;
  // 2 / 3 / 4 with probability 3/9, 5/9, 1/9), clamped to the interior.
  int SampleSide(int lo, int hi, int interior) {
    const int first = rng_.Uniform(lo, hi);
    const int second = rng_.Uniform(lo, hi);
    return std::min((first + second) / 2, interior);
  }

  void AddRoom(const Rect& room) {
    rooms_.push_back(room);
    sets_.Add();
    CarveRect(room);
    for (int y = room.y0; y <= room.y1; ++y) {
      for (int x = room.x0; x <= room.x1; ++x) {
        room_mask_[static_cast<size_t>(y) * layout_.tiles_x + x] = 1;
      }
    }
  }

  void PlaceStartRoom() {
    const int hi = std::max(3, options_.max_room_tiles);
    const int w = std::max(3, SampleSide(3, hi, InteriorX()));
    const int h = std::max(3, SampleSide(3, hi, InteriorY()));
    const int tx = options_.tiles_x;
    const int ty = options_.tiles_y;
    const int cx = rng_.Uniform(tx * 3 / 10, std::max(tx * 3 / 10, tx * 7 / 10 - 1));
    const int cy = rng_.Uniform(ty * 3 / 10, std::max(ty * 3 / 10, ty * 7 / 10 - 1));
    Rect room;
    room.x0 = std::clamp(cx - (w - 1) / 2, 1, tx - 1 - w);
    room.y0 = std::clamp(cy - (h - 1) / 2, 1, ty - 1 - h);
    room.x1 = room.x0 + w - 1;
    room.y1 = room.y0 + h - 1;
    AddRoom(room);
    // The marker's 3 × 3 neighbourhood lies inside the room.
    layout_.marker_x = rng_.Uniform(room.x0 + 1, room.x1 - 1);
    layout_.marker_y = rng_.Uniform(room.y0 + 1, room.y1 - 1);
  }

  // A random position for a w × h room that keeps one wall tile to every other room (or, with
  // allow_touch, at least does not overlap one).
  bool TryPlaceRoom(int w, int h, bool allow_touch, Rect* out) {
    for (int tries = 0; tries < 20; ++tries) {
      Rect room;
      room.x0 = rng_.Uniform(1, options_.tiles_x - 1 - w);
      room.y0 = rng_.Uniform(1, options_.tiles_y - 1 - h);
      room.x1 = room.x0 + w - 1;
      room.y1 = room.y0 + h - 1;
      if (IsClearOfRooms(allow_touch ? room : Grow(room, 1))) {
        *out = room;
        return true;
      }
    }
    return false;
  }

  // No room tile inside r (which may reach the border ring).
  bool IsClearOfRooms(const Rect& r) const {
    for (int y = r.y0; y <= r.y1; ++y) {
      for (int x = r.x0; x <= r.x1; ++x) {
        if (room_mask_[static_cast<size_t>(y) * layout_.tiles_x + x]) return false;
      }
    }
    return true;
  }

  // Straight door/corridor where the rooms face each other, else an L between random tiles.
  void CarveLink(const Rect& a, const Rect& b) {
    const int ox0 = std::max(a.x0, b.x0);
    const int ox1 = std::min(a.x1, b.x1);
    const int oy0 = std::max(a.y0, b.y0);
    const int oy1 = std::min(a.y1, b.y1);
    if (ox0 <= ox1) {
      const int x = rng_.Uniform(ox0, ox1);
      const int ya = std::min(a.y1, b.y1) + 1;
      const int yb = std::max(a.y0, b.y0) - 1;
      if (ya <= yb) CarveVertical(x, ya, yb);
      return;
    }
    if (oy0 <= oy1) {
      const int y = rng_.Uniform(oy0, oy1);
      const int xa = std::min(a.x1, b.x1) + 1;
      const int xb = std::max(a.x0, b.x0) - 1;
      if (xa <= xb) CarveHorizontal(xa, xb, y);
      return;
    }
    // One draw per statement: argument evaluation order is unspecified.
    const int xa = rng_.Uniform(a.x0, a.x1);
    const int ya = rng_.Uniform(a.y0, a.y1);
    const int xb = rng_.Uniform(b.x0, b.x1);
    const int yb = rng_.Uniform(b.y0, b.y1);
    CarveL(xa, ya, xb, yb);
  }

  struct Edge {
    int64_t key;
    int cost;
    int a;
    int b;
  };

  void ConnectRooms() {
    const int n = static_cast<int>(rooms_.size());
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (Touch(rooms_[i], rooms_[j])) sets_.Union(i, j);
      }
    }
    // Candidate links: pairs at most max_cost apart (all pairs on DARE-sized maps). Should the
    // tree over them not span every room, RepairConnectivity joins the rest.
    const int max_cost = 2 * options_.max_room_tiles + 8;
    std::vector<Edge> edges;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const int cost = LinkCost(rooms_[i], rooms_[j]);
        if (cost > max_cost) continue;
        edges.push_back({static_cast<int64_t>(cost) * 64 + rng_.Uniform(0, 63), cost, i, j});
      }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) {
      if (l.key != r.key) return l.key < r.key;
      if (l.a != r.a) return l.a < r.a;
      return l.b < r.b;
    });
    std::vector<const Edge*> spare;
    for (const Edge& e : edges) {
      if (sets_.Union(e.a, e.b)) {
        CarveLink(rooms_[e.a], rooms_[e.b]);
      } else if (e.cost > 0) {
        spare.push_back(&e);
      }
    }
    // Loops: `loops` extra short links chosen at random among the shortest spare ones.
    std::vector<const Edge*> short_spare;
    for (const Edge* e : spare) {
      if (e->cost <= 4) short_spare.push_back(e);
    }
    for (int k = 0; k < options_.loops && !short_spare.empty(); ++k) {
      const int pick = rng_.Uniform(0, static_cast<int>(short_spare.size()) - 1);
      CarveLink(rooms_[short_spare[pick]->a], rooms_[short_spare[pick]->b]);
      short_spare.erase(short_spare.begin() + pick);
    }
  }

  // More rooms, each linked to its nearest room, while the free target is not reached.
  void AddExtraRooms() {
    for (int failures = 0; layout_.free_count < target_ && failures < 40;) {
      const int w = SampleSide(options_.min_room_tiles, options_.max_room_tiles, InteriorX());
      const int h = SampleSide(options_.min_room_tiles, options_.max_room_tiles, InteriorY());
      Rect room;
      if (!TryPlaceRoom(w, h, /*allow_touch=*/false, &room)) {
        ++failures;
        continue;
      }
      failures = 0;
      int nearest = 0;
      int best = std::numeric_limits<int>::max();
      for (int i = 0; i < static_cast<int>(rooms_.size()); ++i) {
        const int cost = LinkCost(room, rooms_[i]);
        if (cost < best) {
          best = cost;
          nearest = i;
        }
      }
      AddRoom(room);
      CarveLink(room, rooms_[nearest]);
    }
  }

  // Flood fill (4-connected) from the marker; links any unreached free tile to the reached set.
  // Rooms joined along a spanning tree are already connected, so this is a safety net.
  void RepairConnectivity() {
    const int tx = layout_.tiles_x;
    const int ty = layout_.tiles_y;
    for (;;) {
      std::vector<uint8_t> reached(layout_.free.size(), 0);
      std::vector<int> stack = {layout_.marker_y * tx + layout_.marker_x};
      reached[stack[0]] = 1;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const int x = i % tx;
        const int y = i / tx;
        const int nx[4] = {x - 1, x + 1, x, x};
        const int ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= tx || ny[k] >= ty) continue;
          const int j = ny[k] * tx + nx[k];
          if (layout_.free[j] && !reached[j]) {
            reached[j] = 1;
            stack.push_back(j);
          }
        }
      }
      int lost = -1;
      for (int i = 0; i < static_cast<int>(reached.size()); ++i) {
        if (layout_.free[i] && !reached[i]) {
          lost = i;
          break;
        }
      }
      if (lost < 0) return;
      const int lx = lost % tx;
      const int ly = lost / tx;
      int target = -1;
      int best = std::numeric_limits<int>::max();
      for (int i = 0; i < static_cast<int>(reached.size()); ++i) {
        if (!reached[i]) continue;
        const int d = std::abs(i % tx - lx) + std::abs(i / tx - ly);
        if (d < best) {
          best = d;
          target = i;
        }
      }
      CarveL(lx, ly, target % tx, target / tx);
    }
  }

  // Free tiles touching only at a corner read as a leak between walls; open one of the two wall
  // tiles of every such 2 × 2 window (only carving, so connectivity is kept). Such windows never
  // include border tiles, since two diagonal free tiles are interior.
  void OpenDiagonalContacts() {
    const int tx = layout_.tiles_x;
    const int ty = layout_.tiles_y;
    for (bool changed = true; changed;) {
      changed = false;
      for (int y = 0; y + 1 < ty; ++y) {
        for (int x = 0; x + 1 < tx; ++x) {
          const bool a = IsFree(x, y);
          const bool b = IsFree(x + 1, y);
          const bool c = IsFree(x, y + 1);
          const bool d = IsFree(x + 1, y + 1);
          if (a && d && !b && !c) {
            if (rng_.Percent(50)) {
              Carve(x + 1, y);
            } else {
              Carve(x, y + 1);
            }
            changed = true;
          } else if (b && c && !a && !d) {
            if (rng_.Percent(50)) {
              Carve(x, y);
            } else {
              Carve(x + 1, y + 1);
            }
            changed = true;
          }
        }
      }
    }
  }

  const DungeonOptions& options_;
  Rng rng_;
  Layout layout_;
  std::vector<Rect> rooms_;
  std::vector<uint8_t> room_mask_;  // row-major, 1 = tile of a room
  DisjointSets sets_;
  int target_ = 0;
};

// How far the free fraction of the layout lies outside the accepted window, in units of
// 1/(1000·tiles); 0 inside.
int64_t WindowDistance(const Layout& layout, const DungeonOptions& options) {
  const int64_t total = static_cast<int64_t>(layout.tiles_x) * layout.tiles_y;
  const int64_t scaled = static_cast<int64_t>(layout.free_count) * 1000;
  if (scaled < options.min_free_permille * total) return options.min_free_permille * total - scaled;
  if (scaled > options.max_free_permille * total) return scaled - options.max_free_permille * total;
  return 0;
}

// Wall components (8-connected) that do not reach the border: the holes of the free space.
int CountHoles(const Layout& layout) {
  const int tx = layout.tiles_x;
  const int ty = layout.tiles_y;
  std::vector<uint8_t> seen(layout.free.size(), 0);
  std::vector<int> stack;
  int holes = 0;
  for (int start = 0; start < static_cast<int>(layout.free.size()); ++start) {
    if (layout.free[start] || seen[start]) continue;
    bool reaches_border = false;
    seen[start] = 1;
    stack.assign(1, start);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % tx;
      const int y = i / tx;
      if (x == 0 || y == 0 || x == tx - 1 || y == ty - 1) reaches_border = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= tx || ny >= ty) continue;
          const int j = ny * tx + nx;
          if (!layout.free[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
    }
    if (!reaches_border) ++holes;
  }
  return holes;
}

GrayImage Render(const Layout& layout, int tile_px) {
  GrayImage image;
  image.width = layout.tiles_x * tile_px;
  image.height = layout.tiles_y * tile_px;
  image.pixels.assign(static_cast<size_t>(image.width) * image.height, kWallValue);
  for (int ty = 0; ty < layout.tiles_y; ++ty) {
    for (int tx = 0; tx < layout.tiles_x; ++tx) {
      if (!layout.free[static_cast<size_t>(ty) * layout.tiles_x + tx]) continue;
      const uint8_t value =
          (tx == layout.marker_x && ty == layout.marker_y) ? kMarkerValue : kFreeValue;
      for (int y = ty * tile_px; y < (ty + 1) * tile_px; ++y) {
        uint8_t* row = image.pixels.data() + static_cast<size_t>(y) * image.width;
        std::fill(row + tx * tile_px, row + (tx + 1) * tile_px, value);
      }
    }
  }
  return image;
}

absl::Status Invalid(const std::string& message) {
  return absl::InvalidArgumentError("DungeonOptions: " + message);
}

}  // namespace

absl::Status ValidateDungeonOptions(const DungeonOptions& options) {
  if (options.tiles_x < kMinTiles || options.tiles_x > kMaxTiles) {
    return Invalid("tiles_x must be in [5, 256], got " + std::to_string(options.tiles_x));
  }
  if (options.tiles_y < kMinTiles || options.tiles_y > kMaxTiles) {
    return Invalid("tiles_y must be in [5, 256], got " + std::to_string(options.tiles_y));
  }
  if (options.tile_px < kMinTilePx) {
    return Invalid("tile_px must be >= 2, got " + std::to_string(options.tile_px));
  }
  if (static_cast<int64_t>(options.tiles_x) * options.tile_px > kMaxSidePx) {
    return Invalid("tiles_x * tile_px must be <= 16384 px, got " +
                   std::to_string(static_cast<int64_t>(options.tiles_x) * options.tile_px));
  }
  if (static_cast<int64_t>(options.tiles_y) * options.tile_px > kMaxSidePx) {
    return Invalid("tiles_y * tile_px must be <= 16384 px, got " +
                   std::to_string(static_cast<int64_t>(options.tiles_y) * options.tile_px));
  }
  if (options.min_room_tiles < 1 || options.min_room_tiles > kMaxRoomTiles) {
    return Invalid("min_room_tiles must be in [1, 64], got " +
                   std::to_string(options.min_room_tiles));
  }
  if (options.max_room_tiles < options.min_room_tiles || options.max_room_tiles > kMaxRoomTiles) {
    return Invalid("max_room_tiles must be in [min_room_tiles, 64], got " +
                   std::to_string(options.max_room_tiles));
  }
  if (options.min_free_permille < 0 || options.min_free_permille >= 1000) {
    return Invalid("min_free_permille must be in [0, 999], got " +
                   std::to_string(options.min_free_permille));
  }
  if (options.max_free_permille <= options.min_free_permille || options.max_free_permille > 1000) {
    return Invalid("max_free_permille must be in (min_free_permille, 1000], got " +
                   std::to_string(options.max_free_permille));
  }
  if (options.loops < 0 || options.loops > 1000) {
    return Invalid("loops must be in [0, 1000], got " + std::to_string(options.loops));
  }
  return absl::OkStatus();
}

GrayImage GenerateDungeon(uint64_t seed, const DungeonOptions& options) {
  // Attempts are ranked by (distance to the free window, loop-count error); the first perfect one
  // wins.
  Layout best;
  std::pair<int64_t, int> best_score = {std::numeric_limits<int64_t>::max(), 0};
  const int64_t tiles = static_cast<int64_t>(options.tiles_x) * options.tiles_y;
  const int attempts = static_cast<int>(
      std::clamp<int64_t>(kMaxAttempts * kFullAttemptsTiles / tiles, kMinAttempts, kMaxAttempts));
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const uint64_t sub_seed = seed ^ (static_cast<uint64_t>(attempt) * 0xD1B54A32D192ED03ULL);
    Layout layout = Builder(options, sub_seed).Build();
    const std::pair<int64_t, int> score = {WindowDistance(layout, options),
                                           std::abs(CountHoles(layout) - options.loops)};
    if (score < best_score) {
      best_score = score;
      best = std::move(layout);
      if (score == std::pair<int64_t, int>{0, 0}) break;
    }
  }
  return Render(best, options.tile_px);
}

}  // namespace helm
