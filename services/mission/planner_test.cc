#include "services/graph/planner/planner.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/node_store.h"
#include "services/graph/shortest_path.h"
#include "services/mission/environment.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

std::unique_ptr<PlannerInterface> MustCreate(const std::string& name, uint64_t seed = 1) {
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner(name, {.seed = seed});
  EXPECT_TRUE(p.ok()) << p.status();
  return p.ok() ? *std::move(p) : nullptr;
}

PlannerContext ContextOf(const ExplorationEnv& env) {
  return PlannerContext{&env.world().ground_truth, env.belief().grid(), env.graph(), env.robot(),
                        env.step()};
}

// A closed rectangular room of `w` × `h` cells (one-cell walls, the grid border), start in the
// middle; the frame follows §3 (the start cell is world (0, 0)).
World RoomWorld(int w, int h) {
  World world;
  world.name = "room";
  world.start_cell = {w / 2, h / 2};
  world.ground_truth = Grid(w, h, kOccupied, -R1(world.start_cell.c * kCellSize),
                            -R1(world.start_cell.r * kCellSize));
  for (int r = 1; r < h - 1; ++r) {
    for (int c = 1; c < w - 1; ++c) world.ground_truth.set(c, r, kFree);
  }
  world.free_cells = world.ground_truth.Count(kFree);
  return world;
}

TEST(PlannerTest, NamesAreTheBaselinesAndCompiled) {
  EXPECT_EQ(PlannerNames(),
            (std::vector<std::string>{"nearest", "greedy", "tare_local", "optimal", "compiled"}));
}

TEST(PlannerTest, CreatesEveryNamedPlanner) {
  for (const std::string& name : PlannerNames()) {
    absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner(name, {});
    ASSERT_TRUE(p.ok()) << name << ": " << p.status();
    ASSERT_NE(*p, nullptr);
    EXPECT_EQ((*p)->name(), name);
  }
}

TEST(PlannerTest, UnknownNameListsKnownPlanners) {
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner("dijkstra_deluxe", {});
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  const std::string msg(p.status().message());
  EXPECT_NE(msg.find("dijkstra_deluxe"), std::string::npos) << msg;
  for (const std::string& name : PlannerNames()) {
    EXPECT_NE(msg.find(name), std::string::npos) << "message does not list " << name << ": " << msg;
  }
  EXPECT_FALSE(CreatePlanner("", {}).ok());
  EXPECT_FALSE(CreatePlanner("Nearest", {}).ok()) << "names are case-sensitive";
}

// Whether `target` is the first node of some shortest path from the robot to one of `goals`, all
// of which lie at graph distance `d` from the robot.
bool IsFirstStepTowards(const NodeStore& store, int robot, const Point2& target,
                        const std::vector<int>& goals, int64_t d) {
  const int t = store.Find(target);
  if (t < 0) return false;
  int64_t edge = -1;
  for (const Edge& e : store.adjacency()[robot]) {
    if (e.to == t) edge = e.cost_cm;
  }
  if (edge < 0) return false;  // not a neighbour of the robot
  const ShortestPathTree from_t = Dijkstra(store.adjacency(), t);
  for (int g : goals) {
    if (from_t.Reachable(g) && edge + from_t.dist_cm[g] == d) return true;
  }
  return false;
}

// Walks `steps` decisions of the planner on a generated dungeon and checks each one against an
// independent choice of the goal: `score(u, d)` is maximised over nodes with u > 0, 0 < d < ∞.
template <typename Score>
void CheckOneTargetPlanner(const std::string& name, uint64_t world_seed, int steps, Score score) {
  absl::StatusOr<World> world = GenerateWorld(world_seed);
  ASSERT_TRUE(world.ok()) << world.status();
  ExplorationEnv env(*world);
  std::unique_ptr<PlannerInterface> planner = MustCreate(name);
  ASSERT_NE(planner, nullptr);
  ASSERT_TRUE(planner->Reset(ContextOf(env)).ok());
  int moved = 0;
  for (int step = 0; step < steps && !env.UtilityDone(); ++step) {
    SCOPED_TRACE(name + " step " + std::to_string(step));
    const NodeStore& store = env.graph().store();
    const int robot = env.graph().robot_node();
    ASSERT_GE(robot, 0);
    const ShortestPathTree tree = Dijkstra(store.adjacency(), robot);
    double best = 0;
    std::vector<int> goals;
    for (int i = 0; i < store.size(); ++i) {
      const int64_t d = tree.dist_cm[i];
      if (store.node(i).utility <= 0 || d <= 0 || d == kUnreachable) continue;
      const double s = score(store.node(i).utility, d);
      if (goals.empty() || s > best) {
        best = s;
        goals = {i};
      } else if (s == best) {
        goals.push_back(i);
      }
    }
    absl::StatusOr<Decision> decision = planner->Decide(ContextOf(env));
    ASSERT_TRUE(decision.ok()) << decision.status();
    EXPECT_FALSE(decision->reason.empty());
    if (goals.empty()) {
      EXPECT_EQ(decision->target, env.robot()) << "no reachable utility: must stay";
    } else {
      // All goals with the best score; the target must lead along a shortest path to one of them.
      std::vector<int> same_d;
      int64_t d = tree.dist_cm[goals.front()];
      for (int g : goals) d = std::min(d, tree.dist_cm[g]);
      for (int g : goals) {
        if (tree.dist_cm[g] == d) same_d.push_back(g);
      }
      bool ok = IsFirstStepTowards(store, robot, decision->target, same_d, d);
      if (!ok) {
        // Equal scores at different distances (greedy): any of them is a valid choice.
        for (int g : goals) {
          ok = ok || IsFirstStepTowards(store, robot, decision->target, {g}, tree.dist_cm[g]);
        }
      }
      EXPECT_TRUE(ok) << "target (" << decision->target.x << ", " << decision->target.y
                      << ") is not the first step towards a best node; reason: "
                      << decision->reason;
      ++moved;
    }
    ASSERT_TRUE(env.MoveTo(decision->target).ok());
  }
  EXPECT_GT(moved, 0);
}

TEST(PlannerTest, NearestMovesTowardsTheClosestUtilityNode) {
  // Score = −distance: the closest node with utility.
  for (uint64_t seed : {3u, 4u}) {
    CheckOneTargetPlanner("nearest", seed, 60,
                          [](int, int64_t d) { return -static_cast<double>(d); });
  }
}

TEST(PlannerTest, GreedyMovesTowardsTheBestUtilityPerMetre) {
  CheckOneTargetPlanner("greedy", 3, 60,
                        [](int u, int64_t d) { return u / (static_cast<double>(d) / 100.0); });
}

TEST(PlannerTest, NearestStaysWhenNoNodeHasUtility) {
  // Explore a dungeon to the utility test, then ask once more.
  absl::StatusOr<World> world = GenerateWorld(5);
  ASSERT_TRUE(world.ok()) << world.status();
  ExplorationEnv env(*world);
  std::unique_ptr<PlannerInterface> nearest = MustCreate("nearest");
  ASSERT_NE(nearest, nullptr);
  ASSERT_TRUE(nearest->Reset(ContextOf(env)).ok());
  for (int i = 0; i < 512 && !env.UtilityDone(); ++i) {
    absl::StatusOr<Decision> d = nearest->Decide(ContextOf(env));
    ASSERT_TRUE(d.ok()) << d.status();
    ASSERT_TRUE(env.MoveTo(d->target).ok());
  }
  ASSERT_TRUE(env.UtilityDone());
  for (const std::string name : {"nearest", "greedy", "tare_local"}) {
    std::unique_ptr<PlannerInterface> p = name == "nearest" ? std::move(nearest) : MustCreate(name);
    ASSERT_NE(p, nullptr);
    if (name != "nearest") {
      ASSERT_TRUE(p->Reset(ContextOf(env)).ok());
    }
    absl::StatusOr<Decision> d = p->Decide(ContextOf(env));
    ASSERT_TRUE(d.ok()) << name << ": " << d.status();
    EXPECT_EQ(d->target, env.robot()) << name << " moved without any utility: " << d->reason;
    EXPECT_FALSE(d->reason.empty());
  }
}

TEST(PlannerTest, PlannersStayInAFullySeenRoom) {
  // A 30 × 30-cell closed room seen completely by the first scan: no frontier, no utility.
  const World world = RoomWorld(30, 30);
  const ExplorationEnv env(world);
  ASSERT_EQ(env.State().totals.utility_sum, 0) << "the room should leave nothing to explore";
  for (const std::string name : {"nearest", "greedy", "tare_local"}) {
    std::unique_ptr<PlannerInterface> p = MustCreate(name);
    ASSERT_NE(p, nullptr);
    ASSERT_TRUE(p->Reset(ContextOf(env)).ok());
    absl::StatusOr<Decision> d = p->Decide(ContextOf(env));
    ASSERT_TRUE(d.ok()) << name << ": " << d.status();
    EXPECT_EQ(d->target, env.robot()) << name;
  }
}

TEST(PlannerTest, DecisionsAreNeighboursOrStay) {
  // Every planner's target is the robot's node or one of its graph neighbours.
  absl::StatusOr<World> world = GenerateWorld(6);
  ASSERT_TRUE(world.ok()) << world.status();
  for (const std::string& name : PlannerNames()) {
    SCOPED_TRACE(name);
    ExplorationEnv env(*world);
    std::unique_ptr<PlannerInterface> p = MustCreate(name, 3);
    ASSERT_NE(p, nullptr);
    ASSERT_TRUE(p->Reset(ContextOf(env)).ok());
    for (int step = 0; step < 25 && !env.UtilityDone(); ++step) {
      absl::StatusOr<Decision> d = p->Decide(ContextOf(env));
      ASSERT_TRUE(d.ok()) << d.status();
      const NodeStore& store = env.graph().store();
      const int robot = env.graph().robot_node();
      bool ok = d->target == env.robot();
      for (const Edge& e : store.adjacency()[robot]) {
        ok = ok || store.node(e.to).position == d->target;
      }
      if (name == "optimal") {
        // Optimal moves along edges of its ground-truth graph (§10.3): still one lattice block.
        const double len = Distance(env.robot(), d->target);
        ok = ok || (len <= 11.32 && store.Find(d->target) >= 0);
      }
      EXPECT_TRUE(ok) << "step " << step << " target (" << d->target.x << ", " << d->target.y
                      << ")";
      ASSERT_TRUE(env.MoveTo(d->target).ok()) << "step " << step;
    }
  }
}

}  // namespace
}  // namespace helm
