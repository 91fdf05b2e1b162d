#include "services/mission/episode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

// Longest lattice edge of the 5 × 5 block: ‖(8, 8)‖ = 11.3137 m.
constexpr double kMaxEdge = 11.32;

const World& GeneratedWorld(uint64_t seed) {
  static std::map<uint64_t, World>* cache = new std::map<uint64_t, World>();
  auto it = cache->find(seed);
  if (it == cache->end()) {
    absl::StatusOr<World> w = GenerateWorld(seed);
    EXPECT_TRUE(w.ok()) << w.status();
    it = cache->emplace(seed, w.ok() ? *std::move(w) : World{}).first;
  }
  return it->second;
}

absl::StatusOr<EpisodeResult> RunPlanner(const std::string& planner_name, const World& world,
                                         const EpisodeOptions& options, uint64_t seed = 1) {
  absl::StatusOr<std::unique_ptr<PlannerInterface>> planner =
      CreatePlanner(planner_name, {.seed = seed});
  if (!planner.ok()) return planner.status();
  return RunEpisode(world, **planner, options, seed);
}

bool OnLattice(double v) { return std::nearbyint(v / 4.0) * 4.0 == v; }

// Everything an episode record must satisfy, whatever the planner.
void CheckInvariants(const EpisodeResult& r, const World& world, const EpisodeOptions& options) {
  ASSERT_FALSE(r.steps.empty());
  ASSERT_EQ(r.steps.size(), static_cast<size_t>(r.moves) + 1);
  EXPECT_EQ(r.map, world.name);
  EXPECT_LE(r.moves, options.max_moves);

  // Step 0 is the start.
  const StepState& s0 = r.steps[0].state;
  EXPECT_EQ(s0.step, 0);
  EXPECT_EQ(s0.pose, world.start());
  EXPECT_EQ(s0.pose, (Point2{0.0, 0.0}));
  EXPECT_EQ(s0.travel_distance, 0.0);

  // Consecutive steps, lattice jumps of at most one block edge, distance = Σ Euclidean lengths.
  double sum = 0.0;
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const StepState& s = r.steps[i].state;
    EXPECT_EQ(s.step, static_cast<int>(i));
    EXPECT_TRUE(OnLattice(s.pose.x) && OnLattice(s.pose.y))
        << "step " << i << " at (" << s.pose.x << ", " << s.pose.y << ") is not a 4 m node";
    const Cell cell = world.ground_truth.CellOf(s.pose);
    ASSERT_TRUE(world.ground_truth.Contains(cell.c, cell.r)) << "step " << i;
    EXPECT_EQ(world.ground_truth.at(cell.c, cell.r), kFree) << "step " << i;
    EXPECT_EQ(s.remaining_free, world.free_cells - s.belief_free) << "step " << i;
    if (i > 0) {
      const Point2& a = r.steps[i - 1].state.pose;
      const double d = std::hypot(s.pose.x - a.x, s.pose.y - a.y);
      EXPECT_LE(d, kMaxEdge) << "step " << i << " jumps " << d << " m";
      sum += d;
      EXPECT_NEAR(s.travel_distance, sum, 1e-9) << "step " << i;
    }
  }
  EXPECT_NEAR(r.distance, sum, 1e-9);
  EXPECT_EQ(r.distance, r.steps.back().state.travel_distance);

  // Trajectory = the poses of the steps.
  ASSERT_EQ(r.trajectory.size(), r.steps.size());
  for (size_t i = 0; i < r.steps.size(); ++i) EXPECT_EQ(r.trajectory[i], r.steps[i].state.pose);

  // Done marks: the first step where each test holds.
  int first_cov = -1;
  int first_util = -1;
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const StepState& s = r.steps[i].state;
    if (first_cov < 0 && s.remaining_free <= kCoverageDoneRemaining) {
      first_cov = static_cast<int>(i);
    }
    if (first_util < 0 && s.totals.utility_sum == 0) first_util = static_cast<int>(i);
  }
  EXPECT_EQ(r.coverage_done.has_value(), first_cov >= 0);
  if (r.coverage_done && first_cov >= 0) {
    EXPECT_EQ(r.coverage_done->moves, first_cov);
    EXPECT_EQ(r.coverage_done->distance, r.steps[first_cov].state.travel_distance);
  }
  EXPECT_EQ(r.utility_done.has_value(), first_util >= 0);
  if (r.utility_done && first_util >= 0) {
    EXPECT_EQ(r.utility_done->moves, first_util);
    EXPECT_EQ(r.utility_done->distance, r.steps[first_util].state.travel_distance);
  }

  // The 128-move mark.
  const int capped = std::min(r.moves, kDareMoveCap);
  EXPECT_EQ(r.at_dare_cap.moves, capped);
  EXPECT_EQ(r.at_dare_cap.distance, r.steps[capped].state.travel_distance);
  EXPECT_EQ(r.remaining_at_dare_cap, r.steps[capped].state.remaining_free);

  EXPECT_EQ(r.final_remaining, r.steps.back().state.remaining_free);
  EXPECT_DOUBLE_EQ(r.final_explored_ratio, r.steps.back().state.explored_ratio);
  EXPECT_DOUBLE_EQ(r.final_explored_ratio,
                   static_cast<double>(r.steps.back().state.belief_free) / world.free_cells);
}

TEST(EpisodeTest, EveryPlannerCompletesGeneratedMaps) {
  const EpisodeOptions options;  // utility stop, cap 512
  for (uint64_t seed : {1u, 2u}) {
    const World& world = GeneratedWorld(seed);
    for (const std::string& name : PlannerNames()) {
      SCOPED_TRACE(name + " on " + world.name);
      absl::StatusOr<EpisodeResult> r = RunPlanner(name, world, options, seed);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_EQ(r->planner, name);
      EXPECT_EQ(r->seed, seed);
      ASSERT_TRUE(r->coverage_done.has_value());
      ASSERT_TRUE(r->utility_done.has_value());
      EXPECT_TRUE(r->coverage_success(kDefaultMoveCap));
      EXPECT_TRUE(r->utility_success(kDefaultMoveCap));
      EXPECT_FALSE(r->hit_move_cap);
      EXPECT_LE(r->moves, kDefaultMoveCap);
      EXPECT_GT(r->moves, 0);
      // Without stop_on_coverage the loop ends on the utility test.
      EXPECT_EQ(r->moves, r->utility_done->moves);
      EXPECT_EQ(r->distance, r->utility_done->distance);
      EXPECT_LE(r->coverage_done->moves, r->moves);
      EXPECT_LE(r->final_remaining, kCoverageDoneRemaining);
      EXPECT_TRUE(r->final_belief == std::nullopt);
      EXPECT_TRUE(r->final_nodes.empty());
      CheckInvariants(*r, world, options);
    }
  }
}

TEST(EpisodeTest, SameSeedGivesSameTrajectoryForRandomisedPlanners) {
  const World& world = GeneratedWorld(2);
  for (const std::string name : {"tare_local", "optimal"}) {
    SCOPED_TRACE(name);
    absl::StatusOr<EpisodeResult> a = RunPlanner(name, world, {}, 7);
    absl::StatusOr<EpisodeResult> b = RunPlanner(name, world, {}, 7);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_EQ(a->moves, b->moves);
    EXPECT_EQ(a->distance, b->distance);
    EXPECT_TRUE(a->trajectory == b->trajectory);
    ASSERT_EQ(a->steps.size(), b->steps.size());
    for (size_t i = 0; i < a->steps.size(); ++i) {
      EXPECT_EQ(a->steps[i].reason, b->steps[i].reason) << "step " << i;
    }
  }
}

TEST(EpisodeTest, DeterministicPlannersRepeatExactly) {
  const World& world = GeneratedWorld(1);
  for (const std::string name : {"nearest", "greedy"}) {
    SCOPED_TRACE(name);
    absl::StatusOr<EpisodeResult> a = RunPlanner(name, world, {}, 1);
    absl::StatusOr<EpisodeResult> b = RunPlanner(name, world, {}, 99);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_TRUE(a->trajectory == b->trajectory) << "seed must not matter for " << name;
    EXPECT_EQ(a->distance, b->distance);
  }
}

TEST(EpisodeTest, MoveCapStopsTheEpisode) {
  const World& world = GeneratedWorld(1);
  EpisodeOptions options;
  options.max_moves = 5;
  for (const std::string& name : PlannerNames()) {
    SCOPED_TRACE(name);
    absl::StatusOr<EpisodeResult> r = RunPlanner(name, world, options);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->hit_move_cap);
    EXPECT_EQ(r->moves, 5);
    EXPECT_EQ(r->steps.size(), 6u);
    EXPECT_FALSE(r->coverage_done.has_value());
    EXPECT_FALSE(r->coverage_success(5));
    EXPECT_FALSE(r->coverage_success(kDefaultMoveCap));
    EXPECT_FALSE(r->utility_done.has_value());
    EXPECT_GT(r->final_remaining, kCoverageDoneRemaining);
    EXPECT_EQ(r->at_dare_cap.moves, 5);
    CheckInvariants(*r, world, options);
  }
}

TEST(EpisodeTest, ZeroMoveCapRecordsOnlyTheStart) {
  const World& world = GeneratedWorld(1);
  EpisodeOptions options;
  options.max_moves = 0;
  absl::StatusOr<EpisodeResult> r = RunPlanner("nearest", world, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->hit_move_cap);
  EXPECT_EQ(r->moves, 0);
  EXPECT_EQ(r->distance, 0.0);
  ASSERT_EQ(r->steps.size(), 1u);
  EXPECT_EQ(r->at_dare_cap.moves, 0);
  CheckInvariants(*r, world, options);
}

TEST(EpisodeTest, StopOnCoverageStopsAtTheCoverageMark) {
  const World& world = GeneratedWorld(1);
  EpisodeOptions full;
  EpisodeOptions stop;
  stop.stop_on_coverage = true;
  for (const std::string name : {"nearest", "greedy"}) {
    SCOPED_TRACE(name);
    absl::StatusOr<EpisodeResult> a = RunPlanner(name, world, full);
    absl::StatusOr<EpisodeResult> b = RunPlanner(name, world, stop);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    ASSERT_TRUE(b->coverage_done.has_value());
    EXPECT_FALSE(b->hit_move_cap);
    EXPECT_EQ(b->moves, b->coverage_done->moves);
    EXPECT_EQ(b->distance, b->coverage_done->distance);
    EXPECT_LE(b->final_remaining, kCoverageDoneRemaining);
    // The same deterministic run, cut at the coverage mark.
    ASSERT_TRUE(a->coverage_done.has_value());
    EXPECT_EQ(a->coverage_done->moves, b->coverage_done->moves);
    EXPECT_EQ(a->coverage_done->distance, b->coverage_done->distance);
    EXPECT_GE(a->moves, b->moves);
    ASSERT_LE(b->trajectory.size(), a->trajectory.size());
    EXPECT_TRUE(std::equal(b->trajectory.begin(), b->trajectory.end(), a->trajectory.begin()));
    CheckInvariants(*b, world, stop);
  }
}

TEST(EpisodeTest, DareCapMarkPastMove128) {
  // Nearest needs more than 128 moves on this dungeon; the 128-move mark must then hold the
  // state after exactly 128 moves.
  const World& world = GeneratedWorld(1);
  absl::StatusOr<EpisodeResult> r = RunPlanner("nearest", world, {});
  ASSERT_TRUE(r.ok()) << r.status();
  if (r->moves <= kDareMoveCap) GTEST_SKIP() << "episode ended within 128 moves";
  EXPECT_EQ(r->at_dare_cap.moves, kDareMoveCap);
  EXPECT_EQ(r->at_dare_cap.distance, r->steps[kDareMoveCap].state.travel_distance);
  EXPECT_LT(r->at_dare_cap.distance, r->distance);
  EXPECT_EQ(r->coverage_success(kDareMoveCap), r->coverage_done->moves <= kDareMoveCap);
}

TEST(EpisodeTest, KeepFinalSnapshotKeepsBeliefAndNodes) {
  const World& world = GeneratedWorld(1);
  EpisodeOptions options;
  options.keep_final_snapshot = true;
  options.max_moves = 20;
  absl::StatusOr<EpisodeResult> r = RunPlanner("greedy", world, options);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->final_belief.has_value());
  EXPECT_EQ(r->final_belief->width(), world.ground_truth.width());
  EXPECT_EQ(r->final_belief->height(), world.ground_truth.height());
  EXPECT_EQ(r->final_belief->Count(kFree), r->steps.back().state.belief_free);
  EXPECT_EQ(static_cast<int>(r->final_nodes.size()), r->steps.back().state.totals.nodes);
}

}  // namespace
}  // namespace helm
