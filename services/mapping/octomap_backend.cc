#include "services/mapping/octomap_backend.h"

#include <unordered_set>

#include "common/grid_walk.h"
#include "octomap/OcTree.h"

namespace helm {
namespace {

// The tree lives in a cell-aligned local frame: cell (c, r) is the voxel centred at
// ((c + 0.5)·0.4, (r + 0.5)·0.4, 0.2), so voxel keys and grid cells coincide exactly.
class OctomapBackend final : public BeliefBackend {
 public:
  explicit OctomapBackend(const Grid& frame)
      : tree_(kCellSize),
        projection_(frame.width(), frame.height(), kUnknown, frame.origin_x(), frame.origin_y()) {}

  std::string name() const override { return "octomap"; }

  int Integrate(const Scan& scan, BeliefDelta* changes) override {
    std::unordered_set<octomap::OcTreeKey, octomap::OcTreeKey::KeyHash> touched;
    if (!scan.ray_aims.empty()) {
      // Each ray through the voxels the sensor's own 4-connected walk crossed (OctoMap's 3D DDA
      // would cut wall corners the LiDAR cannot see through): free along it, the last cell
      // occupied when the ray hit an obstacle.
      for (size_t k = 0; k < scan.ray_aims.size(); ++k) {
        const uint32_t length = scan.ray_lengths[k];
        const bool hit = scan.ray_hit[k] != 0;
        uint32_t i = 0;
        WalkCells(scan.origin, scan.ray_aims[k], [&](int c, int r) {
          if (i >= length || !projection_.Contains(c, r)) return false;
          const octomap::OcTreeKey key = tree_.coordToKey(Centre({c, r}));
          tree_.updateNode(key, hit && i + 1 == length, true);
          touched.insert(key);
          ++i;
          return true;
        });
      }
    } else {
      // Scans without ray structure: each observed cell is one measurement.
      for (size_t i = 0; i < scan.cells.size(); ++i) {
        const octomap::OcTreeKey key = tree_.coordToKey(Centre(scan.cells[i]));
        tree_.updateNode(key, scan.values[i] == kOccupied, true);
        touched.insert(key);
      }
    }
    tree_.updateInnerOccupancy();
    int changed = 0;
    for (const octomap::OcTreeKey& key : touched) {
      const int c = static_cast<int>(key[0]) - kKeyOffset;
      const int r = static_cast<int>(key[1]) - kKeyOffset;
      if (!projection_.Contains(c, r)) continue;
      const octomap::OcTreeNode* node = tree_.search(key);
      const uint8_t v =
          node == nullptr ? kUnknown : (tree_.isNodeOccupied(node) ? kOccupied : kFree);
      const uint8_t old = projection_.at(c, r);
      if (v == old) continue;
      if (old == kFree) --free_;
      if (old == kOccupied) --occupied_;
      if (v == kFree) ++free_;
      if (v == kOccupied) ++occupied_;
      projection_.set(c, r, v);
      ++changed;
      if (changes) changes->Add(static_cast<uint32_t>(r * projection_.width() + c), v);
    }
    return changed;
  }

  void Restore(const Grid& belief) override {
    Scan cells;
    for (int r = 0; r < belief.height(); ++r) {
      for (int c = 0; c < belief.width(); ++c) {
        if (belief.at(c, r) == kUnknown) continue;
        cells.cells.push_back({c, r});
        cells.values.push_back(belief.at(c, r));
      }
    }
    Integrate(cells, nullptr);
  }

  Grid Belief() const override { return projection_; }
  int free_cells() const override { return free_; }
  int occupied_cells() const override { return occupied_; }

 private:
  static constexpr int kKeyOffset = 32768;  // OcTreeKey of coordinate 0 at 16 levels
  static octomap::point3d Centre(const Cell& c) {
    return {static_cast<float>((c.c + 0.5) * kCellSize),
            static_cast<float>((c.r + 0.5) * kCellSize), static_cast<float>(0.5 * kCellSize)};
  }

  octomap::OcTree tree_;
  Grid projection_;
  int free_ = 0;
  int occupied_ = 0;
};

}  // namespace

std::unique_ptr<BeliefBackend> CreateOctomapBackend(const Grid& frame) {
  return std::make_unique<OctomapBackend>(frame);
}

}  // namespace helm
