// The `nearest` planner against the reference runs of the original environment code
// (shared/spec/reference/nearest_reference.csv, protocol §13): on all 200 dare_train maps the mean
// travel distance at both done tests must be within 2 % of the reference mean. Step-for-step
// equality is not required (shortest-path ties follow Python set order in the original).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/mission/episode.h"
#include "services/mission/planner/planner.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

namespace fs = std::filesystem;

struct ReferenceRow {
  double coverage_distance = 0;
  double utility_distance = 0;
};

std::map<std::string, ReferenceRow> ReadReference(const fs::path& path) {
  std::map<std::string, ReferenceRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() < 6) continue;
    // episode_index,map_file,moves_until_utility_zero,dist_at_utility_zero_m,
    // moves_until_remaining_le_250,dist_at_remaining_le_250_m,...
    rows[f[1]] = {std::stod(f[5]), std::stod(f[3])};
  }
  return rows;
}

TEST(NearestReferenceTest, MeanDistanceWithinTwoPercentOfTheOriginal) {
  const char* env = std::getenv("HELM_SHARED_DIR");
  if (env == nullptr) GTEST_SKIP() << "HELM_SHARED_DIR unset";
  const fs::path shared(env);
  const fs::path csv = shared / "spec/reference/nearest_reference.csv";
  const fs::path maps = shared / "maps/dare_train";
  if (!fs::exists(csv) || !fs::is_directory(maps)) GTEST_SKIP() << "shared reference data absent";

  const std::map<std::string, ReferenceRow> reference = ReadReference(csv);
  ASSERT_EQ(reference.size(), 200u);
  double ref_cov = 0, ref_util = 0, our_cov = 0, our_util = 0;
  int identical = 0;
  for (const auto& [name, ref] : reference) {
    absl::StatusOr<World> world = LoadDareMap((maps / name).string());
    ASSERT_TRUE(world.ok()) << world.status();
    auto planner = CreatePlanner("nearest", {});
    ASSERT_TRUE(planner.ok());
    absl::StatusOr<EpisodeResult> r = RunEpisode(*world, **planner, EpisodeOptions{});
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_TRUE(r->coverage_done.has_value()) << name;
    ASSERT_TRUE(r->utility_done.has_value()) << name;
    ref_cov += ref.coverage_distance;
    ref_util += ref.utility_distance;
    our_cov += r->coverage_done->distance;
    our_util += r->utility_done->distance;
    identical += std::abs(r->utility_done->distance - ref.utility_distance) < 0.01;
  }
  const double n = static_cast<double>(reference.size());
  RecordProperty("identical_maps", identical);
  EXPECT_NEAR(our_cov / n, ref_cov / n, 0.02 * ref_cov / n)
      << "coverage-done mean: ours " << our_cov / n << " m, reference " << ref_cov / n << " m";
  EXPECT_NEAR(our_util / n, ref_util / n, 0.02 * ref_util / n)
      << "utility-done mean: ours " << our_util / n << " m, reference " << ref_util / n << " m";
}

}  // namespace
}  // namespace helm
