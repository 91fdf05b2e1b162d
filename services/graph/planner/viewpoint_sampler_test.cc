#include "services/graph/planner/viewpoint_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/shortest_path.h"

namespace helm {
namespace {

// A sampler input over nodes with the given positions; node 0 is the robot. Distances are
// Euclidean centimetres (rounded), except for nodes in `unreachable`.
struct Scenario {
  std::vector<Point2> positions;
  std::vector<int> candidates;
  std::vector<std::vector<int64_t>> frontiers;
  std::set<int> unreachable;

  SamplerInput Input() const {
    SamplerInput in;
    in.robot = 0;
    in.candidates = candidates;
    in.frontiers = frontiers;
    for (auto& f : in.frontiers) std::sort(f.begin(), f.end());
    for (const auto& f : in.frontiers) {
      in.weights.push_back(f.size() <= 1 ? 0 : static_cast<int>(f.size()));
    }
    in.positions = positions;
    const std::vector<Point2> pos = positions;
    const std::set<int> blocked = unreachable;
    in.distance_cm = [pos, blocked](int a, int b) -> int64_t {
      if (a == b) return 0;
      if (blocked.count(a) || blocked.count(b)) return kUnreachable;
      return static_cast<int64_t>(std::nearbyint(Distance(pos[a], pos[b]) * 100.0));
    };
    return in;
  }

  int Add(Point2 p, std::vector<int64_t> f) {
    positions.push_back(p);
    const int idx = static_cast<int>(positions.size()) - 1;
    candidates.push_back(idx);
    frontiers.push_back(std::move(f));
    return idx;
  }
};

Scenario Base() {
  Scenario s;
  s.positions.push_back({0.0, 0.0});  // robot, node 0
  return s;
}

// Open-path cost in integer metres (§10.4: trunc of the centimetre distance / 100).
int64_t RouteCost(const SamplerInput& in, const std::vector<int>& stops) {
  int64_t cost = 0;
  for (size_t i = 1; i < stops.size(); ++i) cost += in.distance_cm(stops[i - 1], stops[i]) / 100;
  return cost;
}

bool Contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

TEST(ViewpointSamplerTest, SplitMix64KnownSequence) {
  // Reference values of splitmix64 (Vigna) for seed 0.
  SplitMix64 rng(0);
  EXPECT_EQ(rng.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(rng.Next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(rng.Next(), 0x06c45d188009454fULL);
}

TEST(ViewpointSamplerTest, SplitMix64IsDeterministicPerSeed) {
  SplitMix64 a(12345);
  SplitMix64 b(12345);
  SplitMix64 c(12346);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next()) << "draw " << i;
    if (x != c.Next()) ++differ;
  }
  EXPECT_GT(differ, 990);
}

TEST(ViewpointSamplerTest, UniformIsInUnitIntervalAndUsesTop53Bits) {
  SplitMix64 rng(7);
  SplitMix64 twin(7);
  double sum = 0.0;
  int low = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    EXPECT_EQ(u, static_cast<double>(twin.Next() >> 11) / 9007199254740992.0);
    sum += u;
    if (u < 0.5) ++low;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.01);
  EXPECT_NEAR(static_cast<double>(low) / n, 0.5, 0.01);
}

// A dozen candidates with overlapping frontier sets (keys 0…29), all within a few lattice steps.
Scenario Overlapping() {
  Scenario s = Base();
  std::mt19937 gen(2024);
  for (int k = 0; k < 12; ++k) {
    const Point2 p{4.0 * (k % 4) - 4.0, 4.0 * (k / 4) + 4.0};
    std::set<int64_t> keys;
    const int size = 2 + static_cast<int>(gen() % 7);
    while (static_cast<int>(keys.size()) < size) keys.insert(static_cast<int64_t>(gen() % 30));
    s.Add(p, std::vector<int64_t>(keys.begin(), keys.end()));
  }
  return s;
}

TEST(ViewpointSamplerTest, RoundCoversEveryCandidateUpToOnePoint) {
  // §10.2: a round ends when every remaining candidate's F' (its set minus what the drawn ones
  // cover) has at most one point. So for every candidate not drawn, all but at most one of its
  // frontier points are covered by the stops.
  const Scenario s = Overlapping();
  const SamplerInput in = s.Input();
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    ASSERT_TRUE(route.feasible) << "seed " << seed;
    ASSERT_FALSE(route.stops.empty());
    EXPECT_EQ(route.stops.front(), in.robot) << "seed " << seed;
    std::set<int64_t> covered;
    std::set<int> seen;
    for (size_t i = 1; i < route.stops.size(); ++i) {
      const int node = route.stops[i];
      EXPECT_TRUE(seen.insert(node).second) << "seed " << seed << ": node " << node << " twice";
      const auto it = std::find(in.candidates.begin(), in.candidates.end(), node);
      ASSERT_NE(it, in.candidates.end()) << "seed " << seed << ": stop " << node;
      const auto& f = in.frontiers[it - in.candidates.begin()];
      covered.insert(f.begin(), f.end());
    }
    for (size_t k = 0; k < in.candidates.size(); ++k) {
      if (seen.count(in.candidates[k])) continue;
      int left = 0;
      for (int64_t key : in.frontiers[k]) left += covered.count(key) ? 0 : 1;
      EXPECT_LE(left, 1) << "seed " << seed << ": candidate " << in.candidates[k]
                         << " was neither drawn nor covered";
    }
  }
}

TEST(ViewpointSamplerTest, DisjointCandidatesAreAllStops) {
  // No overlap: nothing is ever subtracted, so every candidate is drawn.
  Scenario s = Base();
  const int a = s.Add({4, 0}, {1, 2});
  const int b = s.Add({0, 4}, {3, 4, 5});
  const int c = s.Add({-4, 4}, {6, 7});
  const SamplerInput in = s.Input();
  SplitMix64 rng(5);
  const SampledRoute route = SampleRound(in, &rng);
  ASSERT_TRUE(route.feasible);
  ASSERT_EQ(route.stops.size(), 4u);
  EXPECT_EQ(route.stops[0], 0);
  EXPECT_TRUE(Contains(route.stops, a));
  EXPECT_TRUE(Contains(route.stops, b));
  EXPECT_TRUE(Contains(route.stops, c));
}

TEST(ViewpointSamplerTest, SubsetCandidateIsDroppedOnceItsSupersetIsDrawn) {
  // b's set lies inside a's: if a is drawn first b is emptied (never a stop); if b is drawn
  // first, a keeps {3, 4, …, 9} and is drawn too. P(a first) = 8 / 10.
  Scenario s = Base();
  const int a = s.Add({4, 0}, {1, 2, 3, 4, 5, 6, 7, 8});
  const int b = s.Add({0, 4}, {1, 2});
  const SamplerInput in = s.Input();
  int only_a = 0;
  const int n = 2000;
  for (uint64_t seed = 1; seed <= n; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    ASSERT_TRUE(route.feasible);
    ASSERT_TRUE(Contains(route.stops, a)) << "seed " << seed;
    if (route.stops.size() == 2) {
      ++only_a;
    } else {
      ASSERT_EQ(route.stops.size(), 3u);
      EXPECT_TRUE(Contains(route.stops, b));
    }
  }
  // Drawn with probability proportional to u': 0.8 expected (±4.5 σ).
  EXPECT_NEAR(static_cast<double>(only_a) / n, 0.8, 0.04);
}

TEST(ViewpointSamplerTest, ZeroWeightCandidatesAreNeverDrawn) {
  Scenario s = Base();
  s.Add({4, 0}, {1, 2, 3});
  const int single = s.Add({0, 4}, {9});  // |F| = 1 → u' = 0
  SamplerInput in = s.Input();
  ASSERT_EQ(in.weights[1], 0);
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    EXPECT_FALSE(Contains(route.stops, single)) << "seed " << seed;
  }
  // Explicit zero weight on a large set: still never drawn.
  in.weights[0] = 0;
  SplitMix64 rng(1);
  const SampledRoute route = SampleRound(in, &rng);
  ASSERT_TRUE(route.feasible);
  EXPECT_EQ(route.stops, std::vector<int>{0});
  EXPECT_EQ(route.cost, 0);
}

TEST(ViewpointSamplerTest, SameSeedGivesSameRoute) {
  const Scenario s = Overlapping();
  const SamplerInput in = s.Input();
  std::set<std::vector<int>> distinct;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SplitMix64 r1(seed);
    SplitMix64 r2(seed);
    const SampledRoute a = SampleRound(in, &r1);
    const SampledRoute b = SampleRound(in, &r2);
    EXPECT_EQ(a.stops, b.stops) << "seed " << seed;
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(r1.Next(), r2.Next()) << "both rounds must draw the same numbers";
    distinct.insert(a.stops);
  }
  // Different seeds do explore different covers on this input.
  EXPECT_GT(distinct.size(), 1u);
}

TEST(ViewpointSamplerTest, UnreachableCandidatesAreNeverStops) {
  Scenario s = Overlapping();
  const int far1 = s.Add({40, 0}, {100, 101, 102, 103, 104, 105, 106, 107, 108, 109});
  const int far2 = s.Add({0, 40}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  s.unreachable = {far1, far2};
  const SamplerInput in = s.Input();
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    ASSERT_TRUE(route.feasible) << "seed " << seed;
    EXPECT_FALSE(Contains(route.stops, far1)) << "seed " << seed;
    EXPECT_FALSE(Contains(route.stops, far2)) << "seed " << seed;
    EXPECT_LT(route.cost, 1000);
  }
}

TEST(ViewpointSamplerTest, OnlyUnreachableCandidatesGiveARobotOnlyRoute) {
  Scenario s = Base();
  const int a = s.Add({8, 0}, {1, 2, 3});
  const int b = s.Add({0, 8}, {4, 5});
  s.unreachable = {a, b};
  const SamplerInput in = s.Input();
  SplitMix64 rng(3);
  const SampledRoute route = SampleRound(in, &rng);
  EXPECT_TRUE(route.feasible);
  EXPECT_EQ(route.stops, std::vector<int>{0});
  EXPECT_EQ(route.cost, 0);
  EXPECT_TRUE(RouteViewpoints(route, 0).empty());
}

TEST(ViewpointSamplerTest, CostIsTheOptimalOpenPathInIntegerMetres) {
  // Disjoint sets so that every candidate is a stop; diagonal offsets give fractional metres
  // (5.66 m → 5, 11.31 m → 11) so that truncation matters.
  Scenario s = Base();
  s.Add({4, 4}, {1, 2});
  s.Add({-8, 8}, {3, 4});
  s.Add({12, -4}, {5, 6});
  s.Add({-4, -12}, {7, 8});
  s.Add({20, 8}, {9, 10});
  const SamplerInput in = s.Input();
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    ASSERT_TRUE(route.feasible);
    ASSERT_EQ(route.stops.size(), 6u);
    EXPECT_EQ(route.stops.front(), 0);
    EXPECT_EQ(route.cost, RouteCost(in, route.stops));
    // Exact for so few stops: no order of the same stops is cheaper.
    std::vector<int> order(route.stops.begin() + 1, route.stops.end());
    std::sort(order.begin(), order.end());
    int64_t best = std::numeric_limits<int64_t>::max();
    do {
      std::vector<int> full{0};
      full.insert(full.end(), order.begin(), order.end());
      best = std::min(best, RouteCost(in, full));
    } while (std::next_permutation(order.begin(), order.end()));
    EXPECT_EQ(route.cost, best) << "seed " << seed;
    const std::vector<int> vp = RouteViewpoints(route, 0);
    EXPECT_EQ(vp, std::vector<int>(route.stops.begin() + 1, route.stops.end()));
  }
}

// A hand-set distance table (centimetres, symmetric; missing pairs 0) for cap tests.
SamplerInput TableInput(const std::map<std::pair<int, int>, int64_t>& cm, int nodes) {
  SamplerInput in;
  in.robot = 0;
  for (int i = 1; i < nodes; ++i) {
    in.candidates.push_back(i);
    in.frontiers.push_back({2 * i, 2 * i + 1});
    in.weights.push_back(2);
  }
  in.positions.assign(nodes, Point2{0, 0});
  in.distance_cm = [cm](int a, int b) -> int64_t {
    if (a == b) return 0;
    auto it = cm.find({std::min(a, b), std::max(a, b)});
    return it == cm.end() ? 0 : it->second;
  };
  return in;
}

TEST(ViewpointSamplerTest, RouteLongerThan1000MetresIsInfeasible) {
  // Two stops 600 m either side of the robot: the best open path is 600 + 1200 = 1800 m.
  const SamplerInput in = TableInput({{{0, 1}, 60000}, {{0, 2}, 60000}, {{1, 2}, 120000}}, 3);
  SplitMix64 rng(1);
  const SampledRoute route = SampleRound(in, &rng);
  EXPECT_FALSE(route.feasible);
  EXPECT_EQ(route.cost, kInfeasibleTourCost);
  EXPECT_TRUE(route.stops.empty());
  EXPECT_TRUE(RouteViewpoints(route, 0).empty());
}

TEST(ViewpointSamplerTest, CapIsInclusiveInTruncatedMetres) {
  {
    // 1000.99 m truncates to 1000: still within the cap.
    const SamplerInput in = TableInput({{{0, 1}, 100099}}, 2);
    SplitMix64 rng(1);
    const SampledRoute route = SampleRound(in, &rng);
    EXPECT_TRUE(route.feasible);
    EXPECT_EQ(route.cost, 1000);
    EXPECT_EQ(route.stops, (std::vector<int>{0, 1}));
  }
  {
    const SamplerInput in = TableInput({{{0, 1}, 100100}}, 2);
    SplitMix64 rng(1);
    const SampledRoute route = SampleRound(in, &rng);
    EXPECT_FALSE(route.feasible);
    EXPECT_EQ(route.cost, kInfeasibleTourCost);
  }
}

TEST(ViewpointSamplerTest, WarmStartReplaysPreviousViewpoints) {
  Scenario s = Base();
  const int a = s.Add({4, 0}, {1, 2, 3, 4, 5, 6});
  const int inside = s.Add({8, 0}, {1, 2, 3});  // ⊂ a, 4 m from a: emptied by the replay
  const int dup_far = s.Add({60, 0}, {1, 2, 3, 4, 5, 6});  // = a but 56 m away: not subtracted
  const int other = s.Add({0, 8}, {10, 11});
  const SamplerInput in = s.Input();
  const std::vector<int> previous = {a, inside, 999};  // 999 is not a candidate: ignored
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng, {&previous, false, true});
    ASSERT_TRUE(route.feasible) << "seed " << seed;
    EXPECT_TRUE(Contains(route.stops, a)) << "seed " << seed;
    EXPECT_FALSE(Contains(route.stops, inside)) << "seed " << seed;
    EXPECT_FALSE(Contains(route.stops, 999));
    // Subtraction is restricted to 40 m after a warm start, so the far duplicate survives.
    EXPECT_TRUE(Contains(route.stops, dup_far)) << "seed " << seed;
    EXPECT_TRUE(Contains(route.stops, other)) << "seed " << seed;
  }
  // Without the warm start the far duplicate and a exclude each other.
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    SplitMix64 rng(seed);
    const SampledRoute route = SampleRound(in, &rng);
    ASSERT_TRUE(route.feasible);
    EXPECT_NE(Contains(route.stops, a), Contains(route.stops, dup_far)) << "seed " << seed;
  }
}

TEST(ViewpointSamplerTest, WarmStartReplayRadiusInclusiveness) {
  // b has a's set and lies exactly 40 m from a.
  Scenario s = Base();
  const int a = s.Add({4, 0}, {1, 2, 3, 4});
  const int b = s.Add({44, 0}, {1, 2, 3, 4});
  const SamplerInput in = s.Input();
  const std::vector<int> previous = {a};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    {
      SplitMix64 rng(seed);  // replay radius < 40: b is not subtracted and gets drawn
      const SampledRoute route = SampleRound(in, &rng, {&previous, false, true});
      EXPECT_TRUE(Contains(route.stops, b)) << "seed " << seed;
    }
    {
      SplitMix64 rng(seed);  // replay radius ≤ 40: b is emptied
      const SampledRoute route = SampleRound(in, &rng, {&previous, true, true});
      EXPECT_FALSE(Contains(route.stops, b)) << "seed " << seed;
      EXPECT_EQ(route.stops, (std::vector<int>{0, a}));
    }
  }
}

TEST(ViewpointSamplerTest, RouteViewpointsDropTheRobot) {
  SampledRoute r;
  r.feasible = true;
  r.stops = {4, 7, 2, 9};
  EXPECT_EQ(RouteViewpoints(r, 4), (std::vector<int>{7, 2, 9}));
  r.stops = {4};
  EXPECT_TRUE(RouteViewpoints(r, 4).empty());
}

}  // namespace
}  // namespace helm
