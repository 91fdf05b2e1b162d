#include "services/mission/environment.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/grid.h"
#include "common/pyfloat.h"
#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "services/graph/node_store.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

namespace fs = std::filesystem;
using ::helm::shared_data::ReadCsv;

int ColumnIndex(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

// Sorted (as strings) *.png names of a folder, the original's listing order (§2).
std::vector<std::string> SortedPngNames(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Everything the initial-state reference lists for one map, as text in the CSV's format.
std::map<std::string, std::string> InitialColumns(const World& world, const ExplorationEnv& env) {
  const StepState s = env.State();
  const NodeStore& store = env.graph().store();
  const int robot = env.graph().robot_node();
  std::map<std::string, std::string> out;
  out["start_col"] = absl::StrCat(world.start_cell.c);
  out["start_row"] = absl::StrCat(world.start_cell.r);
  out["origin_x"] = PyRepr(world.ground_truth.origin_x());
  out["origin_y"] = PyRepr(world.ground_truth.origin_y());
  out["gt_free_cells"] = absl::StrCat(world.free_cells);
  out["belief_free_t0"] = absl::StrCat(s.belief_free);
  out["belief_occupied_t0"] = absl::StrCat(s.belief_occupied);
  out["global_frontiers_t0"] = absl::StrCat(s.global_frontiers);
  out["window_frontiers_t0"] = absl::StrCat(s.window_frontiers);
  out["window_x0"] = PyRepr(s.window_x0);
  out["window_y0"] = PyRepr(s.window_y0);
  out["window_w"] = absl::StrCat(s.window_w);
  out["window_h"] = absl::StrCat(s.window_h);
  out["n_nodes_t0"] = absl::StrCat(s.totals.nodes);
  out["utility_sum_t0"] = absl::StrCat(s.totals.utility_sum);
  out["n_utility_nodes_t0"] = absl::StrCat(s.totals.utility_nodes);
  // Measured against the reference on all 200 maps: this column is the start node's degree
  // (its linked neighbours), NOT the length of the original's neighbour list, which also holds
  // the node's own coordinates (§7) and would be one larger.
  out["start_node_neighbours_t0"] =
      robot < 0 ? "-1" : absl::StrCat(store.adjacency()[robot].size());
  out["start_node_utility_t0"] = robot < 0 ? "-1" : absl::StrCat(store.node(robot).utility);
  return out;
}

TEST(EnvironmentTest, InitialStateMatchesReferenceOnAllMaps) {
  HELM_REQUIRE_SHARED(shared);
  const fs::path maps = *shared / "maps" / "dare_train";
  const auto rows = ReadCsv(*shared / "spec" / "reference" / "initial_state_reference.csv");
  ASSERT_GT(rows.size(), 1u);
  const std::vector<std::string>& header = rows[0];
  const int c_index = ColumnIndex(header, "episode_index");
  const int c_map = ColumnIndex(header, "map_file");
  ASSERT_GE(c_index, 0);
  ASSERT_GE(c_map, 0);
  ASSERT_EQ(rows.size(), 201u) << "expected 200 maps in the reference";

  const std::vector<std::string> listing = SortedPngNames(maps);
  ASSERT_EQ(listing.size(), 200u);

  std::vector<std::string> mismatches;
  int compared = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string>& row = rows[i];
    ASSERT_EQ(row.size(), header.size()) << "reference row " << i;
    const std::string& map = row[c_map];
    const int index = std::stoi(row[c_index]);
    if (index < 0 || index >= static_cast<int>(listing.size()) || listing[index] != map) {
      mismatches.push_back(absl::StrCat(map, ": episode_index ", index,
                                        " is not its position in the sorted listing"));
    }
    absl::StatusOr<World> world = LoadDareMap((maps / map).string());
    if (!world.ok()) {
      mismatches.push_back(absl::StrCat(map, ": ", world.status().ToString()));
      continue;
    }
    const ExplorationEnv env(*world);
    const std::map<std::string, std::string> actual = InitialColumns(*world, env);
    for (size_t c = 0; c < header.size(); ++c) {
      if (static_cast<int>(c) == c_index || static_cast<int>(c) == c_map) continue;
      const auto it = actual.find(header[c]);
      if (it == actual.end()) {
        mismatches.push_back(absl::StrCat("unknown column ", header[c]));
        continue;
      }
      ++compared;
      if (it->second != row[c]) {
        mismatches.push_back(
            absl::StrCat(map, " ", header[c], ": expected ", row[c], ", actual ", it->second));
      }
    }
  }
  EXPECT_EQ(compared, 200 * 18);
  std::string report;
  for (size_t i = 0; i < mismatches.size() && i < 60; ++i) report += mismatches[i] + "\n";
  EXPECT_TRUE(mismatches.empty()) << mismatches.size() << " mismatches, first ones:\n" << report;
}

// Replays a reference trace (recorded positions as moves) and compares every column of every
// step with the reference.
void CheckTrace(const fs::path& shared, const std::string& map, const std::string& trace) {
  absl::StatusOr<World> world = LoadDareMap((shared / "maps" / "dare_train" / map).string());
  ASSERT_TRUE(world.ok()) << world.status();
  const auto rows = ReadCsv(shared / "spec" / "reference" / trace);
  ASSERT_GT(rows.size(), 2u);
  const std::vector<std::string>& h = rows[0];
  auto col = [&](const char* name) {
    const int c = ColumnIndex(h, name);
    EXPECT_GE(c, 0) << "reference column " << name << " missing";
    return c;
  };
  const int cx = col("x");
  const int cy = col("y");
  const int ctravel = col("travel_dist");
  ASSERT_GE(cx, 0);
  ASSERT_GE(cy, 0);
  ASSERT_GE(ctravel, 0);

  ExplorationEnv env(*world);
  std::vector<std::string> mismatches;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string>& row = rows[i];
    ASSERT_EQ(row.size(), h.size()) << trace << " line " << i + 1;
    const Point2 p{std::stod(row[cx]), std::stod(row[cy])};
    if (i == 1) {
      ASSERT_EQ(env.robot(), p) << "trace does not start at the robot's start";
    } else {
      const absl::Status s = env.MoveTo(p);
      ASSERT_TRUE(s.ok()) << trace << " line " << i + 1 << ": " << s;
    }
    const StepState st = env.State();
    const std::map<std::string, std::string> actual = {
        {"step", absl::StrCat(st.step)},
        {"x", PyRepr(st.pose.x)},
        {"y", PyRepr(st.pose.y)},
        {"belief_free", absl::StrCat(st.belief_free)},
        {"belief_occupied", absl::StrCat(st.belief_occupied)},
        {"remaining_free", absl::StrCat(st.remaining_free)},
        {"window_x0", PyRepr(st.window_x0)},
        {"window_y0", PyRepr(st.window_y0)},
        {"window_w", absl::StrCat(st.window_w)},
        {"window_h", absl::StrCat(st.window_h)},
        {"window_frontiers", absl::StrCat(st.window_frontiers)},
        {"global_frontiers", absl::StrCat(st.global_frontiers)},
        {"n_nodes", absl::StrCat(st.totals.nodes)},
        {"n_edges", absl::StrCat(st.totals.edges)},
        {"utility_sum", absl::StrCat(st.totals.utility_sum)},
        {"n_utility_nodes", absl::StrCat(st.totals.utility_nodes)},
        {"max_utility", absl::StrCat(st.totals.max_utility)},
    };
    for (size_t c = 0; c < h.size(); ++c) {
      if (static_cast<int>(c) == ctravel) {
        // The reference rounds the distance to at most 6 decimals.
        const double expected = std::stod(row[c]);
        if (std::fabs(st.travel_distance - expected) > 5.1e-7) {
          mismatches.push_back(absl::StrCat("line ", i + 1, " travel_dist: expected ", row[c],
                                            ", actual ", PyRepr(st.travel_distance)));
        }
        continue;
      }
      const auto it = actual.find(h[c]);
      if (it == actual.end()) {
        mismatches.push_back(absl::StrCat("unknown column ", h[c]));
      } else if (it->second != row[c]) {
        mismatches.push_back(absl::StrCat("line ", i + 1, " ", h[c], ": expected ", row[c],
                                          ", actual ", it->second));
      }
    }
    if (mismatches.size() > 40) break;
  }
  std::string report;
  for (const std::string& m : mismatches) report += m + "\n";
  EXPECT_TRUE(mismatches.empty()) << map << " / " << trace << ":\n" << report;
}

TEST(EnvironmentTest, ReplayMatchesTrace1) {
  HELM_REQUIRE_SHARED(shared);
  CheckTrace(*shared, "1.png", "trace_1.csv");
}

TEST(EnvironmentTest, ReplayMatchesTrace10) {
  HELM_REQUIRE_SHARED(shared);
  CheckTrace(*shared, "10.png", "trace_10.csv");
}

TEST(EnvironmentTest, ReplayMatchesTrace100) {
  HELM_REQUIRE_SHARED(shared);
  CheckTrace(*shared, "100.png", "trace_100.csv");
}

// ----- Behaviour on a generated world (no shared data needed) -----

World MakeWorld(uint64_t seed) {
  absl::StatusOr<World> w = GenerateWorld(seed);
  EXPECT_TRUE(w.ok()) << w.status();
  return w.ok() ? *std::move(w) : World{};
}

// The whole observable state in one comparable value.
struct Snapshot {
  StepState state;
  std::vector<uint8_t> belief;
  std::vector<Point2> trajectory;
  int nodes = 0;
  int edges = 0;
};

Snapshot Take(const ExplorationEnv& env) {
  return {env.State(), env.belief().grid().cells(), env.trajectory(), env.graph().store().size(),
          env.graph().store().edge_count()};
}

void ExpectSameSnapshot(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.state.step, b.state.step);
  EXPECT_EQ(a.state.pose, b.state.pose);
  EXPECT_EQ(a.state.travel_distance, b.state.travel_distance);
  EXPECT_EQ(a.state.belief_free, b.state.belief_free);
  EXPECT_EQ(a.state.belief_occupied, b.state.belief_occupied);
  EXPECT_EQ(a.state.remaining_free, b.state.remaining_free);
  EXPECT_EQ(a.state.window_x0, b.state.window_x0);
  EXPECT_EQ(a.state.window_y0, b.state.window_y0);
  EXPECT_EQ(a.state.window_w, b.state.window_w);
  EXPECT_EQ(a.state.window_h, b.state.window_h);
  EXPECT_EQ(a.state.window_frontiers, b.state.window_frontiers);
  EXPECT_EQ(a.state.totals.utility_sum, b.state.totals.utility_sum);
  EXPECT_TRUE(a.belief == b.belief) << "belief changed";
  EXPECT_EQ(a.trajectory.size(), b.trajectory.size());
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.edges, b.edges);
}

// Some neighbour of the robot's node in the graph (there is one after the first update).
Point2 SomeNeighbour(const ExplorationEnv& env) {
  const int robot = env.graph().robot_node();
  EXPECT_GE(robot, 0);
  if (robot < 0) return env.robot();
  const auto& adj = env.graph().store().adjacency()[robot];
  EXPECT_FALSE(adj.empty());
  if (adj.empty()) return env.robot();
  return env.graph().store().node(adj.front().to).position;
}

TEST(EnvironmentTest, StartsAtOriginWithZeroTravel) {
  const World world = MakeWorld(1);
  const ExplorationEnv env(world);
  EXPECT_EQ(env.robot(), (Point2{0.0, 0.0}));
  EXPECT_EQ(env.step(), 0);
  EXPECT_EQ(env.travel_distance(), 0.0);
  ASSERT_EQ(env.trajectory().size(), 1u);
  const StepState s = env.State();
  EXPECT_EQ(s.step, 0);
  EXPECT_EQ(s.travel_distance, 0.0);
  EXPECT_GT(s.belief_free, 0);
  EXPECT_EQ(s.remaining_free, world.free_cells - s.belief_free);
  EXPECT_EQ(s.remaining_free, env.RemainingFree());
  EXPECT_DOUBLE_EQ(s.explored_ratio, static_cast<double>(s.belief_free) / world.free_cells);
  EXPECT_GE(env.graph().robot_node(), 0);
  EXPECT_GT(s.totals.nodes, 0);
}

TEST(EnvironmentTest, MoveToOccupiedCellIsRejectedAndChangesNothing) {
  const World world = MakeWorld(1);
  ExplorationEnv env(world);
  // Walk one edge first so that the state is not the trivial start state.
  ASSERT_TRUE(env.MoveTo(SomeNeighbour(env)).ok());
  const Snapshot before = Take(env);
  // Cell (0, 0) is on the wall border of every generated dungeon.
  ASSERT_EQ(world.ground_truth.at(0, 0), kOccupied);
  const absl::Status s = env.MoveTo(world.ground_truth.WorldOf(0, 0));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  ExpectSameSnapshot(before, Take(env));
}

TEST(EnvironmentTest, MoveOutsideTheMapIsRejectedAndChangesNothing) {
  const World world = MakeWorld(2);
  ExplorationEnv env(world);
  const Snapshot before = Take(env);
  const Grid& gt = world.ground_truth;
  const std::vector<Point2> outside = {
      gt.WorldOf(-1, 0),          gt.WorldOf(0, -1), gt.WorldOf(gt.width(), 5),
      gt.WorldOf(5, gt.height()), {1e4, 1e4},        {-1e4, 0.0},
  };
  for (const Point2& p : outside) {
    const absl::Status s = env.MoveTo(p);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << "(" << p.x << ", " << p.y << ")";
  }
  ExpectSameSnapshot(before, Take(env));
}

TEST(EnvironmentTest, StayMoveAddsNoDistanceButCountsAStep) {
  const World world = MakeWorld(3);
  ExplorationEnv env(world);
  const StepState before = env.State();
  ASSERT_TRUE(env.MoveTo(env.robot()).ok());
  const StepState after = env.State();
  EXPECT_EQ(after.step, before.step + 1);
  EXPECT_EQ(after.travel_distance, 0.0);
  EXPECT_EQ(after.pose, before.pose);
  // Nothing new can be seen from the same cell.
  EXPECT_EQ(after.belief_free, before.belief_free);
  EXPECT_EQ(after.belief_occupied, before.belief_occupied);
  ASSERT_EQ(env.trajectory().size(), 2u);
  EXPECT_EQ(env.trajectory()[1], env.trajectory()[0]);
}

TEST(EnvironmentTest, MoveAddsEuclideanLengthAndSeesMore) {
  const World world = MakeWorld(4);
  ExplorationEnv env(world);
  double expected = 0.0;
  for (int i = 0; i < 6; ++i) {
    const Point2 from = env.robot();
    const Point2 to = SomeNeighbour(env);
    const int free_before = env.belief().free_cells();
    ASSERT_TRUE(env.MoveTo(to).ok()) << "move " << i;
    expected += std::sqrt((to.x - from.x) * (to.x - from.x) + (to.y - from.y) * (to.y - from.y));
    EXPECT_EQ(env.robot(), to);
    EXPECT_EQ(env.step(), i + 1);
    EXPECT_DOUBLE_EQ(env.travel_distance(), expected);
    EXPECT_GE(env.belief().free_cells(), free_before);
    EXPECT_EQ(env.State().step, i + 1);
  }
  ASSERT_EQ(env.trajectory().size(), 7u);
  EXPECT_EQ(env.trajectory().back(), env.robot());
}

TEST(EnvironmentTest, CoverageDoneMatchesRemainingThreshold) {
  const World world = MakeWorld(5);
  const ExplorationEnv env(world);
  EXPECT_EQ(env.CoverageDone(), env.RemainingFree() <= kCoverageDoneRemaining);
  EXPECT_FALSE(env.CoverageDone()) << "one scan cannot cover a whole dungeon";
  EXPECT_EQ(env.UtilityDone(), env.State().totals.utility_sum == 0);
}

}  // namespace
}  // namespace helm
