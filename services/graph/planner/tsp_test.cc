#include "services/graph/planner/tsp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace helm::planner {
namespace {

// Random n x n matrix with entries in [lo, hi]; diagonal 0. Column 0 gets junk (including
// negative and huge values) because the solver must ignore it.
CostMatrix RandomMatrix(std::mt19937& rng, int n, int64_t lo, int64_t hi, bool symmetric) {
  std::uniform_int_distribution<int64_t> dist(lo, hi);
  std::uniform_int_distribution<int64_t> junk(-1000000, 1000000);
  CostMatrix m(n, std::vector<int64_t>(n, 0));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      if (symmetric && j < i) {
        m[i][j] = m[j][i];
      } else {
        m[i][j] = dist(rng);
      }
    }
  }
  for (int i = 0; i < n; ++i) m[i][0] = junk(rng);
  return m;
}

// Lexicographically smallest optimal order by enumerating all permutations of 1..n-1.
TspResult BruteForce(const CostMatrix& m) {
  const int n = static_cast<int>(m.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  TspResult best;
  best.feasible = true;
  best.cost = std::numeric_limits<int64_t>::max();
  do {
    const int64_t c = OpenPathCost(m, order);
    if (c < best.cost) {
      best.cost = c;
      best.order = order;
    }
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

bool IsRootedPermutation(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n || order.empty() || order[0] != 0) return false;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) {
    if (sorted[i] != i) return false;
  }
  return true;
}

// Every order reachable by one 2-opt or Or-opt move (built explicitly, no delta formulas).
std::vector<std::vector<int>> Neighbours(const std::vector<int>& p) {
  const int n = static_cast<int>(p.size());
  std::vector<std::vector<int>> out;
  for (int i = 1; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      std::vector<int> q = p;
      std::reverse(q.begin() + i, q.begin() + j + 1);
      out.push_back(q);
    }
  }
  for (int len = 1; len <= 3; ++len) {
    for (int i = 1; i + len <= n; ++i) {
      std::vector<int> seg(p.begin() + i, p.begin() + i + len);
      std::vector<int> rest(p.begin(), p.begin() + i);
      rest.insert(rest.end(), p.begin() + i + len, p.end());
      for (int rev = 0; rev <= 1; ++rev) {
        std::vector<int> s = seg;
        if (rev) std::reverse(s.begin(), s.end());
        for (size_t pos = 1; pos <= rest.size(); ++pos) {  // insert before rest[pos]
          std::vector<int> q(rest.begin(), rest.begin() + pos);
          q.insert(q.end(), s.begin(), s.end());
          q.insert(q.end(), rest.begin() + pos, rest.end());
          out.push_back(q);
        }
      }
    }
  }
  return out;
}

TEST(TspTest, OpenPathCostIgnoresColumnZeroAndRejectsBadInput) {
  const CostMatrix m = {{0, 3, 4}, {99, 0, 5}, {-7, 6, 0}};
  EXPECT_EQ(OpenPathCost(m, {0, 1, 2}), 8);
  EXPECT_EQ(OpenPathCost(m, {0, 2, 1}), 10);
  EXPECT_EQ(OpenPathCost(m, {0, 1, 2, 0}), 8);  // return to 0 is free
  EXPECT_EQ(OpenPathCost(m, {0}), 0);
  constexpr int64_t kBad = std::numeric_limits<int64_t>::max();
  EXPECT_EQ(OpenPathCost(m, {}), kBad);
  EXPECT_EQ(OpenPathCost(m, {0, 3}), kBad);
  EXPECT_EQ(OpenPathCost(m, {0, -1}), kBad);
  EXPECT_EQ(OpenPathCost({}, {0}), kBad);
  EXPECT_EQ(OpenPathCost({{0, 1}, {0}}, {0, 1}), kBad);
}

TEST(TspTest, SingleStopIsTrivial) {
  const CostMatrix m = {{42}};
  for (const TspResult& r : {HeldKarpOpenPath(m), NearestNeighbourOpenPath(m), SolveOpenPathTsp(m),
                             SolveOpenPathTsp(m, 0)}) {
    EXPECT_TRUE(r.feasible);
    EXPECT_EQ(r.cost, 0);
    EXPECT_EQ(r.order, std::vector<int>{0});
  }
  std::vector<int> order = {0};
  ImproveOpenPath(m, &order);
  EXPECT_EQ(order, std::vector<int>{0});
}

TEST(TspTest, HeldKarpMatchesBruteForce) {
  std::mt19937 rng(12345);
  for (int n = 1; n <= 9; ++n) {
    for (int symmetric = 0; symmetric <= 1; ++symmetric) {
      // Small ranges force many ties; the wide range gives mostly unique optima.
      for (int64_t hi : {int64_t{0}, int64_t{1}, int64_t{3}, int64_t{10}, int64_t{1000}}) {
        const int trials = n <= 7 ? 12 : 3;
        for (int t = 0; t < trials; ++t) {
          const CostMatrix m = RandomMatrix(rng, n, 0, hi, symmetric != 0);
          const TspResult want = BruteForce(m);
          const TspResult got = HeldKarpOpenPath(m);
          ASSERT_TRUE(got.feasible);
          ASSERT_EQ(got.cost, want.cost) << "n=" << n << " hi=" << hi;
          // Tie rule: lexicographically smallest optimal order.
          ASSERT_EQ(got.order, want.order) << "n=" << n << " hi=" << hi;
          ASSERT_EQ(OpenPathCost(m, got.order), got.cost);
        }
      }
    }
  }
}

TEST(TspTest, HeldKarpTieRuleAllEqualCosts) {
  for (int n = 2; n <= 13; ++n) {
    const CostMatrix m(n, std::vector<int64_t>(n, 7));
    const TspResult r = HeldKarpOpenPath(m);
    std::vector<int> expected(n);
    std::iota(expected.begin(), expected.end(), 0);
    EXPECT_EQ(r.order, expected);
    EXPECT_EQ(r.cost, 7 * (n - 1));
  }
}

TEST(TspTest, HeldKarpHandlesUpToSixteenAndRejectsMore) {
  std::mt19937 rng(7);
  const CostMatrix m16 = RandomMatrix(rng, kMaxHeldKarpStops, 1, 100, true);
  const TspResult r16 = HeldKarpOpenPath(m16);
  EXPECT_TRUE(r16.feasible);
  EXPECT_TRUE(IsRootedPermutation(r16.order, kMaxHeldKarpStops));
  EXPECT_EQ(OpenPathCost(m16, r16.order), r16.cost);
  // The exact optimum can be no worse than the heuristic.
  std::vector<int> heuristic = NearestNeighbourOpenPath(m16).order;
  ImproveOpenPath(m16, &heuristic);
  EXPECT_LE(r16.cost, OpenPathCost(m16, heuristic));

  const CostMatrix m17 = RandomMatrix(rng, kMaxHeldKarpStops + 1, 1, 100, true);
  const TspResult r17 = HeldKarpOpenPath(m17);
  EXPECT_FALSE(r17.feasible);
  EXPECT_TRUE(r17.order.empty());
}

TEST(TspTest, ColumnZeroIsIgnored) {
  std::mt19937 rng(99);
  for (int n : {5, 9, 13, 20, 35}) {
    CostMatrix a = RandomMatrix(rng, n, 1, 50, true);
    CostMatrix b = a;
    for (int i = 0; i < n; ++i) {
      a[i][0] = 0;
      b[i][0] = (i % 2 == 0) ? std::numeric_limits<int64_t>::max() : -12345;
    }
    const TspResult ra = SolveOpenPathTsp(a, 1000000);
    const TspResult rb = SolveOpenPathTsp(b, 1000000);
    EXPECT_TRUE(ra.feasible);
    EXPECT_EQ(ra.cost, rb.cost);
    EXPECT_EQ(ra.order, rb.order);
    EXPECT_EQ(NearestNeighbourOpenPath(a).order, NearestNeighbourOpenPath(b).order);
    if (n <= 13) {
      EXPECT_EQ(HeldKarpOpenPath(a).order, HeldKarpOpenPath(b).order);
    }
  }
}

TEST(TspTest, NearestNeighbourFollowsTieRule) {
  // From 0: stops 2 and 3 both cost 1 -> take 2 (lowest index). From 2: stops 1 and 4 both cost
  // 2 -> take 1. From 1: 3 and 4 both cost 5 -> take 3. Then 4. Column 0 is junk.
  const CostMatrix m = {
      {0, 4, 1, 1, 9}, {-5, 0, 3, 5, 5}, {1000, 2, 0, 3, 2}, {0, 5, 3, 0, 1}, {0, 5, 2, 1, 0},
  };
  const TspResult r = NearestNeighbourOpenPath(m);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.order, (std::vector<int>{0, 2, 1, 3, 4}));
  EXPECT_EQ(r.cost, 1 + 2 + 5 + 1);
  // All-equal costs: visits in index order.
  const CostMatrix flat(6, std::vector<int64_t>(6, 3));
  EXPECT_EQ(NearestNeighbourOpenPath(flat).order, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(TspTest, ImproveNeverWorseAndReachesLocalOptimum) {
  std::mt19937 rng(2024);
  for (int n = 14; n <= 40; ++n) {
    for (int symmetric = 0; symmetric <= 1; ++symmetric) {
      const CostMatrix m = RandomMatrix(rng, n, 1, n % 3 == 0 ? 5 : 200, symmetric != 0);
      const TspResult nn = NearestNeighbourOpenPath(m);
      ASSERT_TRUE(IsRootedPermutation(nn.order, n));
      ASSERT_EQ(OpenPathCost(m, nn.order), nn.cost);
      std::vector<int> order = nn.order;
      ImproveOpenPath(m, &order);
      ASSERT_TRUE(IsRootedPermutation(order, n));
      const int64_t cost = OpenPathCost(m, order);
      EXPECT_LE(cost, nn.cost) << "n=" << n;
      for (const std::vector<int>& q : Neighbours(order)) {
        ASSERT_GE(OpenPathCost(m, q), cost) << "improving move missed, n=" << n;
      }
      // Idempotent at a local optimum.
      std::vector<int> again = order;
      ImproveOpenPath(m, &again);
      EXPECT_EQ(again, order);
    }
  }
}

TEST(TspTest, ImproveFromRandomStartNeverWorsens) {
  std::mt19937 rng(31337);
  for (int t = 0; t < 40; ++t) {
    const int n = 3 + t % 20;
    const CostMatrix m = RandomMatrix(rng, n, 0, 100, t % 2 == 0);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin() + 1, order.end(), rng);
    const int64_t before = OpenPathCost(m, order);
    ImproveOpenPath(m, &order);
    ASSERT_TRUE(IsRootedPermutation(order, n));
    const int64_t after = OpenPathCost(m, order);
    EXPECT_LE(after, before);
    for (const std::vector<int>& q : Neighbours(order)) ASSERT_GE(OpenPathCost(m, q), after);
  }
}

TEST(TspTest, ImproveLeavesInvalidOrdersAlone) {
  const CostMatrix m(5, std::vector<int64_t>(5, 1));
  for (std::vector<int> bad : {std::vector<int>{1, 0, 2, 3, 4}, std::vector<int>{0, 1, 2},
                               std::vector<int>{0, 1, 1, 3, 4}, std::vector<int>{0, 1, 2, 3, 9}}) {
    const std::vector<int> copy = bad;
    ImproveOpenPath(m, &bad);
    EXPECT_EQ(bad, copy);
  }
  ImproveOpenPath(m, nullptr);  // no crash
  std::vector<int> order = {0, 1, 2};
  ImproveOpenPath({{0, 1}, {1}}, &order);  // malformed matrix
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

TEST(TspTest, SolveUsesExactAtOrBelowThreshold) {
  std::mt19937 rng(555);
  for (int n = 1; n <= 9; ++n) {
    for (int t = 0; t < 6; ++t) {
      const CostMatrix m = RandomMatrix(rng, n, 0, t % 2 == 0 ? 3 : 60, t % 3 != 0);
      const TspResult want = BruteForce(m);
      const TspResult got = SolveOpenPathTsp(m, 1000000);
      ASSERT_TRUE(got.feasible);
      EXPECT_EQ(got.cost, want.cost);
      EXPECT_EQ(got.order, want.order);
    }
  }
  // n == 13 with the default threshold is still exact.
  const CostMatrix m13 = RandomMatrix(rng, 13, 1, 90, true);
  const TspResult hk = HeldKarpOpenPath(m13);
  const TspResult solved = SolveOpenPathTsp(m13, 1000000);
  EXPECT_EQ(solved.cost, hk.cost);
  EXPECT_EQ(solved.order, hk.order);
}

TEST(TspTest, SolveUsesHeuristicAboveThreshold) {
  std::mt19937 rng(777);
  auto heuristic = [](const CostMatrix& m) {
    std::vector<int> order = NearestNeighbourOpenPath(m).order;
    ImproveOpenPath(m, &order);
    return order;
  };
  for (int n : {14, 20, 40}) {
    const CostMatrix m = RandomMatrix(rng, n, 1, 30, true);
    const TspResult r = SolveOpenPathTsp(m, 1000000);
    ASSERT_TRUE(r.feasible);
    EXPECT_EQ(r.order, heuristic(m));
    EXPECT_EQ(r.cost, OpenPathCost(m, r.order));
  }
  // Lowering the threshold switches a small instance to the heuristic, whose result is then
  // never better than brute force.
  bool any_differs = false;
  for (int t = 0; t < 60; ++t) {
    const CostMatrix m = RandomMatrix(rng, 9, 1, 100, false);
    const TspResult r = SolveOpenPathTsp(m, 1000000, /*exact_max_stops=*/8);
    ASSERT_TRUE(r.feasible);
    EXPECT_EQ(r.order, heuristic(m));
    const int64_t opt = BruteForce(m).cost;
    EXPECT_GE(r.cost, opt);
    any_differs = any_differs || r.cost != opt;
  }
  EXPECT_TRUE(any_differs) << "expected the heuristic to miss the optimum at least once";
}

TEST(TspTest, RouteCapBoundary) {
  // Chain 0 -> 1 -> 2 -> 3 is the unique optimum: every other arc is expensive.
  auto chain = [](int64_t last_arc) {
    CostMatrix m(4, std::vector<int64_t>(4, 5000));
    for (int i = 0; i < 4; ++i) m[i][i] = 0;
    m[0][1] = 400;
    m[1][2] = 300;
    m[2][3] = last_arc;
    return m;
  };
  const TspResult at_cap = SolveOpenPathTsp(chain(300));
  EXPECT_TRUE(at_cap.feasible);
  EXPECT_EQ(at_cap.cost, 1000);
  EXPECT_EQ(at_cap.order, (std::vector<int>{0, 1, 2, 3}));
  const TspResult over = SolveOpenPathTsp(chain(301));
  EXPECT_FALSE(over.feasible);
  EXPECT_EQ(over.cost, kInfeasibleTourCost);
  EXPECT_TRUE(over.order.empty());
  // Same boundary on the heuristic path (exact disabled) and with a custom cap.
  EXPECT_TRUE(SolveOpenPathTsp(chain(300), 1000, 1).feasible);
  EXPECT_FALSE(SolveOpenPathTsp(chain(301), 1000, 1).feasible);
  EXPECT_TRUE(SolveOpenPathTsp(chain(301), 1001).feasible);

  // A 20-stop line (heuristic path): 18 arcs of 52 plus one of 64 (65) sum to 1000 (1001).
  auto line = [](int64_t extra) {
    const int n = 20;
    CostMatrix m(n, std::vector<int64_t>(n, 100000));
    for (int i = 0; i < n; ++i) m[i][i] = 0;
    for (int i = 0; i + 1 < n; ++i) m[i][i + 1] = m[i + 1][i] = 52;
    m[n - 2][n - 1] = m[n - 1][n - 2] = 1000 - 52 * 18 + extra;  // 64 or 65
    return m;
  };
  EXPECT_EQ(SolveOpenPathTsp(line(0)).cost, 1000);
  EXPECT_FALSE(SolveOpenPathTsp(line(1)).feasible);
  EXPECT_EQ(SolveOpenPathTsp(line(1)).cost, kInfeasibleTourCost);
}

TEST(TspTest, HugeArcCostsDoNotOverflow) {
  constexpr int64_t kHuge = std::numeric_limits<int64_t>::max();
  for (int n : {6, 25}) {
    const CostMatrix m(n, std::vector<int64_t>(n, kHuge));
    const TspResult r = SolveOpenPathTsp(m);
    EXPECT_FALSE(r.feasible);
    EXPECT_EQ(r.cost, kInfeasibleTourCost);
    const TspResult big = SolveOpenPathTsp(m, std::numeric_limits<int64_t>::max());
    EXPECT_TRUE(big.feasible);
    EXPECT_EQ(big.cost, kMaxArcCost * (n - 1));
  }
}

TEST(TspTest, MalformedMatrixIsInfeasible) {
  const std::vector<CostMatrix> bad = {
      {}, {{}}, {{0, 1}}, {{0, 1}, {1}}, {{0, 1, 2}, {1, 0, 2}}, {{0, 1, 2}, {1, 0, 2}, {1, 2}},
  };
  for (const CostMatrix& m : bad) {
    for (const TspResult& r : {HeldKarpOpenPath(m), NearestNeighbourOpenPath(m),
                               SolveOpenPathTsp(m), SolveOpenPathTsp(m, 1000, 1)}) {
      EXPECT_FALSE(r.feasible);
      EXPECT_EQ(r.cost, kInfeasibleTourCost);
      EXPECT_TRUE(r.order.empty());
    }
    std::vector<int> order = {0, 1};
    ImproveOpenPath(m, &order);
    EXPECT_EQ(order, (std::vector<int>{0, 1}));
  }
}

}  // namespace
}  // namespace helm::planner
