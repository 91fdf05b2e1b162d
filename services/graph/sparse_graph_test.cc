#include "services/graph/sparse_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/node_store.h"
#include "services/graph/shortest_path.h"

namespace helm {
namespace {

// A store with nodes at `positions` and the given utilities.
NodeStore MakeStore(const std::vector<Point2>& positions, const std::vector<int>& utilities) {
  NodeStore store;
  for (size_t i = 0; i < positions.size(); ++i) {
    store.Add(positions[i]);
    store.mutable_node(static_cast<int>(i)).utility = utilities[i];
  }
  return store;
}

const SparseEdge* FindEdge(const SparseGraph& g, int store_a, int store_b) {
  for (const SparseEdge& e : g.edges) {
    const int a = g.nodes[e.a];
    const int b = g.nodes[e.b];
    if ((a == store_a && b == store_b) || (a == store_b && b == store_a)) return &e;
  }
  return nullptr;
}

TEST(SparseGraphTest, ChainThroughZeroUtilityNode) {
  // a (u = 3) — b (u = 0) — c (u = 2), 4 m apart.
  NodeStore store = MakeStore({{0, 0}, {4, 0}, {8, 0}}, {3, 0, 2});
  store.Link(0, 1);
  store.Link(1, 2);
  const SparseGraph g = BuildSparseGraph(store, -1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 2}));
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.edges[0].a, 0);
  EXPECT_EQ(g.edges[0].b, 1);
  EXPECT_EQ(g.edges[0].cost_cm, 800);
  EXPECT_EQ(g.edges[0].path, (std::vector<int>{0, 1, 2}));
}

TEST(SparseGraphTest, RobotNodeIsAlwaysKept) {
  NodeStore store = MakeStore({{0, 0}, {4, 0}, {8, 0}}, {3, 0, 2});
  store.Link(0, 1);
  store.Link(1, 2);
  // The robot stands on b: b is kept, so a and c are no longer adjacent.
  const SparseGraph g = BuildSparseGraph(store, 1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(g.edges.size(), 2u);
  EXPECT_EQ(g.edges[0].a, 0);
  EXPECT_EQ(g.edges[0].b, 1);
  EXPECT_EQ(g.edges[0].cost_cm, 400);
  EXPECT_EQ(g.edges[0].path, (std::vector<int>{0, 1}));
  EXPECT_EQ(g.edges[1].a, 1);
  EXPECT_EQ(g.edges[1].b, 2);
  EXPECT_EQ(g.edges[1].path, (std::vector<int>{1, 2}));
  EXPECT_EQ(FindEdge(g, 0, 2), nullptr);
  // A robot on a utility node adds nothing.
  EXPECT_EQ(BuildSparseGraph(store, 0).nodes, (std::vector<int>{0, 2}));
}

TEST(SparseGraphTest, NoDirectEdgeThroughAKeptNode) {
  // a — k — d, all with utility, plus an unkept tail d — t.
  NodeStore store = MakeStore({{0, 0}, {4, 4}, {8, 8}, {12, 8}}, {2, 5, 4, 0});
  store.Link(0, 1);
  store.Link(1, 2);
  store.Link(2, 3);
  const SparseGraph g = BuildSparseGraph(store, -1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(g.edges.size(), 2u);
  ASSERT_NE(FindEdge(g, 0, 1), nullptr);
  EXPECT_EQ(FindEdge(g, 0, 1)->cost_cm, 566);
  ASSERT_NE(FindEdge(g, 1, 2), nullptr);
  EXPECT_EQ(FindEdge(g, 1, 2)->cost_cm, 566);
  EXPECT_EQ(FindEdge(g, 0, 2), nullptr);
}

TEST(SparseGraphTest, LongerDetourDoesNotCreateAnEdge) {
  // a (0,0) — k (4,0) — c (8,0) costs 800 through the kept k; the unkept detour through y (4,4)
  // costs 1132. The only shortest a–c path passes a kept node → no a–c edge.
  NodeStore store = MakeStore({{0, 0}, {4, 0}, {8, 0}, {4, 4}}, {2, 2, 2, 0});
  store.Link(0, 1);
  store.Link(1, 2);
  store.Link(0, 3);
  store.Link(3, 2);
  const SparseGraph g = BuildSparseGraph(store, -1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(FindEdge(g, 0, 2), nullptr);
  ASSERT_NE(FindEdge(g, 0, 1), nullptr);
  ASSERT_NE(FindEdge(g, 1, 2), nullptr);
  EXPECT_EQ(g.edges.size(), 2u);
}

TEST(SparseGraphTest, EqualLengthPathAvoidingKeptNodesGivesAnEdge) {
  // a (0,0) → c (4,4) either via x (4,0, unkept) or via k (0,4, kept): both 800.
  NodeStore store = MakeStore({{0, 0}, {4, 0}, {0, 4}, {4, 4}}, {2, 0, 2, 2});
  store.Link(0, 1);  // a – x
  store.Link(1, 3);  // x – c
  store.Link(0, 2);  // a – k
  store.Link(2, 3);  // k – c
  const SparseGraph g = BuildSparseGraph(store, -1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 2, 3}));
  const SparseEdge* ac = FindEdge(g, 0, 3);
  ASSERT_NE(ac, nullptr);
  EXPECT_EQ(ac->cost_cm, 800);
  EXPECT_EQ(ac->path, (std::vector<int>{0, 1, 3}));
  ASSERT_NE(FindEdge(g, 0, 2), nullptr);
  ASSERT_NE(FindEdge(g, 2, 3), nullptr);
  EXPECT_EQ(g.edges.size(), 3u);
}

TEST(SparseGraphTest, DisconnectedAndEmpty) {
  NodeStore store = MakeStore({{0, 0}, {4, 0}, {40, 0}, {44, 0}}, {2, 0, 3, 0});
  store.Link(0, 1);
  store.Link(2, 3);
  const SparseGraph g = BuildSparseGraph(store, -1);
  EXPECT_EQ(g.nodes, (std::vector<int>{0, 2}));
  EXPECT_TRUE(g.edges.empty());
  const SparseGraph none = BuildSparseGraph(MakeStore({{0, 0}, {4, 0}}, {0, 0}), -1);
  EXPECT_TRUE(none.nodes.empty());
  EXPECT_TRUE(none.edges.empty());
  const SparseGraph empty = BuildSparseGraph(NodeStore(), -1);
  EXPECT_TRUE(empty.nodes.empty());
}

// Distances in the full graph with every kept node other than `a` and `b` removed.
std::vector<int64_t> RestrictedDistances(const NodeStore& store, const std::vector<uint8_t>& kept,
                                         int a, int b) {
  Adjacency adj = store.adjacency();
  for (int u = 0; u < store.size(); ++u) {
    if (kept[u] && u != a && u != b) {
      adj[u].clear();
      continue;
    }
    std::erase_if(adj[u], [&](const Edge& e) { return kept[e.to] && e.to != a && e.to != b; });
  }
  return Dijkstra(adj, a).dist_cm;
}

int Root(std::vector<int>* parent, int x) {
  while ((*parent)[x] != x) x = (*parent)[x] = (*parent)[(*parent)[x]];
  return x;
}

TEST(SparseGraphTest, RandomGraphsKeepConnectivityAndShortestDistances) {
  std::mt19937 rng(99);
  int edges_seen = 0;
  int pruned_paths = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // 5 × 5 lattice patch, a random subset of 12–20 nodes, random links within 2 slots.
    std::vector<Point2> slots;
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 5; ++j) slots.push_back({4.0 * i, 4.0 * j});
    }
    std::shuffle(slots.begin(), slots.end(), rng);
    const int n = std::uniform_int_distribution<int>(12, 20)(rng);
    std::vector<Point2> pos(slots.begin(), slots.begin() + n);
    std::vector<int> util(n);
    for (int& u : util) {
      u = std::bernoulli_distribution(0.35)(rng) ? 2 + static_cast<int>(rng() % 5) : 0;
    }
    NodeStore store = MakeStore(pos, util);
    std::bernoulli_distribution link(trial % 2 == 0 ? 0.25 : 0.5);
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (std::fabs(pos[a].x - pos[b].x) > 8 || std::fabs(pos[a].y - pos[b].y) > 8) continue;
        if (link(rng)) store.Link(a, b);
      }
    }
    const int robot = trial % 3 == 0 ? -1 : static_cast<int>(rng() % n);
    const SparseGraph g = BuildSparseGraph(store, robot);

    // Kept nodes: u > 0 or the robot, in store order.
    std::vector<uint8_t> kept(n, 0);
    std::vector<int> expected_nodes;
    for (int i = 0; i < n; ++i) {
      if (util[i] > 0 || i == robot) {
        kept[i] = 1;
        expected_nodes.push_back(i);
      }
    }
    ASSERT_EQ(g.nodes, expected_nodes) << trial;
    const int k = static_cast<int>(g.nodes.size());

    // Each edge: a < b, sorted, cost = full shortest distance = its path's cost, path interior
    // unkept and continuous.
    for (size_t i = 0; i < g.edges.size(); ++i) {
      const SparseEdge& e = g.edges[i];
      ++edges_seen;
      ASSERT_LT(e.a, e.b);
      ASSERT_LT(e.b, k);
      if (i > 0) {
        EXPECT_TRUE(std::tie(g.edges[i - 1].a, g.edges[i - 1].b) < std::tie(e.a, e.b));
      }
      const int sa = g.nodes[e.a];
      const int sb = g.nodes[e.b];
      EXPECT_EQ(e.cost_cm, Dijkstra(store.adjacency(), sa).dist_cm[sb]);
      ASSERT_GE(e.path.size(), 2u);
      EXPECT_EQ(e.path.front(), sa);
      EXPECT_EQ(e.path.back(), sb);
      if (e.path.size() > 2) ++pruned_paths;
      int64_t sum = 0;
      for (size_t j = 1; j < e.path.size(); ++j) {
        if (j + 1 < e.path.size()) {
          EXPECT_FALSE(kept[e.path[j]]) << "kept node inside a path";
        }
        int64_t c = -1;
        for (const Edge& x : store.adjacency()[e.path[j - 1]]) {
          if (x.to == e.path[j]) c = x.cost_cm;
        }
        ASSERT_GE(c, 0) << "path leaves the graph";
        sum += c;
      }
      EXPECT_EQ(sum, e.cost_cm);
    }

    // Edge set: a–b linked iff a shortest a–b path avoids every other kept node.
    for (int i = 0; i < k; ++i) {
      const std::vector<int64_t> full = Dijkstra(store.adjacency(), g.nodes[i]).dist_cm;
      for (int j = i + 1; j < k; ++j) {
        const int a = g.nodes[i];
        const int b = g.nodes[j];
        const bool expect_edge =
            full[b] != kUnreachable && RestrictedDistances(store, kept, a, b)[b] == full[b];
        EXPECT_EQ(FindEdge(g, a, b) != nullptr, expect_edge) << trial << ": " << a << "-" << b;
      }
    }

    // Connectivity: kept nodes connected in the full graph are connected in the sparse graph.
    std::vector<int> parent(k);
    std::iota(parent.begin(), parent.end(), 0);
    for (const SparseEdge& e : g.edges) parent[Root(&parent, e.a)] = Root(&parent, e.b);
    for (int i = 0; i < k; ++i) {
      const ShortestPathTree t = Dijkstra(store.adjacency(), g.nodes[i]);
      for (int j = 0; j < k; ++j) {
        EXPECT_EQ(t.Reachable(g.nodes[j]), Root(&parent, i) == Root(&parent, j))
            << trial << ": " << g.nodes[i] << "-" << g.nodes[j];
      }
    }
  }
  EXPECT_GT(edges_seen, 0);
  EXPECT_GT(pruned_paths, 0);
}

}  // namespace
}  // namespace helm
