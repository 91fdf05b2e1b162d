#include "services/graph/shortest_path.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/node_store.h"

namespace helm {
namespace {

struct TestGraph {
  std::vector<Point2> positions;
  Adjacency adj;
};

void AddEdge(TestGraph* g, int a, int b) {
  const int64_t cost = EdgeCostCm(g->positions[a], g->positions[b]);
  g->adj[a].push_back({b, cost});
  g->adj[b].push_back({a, cost});
}

// 8–10 nodes on distinct points of a 4 × 4 patch of the 4 m lattice; each pair at most 2 slots
// apart in both axes is linked with probability `p` (so some nodes may be unreachable). The last
// node is sometimes left isolated on purpose.
TestGraph RandomGraph(std::mt19937* rng, double p) {
  std::vector<Point2> slots;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) slots.push_back({4.0 * i - 4.0, 4.0 * j - 8.0});
  }
  std::shuffle(slots.begin(), slots.end(), *rng);
  const int n = std::uniform_int_distribution<int>(8, 10)(*rng);
  TestGraph g;
  g.positions.assign(slots.begin(), slots.begin() + n);
  g.adj.resize(n);
  const bool isolate_last = std::bernoulli_distribution(0.3)(*rng);
  std::bernoulli_distribution link(p);
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (isolate_last && b == n - 1) continue;
      const Point2 pa = g.positions[a];
      const Point2 pb = g.positions[b];
      if (std::abs(pa.x - pb.x) > 8.0 || std::abs(pa.y - pb.y) > 8.0) continue;
      if (link(*rng)) AddEdge(&g, a, b);
    }
  }
  return g;
}

// Brute force: the cheapest simple path from `source` to every node, by enumerating all simple
// paths with a DFS.
void Enumerate(const Adjacency& adj, int u, int64_t cost, std::vector<uint8_t>* on_path,
               std::vector<int64_t>* best) {
  (*best)[u] = std::min((*best)[u], cost);
  for (const Edge& e : adj[u]) {
    if ((*on_path)[e.to]) continue;
    (*on_path)[e.to] = 1;
    Enumerate(adj, e.to, cost + e.cost_cm, on_path, best);
    (*on_path)[e.to] = 0;
  }
}

std::vector<int64_t> BruteForce(const Adjacency& adj, int source) {
  std::vector<int64_t> best(adj.size(), kUnreachable);
  std::vector<uint8_t> on_path(adj.size(), 0);
  on_path[source] = 1;
  Enumerate(adj, source, 0, &on_path, &best);
  return best;
}

// Cost of the edge a–b, or -1 if absent.
int64_t EdgeCost(const Adjacency& adj, int a, int b) {
  for (const Edge& e : adj[a]) {
    if (e.to == b) return e.cost_cm;
  }
  return -1;
}

// A path is continuous along edges; returns its summed cost (-1 if it breaks).
int64_t PathCost(const Adjacency& adj, const std::vector<int>& path) {
  int64_t sum = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const int64_t c = EdgeCost(adj, path[i - 1], path[i]);
    if (c < 0) return -1;
    sum += c;
  }
  return sum;
}

TEST(ShortestPathTest, DijkstraMatchesBruteForceOnRandomGraphs) {
  std::mt19937 rng(20240601);
  int unreachable_pairs = 0;
  int reachable_pairs = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const TestGraph g = RandomGraph(&rng, trial % 2 == 0 ? 0.3 : 0.7);
    const int n = static_cast<int>(g.adj.size());
    for (int s = 0; s < n; ++s) {
      const std::vector<int64_t> expected = BruteForce(g.adj, s);
      const ShortestPathTree t = Dijkstra(g.adj, s);
      EXPECT_EQ(t.source, s);
      ASSERT_EQ(t.dist_cm.size(), g.adj.size());
      for (int v = 0; v < n; ++v) {
        ASSERT_EQ(t.dist_cm[v], expected[v]) << "trial " << trial << " " << s << "→" << v;
        const std::vector<int> path = t.PathTo(v);
        if (expected[v] == kUnreachable) {
          ++unreachable_pairs;
          EXPECT_FALSE(t.Reachable(v));
          EXPECT_TRUE(path.empty());
          EXPECT_EQ(t.parent[v], -1);
          continue;
        }
        ++reachable_pairs;
        EXPECT_TRUE(t.Reachable(v));
        ASSERT_FALSE(path.empty());
        EXPECT_EQ(path.front(), s);
        EXPECT_EQ(path.back(), v);
        EXPECT_EQ(PathCost(g.adj, path), expected[v]);
      }
      EXPECT_EQ(t.dist_cm[s], 0);
      EXPECT_EQ(t.parent[s], -1);
      EXPECT_EQ(t.PathTo(s), (std::vector<int>{s}));
    }
  }
  // The random graphs exercise both cases.
  EXPECT_GT(unreachable_pairs, 0);
  EXPECT_GT(reachable_pairs, 0);
}

TEST(ShortestPathTest, AStarMatchesDijkstraOnRandomGraphs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 80; ++trial) {
    const TestGraph g = RandomGraph(&rng, trial % 2 == 0 ? 0.3 : 0.6);
    const int n = static_cast<int>(g.adj.size());
    for (int s = 0; s < n; ++s) {
      const ShortestPathTree t = Dijkstra(g.adj, s);
      for (int v = 0; v < n; ++v) {
        const std::optional<Path> p = AStar(g.adj, g.positions, s, v);
        if (!t.Reachable(v)) {
          EXPECT_FALSE(p.has_value()) << trial << " " << s << "→" << v;
          continue;
        }
        ASSERT_TRUE(p.has_value()) << trial << " " << s << "→" << v;
        EXPECT_EQ(p->cost_cm, t.dist_cm[v]) << trial << " " << s << "→" << v;
        ASSERT_FALSE(p->nodes.empty());
        EXPECT_EQ(p->nodes.front(), s);
        EXPECT_EQ(p->nodes.back(), v);
        EXPECT_EQ(PathCost(g.adj, p->nodes), p->cost_cm);
      }
    }
  }
}

TEST(ShortestPathTest, HandMadeGraph) {
  //  0 (0,0) —400— 1 (4,0) —566— 2 (8,4)
  //  |                              |
  // 566                            400
  //  |                              |
  //  3 (4,4) ———————— 800 ———————— 4 (12,4)        5 (20,20) isolated
  TestGraph g;
  g.positions = {{0, 0}, {4, 0}, {8, 4}, {4, 4}, {12, 4}, {20, 20}};
  g.adj.resize(6);
  AddEdge(&g, 0, 1);
  AddEdge(&g, 1, 2);
  AddEdge(&g, 2, 4);
  AddEdge(&g, 0, 3);
  AddEdge(&g, 3, 4);
  ASSERT_EQ(EdgeCost(g.adj, 1, 2), 566);
  ASSERT_EQ(EdgeCost(g.adj, 3, 4), 800);
  const ShortestPathTree t = Dijkstra(g.adj, 0);
  EXPECT_EQ(t.dist_cm, (std::vector<int64_t>{0, 400, 966, 566, 1366, kUnreachable}));
  // 0→4: via 1, 2 = 400 + 566 + 400 = 1366, via 3 = 566 + 800 = 1366: equal. Node 2 (966)
  // settles after node 3 (566), so 4 is first reached from 3 and keeps that parent.
  EXPECT_EQ(t.PathTo(4), (std::vector<int>{0, 3, 4}));
  EXPECT_EQ(t.PathTo(2), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(t.PathTo(5).empty());
  const std::optional<Path> p = AStar(g.adj, g.positions, 0, 4);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->cost_cm, 1366);
  EXPECT_FALSE(AStar(g.adj, g.positions, 0, 5).has_value());
  EXPECT_FALSE(AStar(g.adj, g.positions, 5, 0).has_value());
  const std::optional<Path> self = AStar(g.adj, g.positions, 2, 2);
  ASSERT_TRUE(self.has_value());
  EXPECT_EQ(self->cost_cm, 0);
  EXPECT_EQ(self->nodes, (std::vector<int>{2}));
}

TEST(ShortestPathTest, TieKeepsEarliestSettledPredecessor) {
  // Diamond 0 → {1, 2} → 3, all 4 m edges: 1 settles before 2 (same distance, lower index).
  TestGraph g;
  g.positions = {{0, 0}, {4, 0}, {0, 4}, {4, 4}};
  g.adj.resize(4);
  AddEdge(&g, 0, 2);  // link order must not matter
  AddEdge(&g, 0, 1);
  AddEdge(&g, 2, 3);
  AddEdge(&g, 1, 3);
  const ShortestPathTree t = Dijkstra(g.adj, 0);
  EXPECT_EQ(t.dist_cm[3], 800);
  EXPECT_EQ(t.PathTo(3), (std::vector<int>{0, 1, 3}));
  // A triangle: 0 —400— 1 —400— 2 and 0 —800— 2: the direct edge is found first and kept.
  TestGraph line;
  line.positions = {{0, 0}, {4, 0}, {8, 0}};
  line.adj.resize(3);
  AddEdge(&line, 0, 1);
  AddEdge(&line, 1, 2);
  AddEdge(&line, 0, 2);
  const ShortestPathTree u = Dijkstra(line.adj, 0);
  EXPECT_EQ(u.dist_cm[2], 800);
  EXPECT_EQ(u.PathTo(2), (std::vector<int>{0, 2}));
}

TEST(ShortestPathTest, RoundedDiagonalsBeatTwoHalves) {
  // (8, 8) costs round(11.3137, 2) = 11.31 m; two (4, 4) edges 2 × 5.66 = 11.32 m.
  TestGraph g;
  g.positions = {{0, 0}, {4, 4}, {8, 8}};
  g.adj.resize(3);
  AddEdge(&g, 0, 1);
  AddEdge(&g, 1, 2);
  AddEdge(&g, 0, 2);
  EXPECT_EQ(Dijkstra(g.adj, 0).dist_cm[2], 1131);
  const std::optional<Path> p = AStar(g.adj, g.positions, 0, 2);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->cost_cm, 1131);
  EXPECT_EQ(p->nodes, (std::vector<int>{0, 2}));
}

TEST(ShortestPathTest, AStarOnLongStraightChains) {
  // Chains of 25 collinear edges of each lattice length: A* must return the chain's exact cost.
  for (const Point2 step : {Point2{4, 0}, Point2{4, 4}, Point2{8, 0}, Point2{8, 4}, Point2{8, 8}}) {
    TestGraph g;
    const int n = 26;
    for (int i = 0; i < n; ++i) g.positions.push_back({step.x * i, step.y * i});
    g.adj.resize(n);
    for (int i = 0; i + 1 < n; ++i) AddEdge(&g, i, i + 1);
    const int64_t chain = 25 * EdgeCostCm({0, 0}, step);
    const std::optional<Path> p = AStar(g.adj, g.positions, 0, n - 1);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->cost_cm, chain) << step.x << "," << step.y;
    EXPECT_EQ(static_cast<int>(p->nodes.size()), n);
    EXPECT_EQ(Dijkstra(g.adj, 0).dist_cm[n - 1], chain);
  }
}

TEST(ShortestPathTest, InvalidEndpoints) {
  TestGraph g;
  g.positions = {{0, 0}, {4, 0}};
  g.adj.resize(2);
  AddEdge(&g, 0, 1);
  const ShortestPathTree t = Dijkstra(g.adj, 5);
  EXPECT_FALSE(t.Reachable(0));
  EXPECT_FALSE(t.Reachable(1));
  EXPECT_TRUE(t.PathTo(0).empty());
  EXPECT_TRUE(Dijkstra(g.adj, 0).PathTo(7).empty());
  EXPECT_FALSE(AStar(g.adj, g.positions, -1, 0).has_value());
  EXPECT_FALSE(AStar(g.adj, g.positions, 0, 2).has_value());
}

TEST(ShortestPathTest, PositionsOfStore) {
  NodeStore store;
  store.Add({0.0, 0.0});
  store.Add({4.0, -8.0});
  store.Add({-4.0, 4.0});
  store.Link(0, 1);
  store.Link(0, 2);
  const std::vector<Point2> pos = Positions(store);
  EXPECT_EQ(pos, (std::vector<Point2>{{0.0, 0.0}, {4.0, -8.0}, {-4.0, 4.0}}));
  // 1 → 2 through 0: 8.94 + 5.66 m.
  const std::optional<Path> p = AStar(store.adjacency(), pos, 1, 2);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->cost_cm, 894 + 566);
  EXPECT_EQ(p->nodes, (std::vector<int>{1, 0, 2}));
}

TEST(ShortestPathTest, EntryFactorsMakeARouteAroundCostlyNodes) {
  // A square 0-1-2 / 0-3-2 of 4 m edges; entering node 1 costs three times its edges.
  TestGraph g;
  g.positions = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  g.adj.resize(4);
  AddEdge(&g, 0, 1);
  AddEdge(&g, 1, 2);
  AddEdge(&g, 2, 3);
  AddEdge(&g, 3, 0);
  const ShortestPathTree plain = Dijkstra(g.adj, 0);
  EXPECT_EQ(plain.PathTo(2), (std::vector<int>{0, 1, 2})) << "ties go through the first settled";
  const ShortestPathTree around = Dijkstra(g.adj, 0, {1.0, 3.0, 1.0, 1.0});
  EXPECT_EQ(around.PathTo(2), (std::vector<int>{0, 3, 2}));
  EXPECT_EQ(around.dist_cm[2], 800);
  EXPECT_EQ(around.dist_cm[1], 1200) << "the move into node 1 costs three times 400 cm";
  // A short factor list: the nodes past its end count 1.
  EXPECT_EQ(Dijkstra(g.adj, 0, {1.0}).dist_cm, plain.dist_cm);
}

}  // namespace
}  // namespace helm
