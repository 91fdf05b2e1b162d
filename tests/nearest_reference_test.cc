// The `nearest` planner against the reference runs of the original environment code
// (shared/spec/reference/nearest_reference.csv, protocol §13): on all 200 dare_train maps the mean
// travel distance at both done tests must be within 2 % of the reference mean. Step-for-step
// equality is not required (shortest-path ties follow Python set order in the original).
#include <cmath>
#include <filesystem>
#include <string>

#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/mission/episode.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

namespace fs = std::filesystem;

TEST(NearestReferenceTest, MeanDistanceWithinTwoPercentOfTheOriginal) {
  HELM_REQUIRE_SHARED(shared);
  const fs::path maps = *shared / "maps" / "dare_train";
  // episode_index,map_file,moves_until_utility_zero,dist_at_utility_zero_m,
  // moves_until_remaining_le_250,dist_at_remaining_le_250_m,...
  const auto rows = shared_data::ReadCsv(*shared / "spec" / "reference" / "nearest_reference.csv");
  ASSERT_EQ(rows.size(), 201u);
  double ref_cov = 0, ref_util = 0, our_cov = 0, our_util = 0;
  int identical = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::string& name = rows[i][1];
    const double ref_utility = std::stod(rows[i][3]);
    const double ref_coverage = std::stod(rows[i][5]);
    absl::StatusOr<World> world = LoadDareMap((maps / name).string());
    ASSERT_TRUE(world.ok()) << world.status();
    auto planner = CreatePlanner("nearest", {});
    ASSERT_TRUE(planner.ok());
    absl::StatusOr<EpisodeResult> r = RunEpisode(*world, **planner, EpisodeOptions{});
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_TRUE(r->coverage_done.has_value()) << name;
    ASSERT_TRUE(r->utility_done.has_value()) << name;
    ref_cov += ref_coverage;
    ref_util += ref_utility;
    our_cov += r->coverage_done->distance;
    our_util += r->utility_done->distance;
    identical += std::abs(r->utility_done->distance - ref_utility) < 0.01;
  }
  const double n = static_cast<double>(rows.size() - 1);
  RecordProperty("identical_maps", identical);
  EXPECT_NEAR(our_cov / n, ref_cov / n, 0.02 * ref_cov / n)
      << "coverage-done mean: ours " << our_cov / n << " m, reference " << ref_cov / n << " m";
  EXPECT_NEAR(our_util / n, ref_util / n, 0.02 * ref_util / n)
      << "utility-done mean: ours " << our_util / n << " m, reference " << ref_util / n << " m";
}

}  // namespace
}  // namespace helm
