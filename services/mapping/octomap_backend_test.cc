#include "services/mapping/octomap_backend.h"

#include "gtest/gtest.h"
#include "services/simulation/lidar.h"

namespace helm {
namespace {

// A 60×60 room with a wall ring, the robot in the middle.
Grid Room() {
  Grid gt(60, 60, kFree, -12.0, -12.0);
  for (int i = 0; i < 60; ++i) {
    gt.set(i, 0, kOccupied);
    gt.set(i, 59, kOccupied);
    gt.set(0, i, kOccupied);
    gt.set(59, i, kOccupied);
  }
  return gt;
}

TEST(OctomapBackendTest, RaysCarveFreeSpaceAndMarkTheWallsTheyHit) {
  const Grid gt = Room();
  absl::StatusOr<std::unique_ptr<BeliefBackend>> b = CreateBeliefBackend("octomap", gt);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ((*b)->name(), "octomap");
  const Scan scan = CastScan(gt, {30, 30});
  ASSERT_EQ(scan.ray_aims.size(), 720u);
  BeliefDelta delta;
  const int changed = (*b)->Integrate(scan, &delta);
  EXPECT_GT(changed, 2000);
  EXPECT_EQ(delta.index.size(), static_cast<size_t>(changed));
  const Grid belief = (*b)->Belief();
  // The cells next to the robot are free, the wall straight ahead is occupied.
  EXPECT_EQ(belief.at(31, 30), kFree);
  EXPECT_EQ(belief.at(59, 30), kOccupied);
  EXPECT_EQ(belief.at(30, 0), kOccupied);
  EXPECT_EQ(belief.Count(kFree), (*b)->free_cells());
  EXPECT_EQ(belief.Count(kOccupied), (*b)->occupied_cells());
  // The delta reproduces the belief from an all-unknown grid.
  Grid replay(gt.width(), gt.height(), kUnknown, gt.origin_x(), gt.origin_y());
  for (size_t k = 0; k < delta.index.size(); ++k)
    replay.mutable_cells()[delta.index[k]] = delta.value[k];
  EXPECT_EQ(replay.cells(), belief.cells());
  // Agreement with the exact grid backend on the cells both know.
  absl::StatusOr<std::unique_ptr<BeliefBackend>> g = CreateBeliefBackend("grid", gt);
  ASSERT_TRUE(g.ok());
  (*g)->Integrate(scan, nullptr);
  const Grid exact = (*g)->Belief();
  int both = 0, agree = 0;
  for (size_t i = 0; i < exact.cells().size(); ++i) {
    if (exact.cells()[i] == kUnknown || belief.cells()[i] == kUnknown) continue;
    ++both;
    agree += exact.cells()[i] == belief.cells()[i];
  }
  ASSERT_GT(both, 2000);
  EXPECT_GE(static_cast<double>(agree) / both, 0.97);
  // A second identical scan changes nothing it has not already settled.
  EXPECT_LE((*b)->Integrate(scan, nullptr), changed / 10);
}

TEST(OctomapBackendTest, UnknownBackendIsRejectedWithTheKnownOnes) {
  absl::StatusOr<std::unique_ptr<BeliefBackend>> b = CreateBeliefBackend("voxblox", Room());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("grid, octomap"), std::string::npos) << b.status();
}

}  // namespace
}  // namespace helm
