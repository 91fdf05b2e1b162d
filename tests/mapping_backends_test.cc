// The two mapping backends explore the same map to completion through the mission loop, and their
// final beliefs agree: ≥ 97 % of the cells known to both hold the same value, and the numbers of
// known cells differ by ≤ 5 %.
#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "services/mission/mission_manager.h"
#include "services/mission/testing/local_stack.h"

namespace helm {
namespace {

Grid Explore(const WorldSpec& world, const std::string& backend, MissionSnapshot* snap) {
  MissionSpec spec;
  spec.world = world;
  spec.planner = "nearest";
  spec.mapping_backend = backend;
  test_support::LocalRun run = test_support::RunLocalMission(spec);
  *snap = run.status;
  return std::move(run.final_belief);
}

void ExpectBackendsAgree(const WorldSpec& world) {
  MissionSnapshot grid_snap, octo_snap;
  const Grid grid = Explore(world, "grid", &grid_snap);
  const Grid octo = Explore(world, "octomap", &octo_snap);
  EXPECT_EQ(grid_snap.state, MissionState::kSucceeded) << grid_snap.message;
  EXPECT_EQ(octo_snap.state, MissionState::kSucceeded) << octo_snap.message;
  ASSERT_EQ(grid.cells().size(), octo.cells().size());
  int both = 0, agree = 0, known_grid = 0, known_octo = 0;
  for (size_t i = 0; i < grid.cells().size(); ++i) {
    const bool kg = grid.cells()[i] != kUnknown;
    const bool ko = octo.cells()[i] != kUnknown;
    known_grid += kg;
    known_octo += ko;
    if (kg && ko) {
      ++both;
      agree += grid.cells()[i] == octo.cells()[i];
    }
  }
  ASSERT_GT(both, 10000);
  const double agreement = static_cast<double>(agree) / both;
  const double known_diff = std::abs(known_grid - known_octo) / static_cast<double>(known_grid);
  ::testing::Test::RecordProperty("agreement", std::to_string(agreement));
  ::testing::Test::RecordProperty("known_difference", std::to_string(known_diff));
  EXPECT_GE(agreement, 0.97) << agree << " of " << both;
  EXPECT_LE(known_diff, 0.05) << known_grid << " vs " << known_octo;
}

TEST(MappingBackendsTest, AgreeOnAGeneratedDungeon) {
  WorldSpec world;
  world.seed = 5;
  ExpectBackendsAgree(world);
}

TEST(MappingBackendsTest, AgreeOnASharedDareMap) {
  HELM_REQUIRE_SHARED(shared);
  WorldSpec world;
  world.map_path = (*shared / "maps" / "dare_train" / "1.png").string();
  ExpectBackendsAgree(world);
}

}  // namespace
}  // namespace helm
