#include "services/graph/exploration_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "common/grid.h"
#include "gtest/gtest.h"
#include "services/graph/geometry.h"
#include "services/graph/node_store.h"

namespace helm {
namespace {

// Hand-made beliefs (graph_core does not link the simulator, so the "scans" are written
// directly): 150 × 150 cells at origin (-30, -30), so cell (75, 75) is world (0, 0). A known
// FREE room x, y ∈ [-10, 10] m (cells 50…100) inside a known OCCUPIED ring (cells 49 and 101);
// everything else UNKNOWN. The robot's window at (0, 0) or (4, 0) is (-29.6, -29.6), 148 × 148,
// which holds the whole room. Lattice nodes: x, y ∈ {-8, -4, 0, 4, 8} (25 nodes).
constexpr int kRoomLo = 50;
constexpr int kRoomHi = 100;

Grid ClosedRoom() {
  Grid g(150, 150, kUnknown, -30.0, -30.0);
  for (int r = kRoomLo - 1; r <= kRoomHi + 1; ++r) {
    for (int c = kRoomLo - 1; c <= kRoomHi + 1; ++c) {
      const bool ring =
          r == kRoomLo - 1 || r == kRoomHi + 1 || c == kRoomLo - 1 || c == kRoomHi + 1;
      g.set(c, r, ring ? kOccupied : kFree);
    }
  }
  return g;
}

// Opens a doorway in the east wall (column 101, rows 70…80, y ∈ [-2, 2]) onto unknown space.
// Its frontier cells are (10.4, -2.0 … 2.0); thinned: (10.4, -1.6), (10.4, 0.0), (10.4, 1.6).
void OpenEastDoor(Grid* g) {
  for (int r = 70; r <= 80; ++r) g->set(kRoomHi + 1, r, kFree);
}
// The same in the west wall (column 49): (-10.4, -1.6), (-10.4, 0.0), (-10.4, 1.6).
void OpenWestDoor(Grid* g) {
  for (int r = 70; r <= 80; ++r) g->set(kRoomLo - 1, r, kFree);
}
// Closes what lies behind both doorways with walls: no unknown cell touches free space any more.
void WallBehindDoors(Grid* g) {
  for (int r = 69; r <= 81; ++r) {
    g->set(kRoomHi + 2, r, kOccupied);
    g->set(kRoomLo - 2, r, kOccupied);
  }
}

int NodeAt(const ExplorationGraph& graph, double x, double y) { return graph.store().Find({x, y}); }

int UtilityAt(const ExplorationGraph& graph, double x, double y) {
  const int i = NodeAt(graph, x, y);
  EXPECT_GE(i, 0) << "no node at " << x << "," << y;
  return i < 0 ? -1 : graph.store().node(i).utility;
}

bool Linked(const NodeStore& store, int a, int b) {
  for (const Edge& e : store.adjacency()[a]) {
    if (e.to == b) return true;
  }
  return false;
}

// Invariants that hold after every update.
void CheckInvariants(const ExplorationGraph& graph, const Grid& belief) {
  const NodeStore& store = graph.store();
  int sum = 0;
  for (int i = 0; i < store.size(); ++i) {
    const GraphNode& n = store.node(i);
    EXPECT_EQ(store.Find(n.position), i);
    EXPECT_EQ(n.utility, static_cast<int>(n.frontiers.size())) << i;
    EXPECT_TRUE(n.utility == 0 || n.utility >= 2) << "node " << i << " utility " << n.utility;
    EXPECT_EQ(std::fmod(n.position.x, 4.0), 0.0);
    EXPECT_EQ(std::fmod(n.position.y, 4.0), 0.0);
    for (const Point2& f : n.frontiers) EXPECT_LT(Distance(f, n.position), 16.0) << i;
    if (n.visited) {
      EXPECT_EQ(n.utility, 0);
      EXPECT_FALSE(n.needs_edges);
    }
    sum += n.utility;
  }
  EXPECT_EQ(graph.Totals().utility_sum, sum);
  EXPECT_EQ(graph.Totals().nodes, store.size());
  EXPECT_EQ(graph.UtilityDone(), sum == 0);

  const std::set<int64_t> lengths = {400, 566, 800, 894, 1131};
  int directed = 0;
  for (int a = 0; a < store.size(); ++a) {
    for (const Edge& e : store.adjacency()[a]) {
      ++directed;
      const Point2 p = store.node(a).position;
      const Point2 q = store.node(e.to).position;
      const double di = (q.x - p.x) / 4.0;
      const double dj = (q.y - p.y) / 4.0;
      EXPECT_EQ(di, std::round(di));
      EXPECT_EQ(dj, std::round(dj));
      EXPECT_LE(std::fabs(di), 2.0);
      EXPECT_LE(std::fabs(dj), 2.0);
      EXPECT_FALSE(di == 0.0 && dj == 0.0);
      EXPECT_EQ(e.cost_cm, EdgeCostCm(p, q));
      EXPECT_TRUE(lengths.count(e.cost_cm)) << e.cost_cm;
      EXPECT_TRUE(!Blocked(p, q, belief) || !Blocked(q, p, belief));
      EXPECT_TRUE(Linked(store, e.to, a));  // both directions
    }
    // No duplicate neighbours.
    std::set<int> seen;
    for (const Edge& e : store.adjacency()[a]) EXPECT_TRUE(seen.insert(e.to).second);
  }
  EXPECT_EQ(directed, 2 * store.edge_count());

  std::vector<int> order = store.QuadtreeOrder();
  ASSERT_EQ(static_cast<int>(order.size()), store.size());
  std::sort(order.begin(), order.end());
  for (int i = 0; i < store.size(); ++i) EXPECT_EQ(order[i], i);
}

TEST(ExplorationGraphTest, EdgeCostsInCentimetres) {
  EXPECT_EQ(EdgeCostCm({0.0, 0.0}, {4.0, 4.0}), 566);
  EXPECT_EQ(EdgeCostCm({0.0, 0.0}, {4.0, 0.0}), 400);
  EXPECT_EQ(EdgeCostCm({0.0, 0.0}, {0.0, -8.0}), 800);
  EXPECT_EQ(EdgeCostCm({-4.0, 0.0}, {4.0, 4.0}), 894);
  EXPECT_EQ(EdgeCostCm({-4.0, -4.0}, {4.0, 4.0}), 1131);
}

TEST(ExplorationGraphTest, ClosedRoomHasFullLatticeAndNoUtility) {
  const Grid belief = ClosedRoom();
  ExplorationGraph graph;
  EXPECT_EQ(graph.robot_node(), -1);
  graph.Update(belief, {0.0, 0.0});
  CheckInvariants(graph, belief);
  EXPECT_EQ(graph.window().grid.origin_x(), -29.6);
  EXPECT_EQ(graph.window().grid.width(), 148);
  EXPECT_TRUE(graph.window_frontiers().empty());
  const NodeStore& store = graph.store();
  ASSERT_EQ(store.size(), 25);
  // Store order = candidate order: x-major, y ascending.
  EXPECT_EQ(store.node(0).position, (Point2{-8.0, -8.0}));
  EXPECT_EQ(store.node(1).position, (Point2{-8.0, -4.0}));
  EXPECT_EQ(store.node(5).position, (Point2{-4.0, -8.0}));
  EXPECT_EQ(store.node(24).position, (Point2{8.0, 8.0}));
  // 5 × 5 lattice, every pair at most 2 slots apart in both axes, all clear:
  // (Σ_i (5 − |i|))² − 25 = 19² − 25 = 336 directed = 168 edges.
  EXPECT_EQ(store.edge_count(), 168);
  EXPECT_EQ(graph.Totals().utility_sum, 0);
  EXPECT_TRUE(graph.UtilityDone());
  // The centre node links to all 24 block neighbours.
  EXPECT_EQ(store.adjacency()[NodeAt(graph, 0.0, 0.0)].size(), 24u);
  // A corner node to its 8 in-room block neighbours.
  EXPECT_EQ(store.adjacency()[NodeAt(graph, -8.0, -8.0)].size(), 8u);
  // Nodes 3 slots apart are never linked.
  EXPECT_FALSE(Linked(store, NodeAt(graph, -8.0, 0.0), NodeAt(graph, 4.0, 0.0)));
  EXPECT_EQ(graph.robot_node(), NodeAt(graph, 0.0, 0.0));
}

TEST(ExplorationGraphTest, FirstUpdateUtilitiesAndStartNodeQuirk) {
  Grid belief = ClosedRoom();
  OpenEastDoor(&belief);
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  CheckInvariants(graph, belief);
  const std::vector<Point2> f_east = {{10.4, -1.6}, {10.4, 0.0}, {10.4, 1.6}};
  EXPECT_EQ(graph.window_frontiers(), f_east);
  ASSERT_EQ(graph.store().size(), 25);  // the doorway holds no lattice point

  // The start node exists, keeps its creation utility and is NOT visited (store was empty).
  const int start = NodeAt(graph, 0.0, 0.0);
  ASSERT_GE(start, 0);
  EXPECT_EQ(graph.robot_node(), start);
  const GraphNode& s = graph.store().node(start);
  EXPECT_FALSE(s.visited);
  EXPECT_EQ(s.utility, 3);
  EXPECT_EQ(s.frontiers, f_east);
  EXPECT_TRUE(s.needs_edges);

  // By hand (distance < 16 to the door points at x = 10.4, all lines of sight clear):
  // x = -8: 18.4 m away → 0.  x = -4: y = 0, ±4 see all three; y = ±8 see only one (16.47 and
  // 17.1 m to the others) → 1 → 0.  x = 0, 4, 8: all three.
  for (double y : {-8.0, -4.0, 0.0, 4.0, 8.0}) EXPECT_EQ(UtilityAt(graph, -8.0, y), 0) << y;
  EXPECT_EQ(UtilityAt(graph, -4.0, -8.0), 0);
  EXPECT_EQ(UtilityAt(graph, -4.0, -4.0), 3);
  EXPECT_EQ(UtilityAt(graph, -4.0, 0.0), 3);
  EXPECT_EQ(UtilityAt(graph, -4.0, 4.0), 3);
  EXPECT_EQ(UtilityAt(graph, -4.0, 8.0), 0);
  EXPECT_TRUE(graph.store().node(NodeAt(graph, -4.0, 8.0)).frontiers.empty());
  for (double x : {0.0, 4.0, 8.0}) {
    for (double y : {-8.0, -4.0, 0.0, 4.0, 8.0}) EXPECT_EQ(UtilityAt(graph, x, y), 3) << x << y;
  }
  const GraphTotals t = graph.Totals();
  EXPECT_EQ(t.utility_sum, 54);
  EXPECT_EQ(t.utility_nodes, 18);
  EXPECT_EQ(t.max_utility, 3);
  EXPECT_EQ(t.edges, 168);
  EXPECT_FALSE(graph.UtilityDone());
  // Zero-utility nodes ran their one edge pass; nodes with utility keep needing edges.
  EXPECT_FALSE(graph.store().node(NodeAt(graph, -8.0, 0.0)).needs_edges);
  EXPECT_TRUE(graph.store().node(NodeAt(graph, 8.0, 0.0)).needs_edges);
}

TEST(ExplorationGraphTest, SecondUpdateMarksRobotNodeVisitedAndRefreshes) {
  Grid belief = ClosedRoom();
  OpenEastDoor(&belief);
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  // New frontiers appear in the west; the robot moves to the neighbour (4, 0).
  OpenWestDoor(&belief);
  graph.Update(belief, {4.0, 0.0});
  CheckInvariants(graph, belief);
  const std::vector<Point2> f_west = {{-10.4, -1.6}, {-10.4, 0.0}, {-10.4, 1.6}};
  const std::vector<Point2> f_east = {{10.4, -1.6}, {10.4, 0.0}, {10.4, 1.6}};
  std::vector<Point2> f_win = f_west;
  f_win.insert(f_win.end(), f_east.begin(), f_east.end());
  EXPECT_EQ(graph.window_frontiers(), f_win);  // column-major: west door first

  const int here = NodeAt(graph, 4.0, 0.0);
  EXPECT_EQ(graph.robot_node(), here);
  const GraphNode& h = graph.store().node(here);
  EXPECT_TRUE(h.visited);
  EXPECT_EQ(h.utility, 0);
  EXPECT_TRUE(h.frontiers.empty());
  EXPECT_FALSE(h.needs_edges);

  // The start node is still not visited; refreshed, it keeps its east points and adds the west
  // ones (10.5 m away).
  const GraphNode& s = graph.store().node(NodeAt(graph, 0.0, 0.0));
  EXPECT_FALSE(s.visited);
  std::vector<Point2> expected = f_east;
  expected.insert(expected.end(), f_west.begin(), f_west.end());
  EXPECT_EQ(s.frontiers, expected);
  EXPECT_EQ(s.utility, 6);

  // Zero utility is permanent: (-8, 0) is 2.4 m from the new points, (-4, 8) 9.05 m, both stay 0.
  EXPECT_EQ(UtilityAt(graph, -8.0, 0.0), 0);
  EXPECT_EQ(UtilityAt(graph, -4.0, 8.0), 0);
  EXPECT_EQ(UtilityAt(graph, -4.0, 0.0), 6);
  EXPECT_EQ(UtilityAt(graph, 0.0, 8.0), 6);
  EXPECT_EQ(UtilityAt(graph, 4.0, 4.0), 6);
  EXPECT_EQ(UtilityAt(graph, 4.0, 8.0), 4);  // one west point within 16 m (15.76)
  EXPECT_EQ(UtilityAt(graph, 8.0, 0.0), 3);  // west points 18.4 m away
  // Σ: x=-4: 3·6; x=0: 5·6; x=4: 2·6 + 2·4 (+0 visited); x=8: 5·3.
  const GraphTotals t = graph.Totals();
  EXPECT_EQ(t.utility_sum, 18 + 30 + 20 + 15);
  EXPECT_EQ(t.utility_nodes, 17);
  EXPECT_EQ(t.max_utility, 6);
  EXPECT_EQ(t.nodes, 25);
  EXPECT_EQ(t.edges, 168);  // nothing new to link
}

TEST(ExplorationGraphTest, StalePointsAreDroppedAndUtilityReachesZero) {
  Grid belief = ClosedRoom();
  OpenEastDoor(&belief);
  OpenWestDoor(&belief);
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  EXPECT_EQ(UtilityAt(graph, 0.0, 0.0), 6);
  EXPECT_GT(graph.Totals().utility_sum, 0);
  // The doors lead into dead ends: no frontier remains anywhere.
  WallBehindDoors(&belief);
  ASSERT_TRUE(FrontierCells(belief).empty());
  graph.Update(belief, {0.0, 0.0});
  CheckInvariants(graph, belief);
  // Now the store is not empty, so the start node is marked visited.
  const GraphNode& s = graph.store().node(NodeAt(graph, 0.0, 0.0));
  EXPECT_TRUE(s.visited);
  EXPECT_EQ(s.utility, 0);
  for (const GraphNode& n : graph.store().nodes()) {
    EXPECT_EQ(n.utility, 0);
    EXPECT_TRUE(n.frontiers.empty());
    EXPECT_FALSE(n.needs_edges);  // a refresh down to 0 ends the edge passes
  }
  EXPECT_TRUE(graph.UtilityDone());
  EXPECT_EQ(graph.Totals().nodes, 25);
  EXPECT_EQ(graph.Totals().edges, 168);
}

TEST(ExplorationGraphTest, NodesOutsideTheRobotsComponentAreNotCreated) {
  // Two closed rooms side by side, the second (cells 110…140) not reachable from the first.
  Grid belief = ClosedRoom();
  for (int r = 60; r <= 90; ++r) {
    for (int c = 110; c <= 140; ++c) belief.set(c, r, kFree);
  }
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  CheckInvariants(graph, belief);
  EXPECT_EQ(graph.store().size(), 25);
  EXPECT_LT(NodeAt(graph, 16.0, 0.0), 0);  // cell (115, 75): free, but another component
}

TEST(ExplorationGraphTest, EdgesNeverCrossOccupiedCells) {
  // A 3 × 3-cell pillar at x ∈ [1.6, 2.4], y ∈ [-0.4, 0.4] (cells 79…81, 74…76).
  Grid belief = ClosedRoom();
  for (int r = 74; r <= 76; ++r) {
    for (int c = 79; c <= 81; ++c) belief.set(c, r, kOccupied);
  }
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  CheckInvariants(graph, belief);
  const NodeStore& store = graph.store();
  ASSERT_EQ(store.size(), 25);
  const int o = NodeAt(graph, 0.0, 0.0);
  // Along y = 0 the pillar cuts every link that crosses x = 2.
  EXPECT_FALSE(Linked(store, o, NodeAt(graph, 4.0, 0.0)));
  EXPECT_FALSE(Linked(store, o, NodeAt(graph, 8.0, 0.0)));
  EXPECT_FALSE(Linked(store, NodeAt(graph, -4.0, 0.0), NodeAt(graph, 4.0, 0.0)));
  EXPECT_TRUE(Linked(store, o, NodeAt(graph, 0.0, 4.0)));
  EXPECT_TRUE(Linked(store, o, NodeAt(graph, 4.0, 4.0)));
  EXPECT_TRUE(Linked(store, NodeAt(graph, 4.0, 0.0), NodeAt(graph, 8.0, 0.0)));
  // Completeness: a lattice pair ≤ 2 slots apart is linked iff one of its two walks is clear.
  int expected_edges = 0;
  for (int a = 0; a < store.size(); ++a) {
    for (int b = a + 1; b < store.size(); ++b) {
      const Point2 p = store.node(a).position;
      const Point2 q = store.node(b).position;
      if (std::fabs(p.x - q.x) > 8.0 || std::fabs(p.y - q.y) > 8.0) continue;
      const bool clear = !Blocked(p, q, belief) || !Blocked(q, p, belief);
      EXPECT_EQ(Linked(store, a, b), clear) << a << "-" << b;
      expected_edges += clear;
    }
  }
  EXPECT_EQ(store.edge_count(), expected_edges);
  EXPECT_LT(expected_edges, 168);
}

TEST(ExplorationGraphTest, BlockedSlotsAreRetriedLater) {
  // First update: an UNKNOWN cell on the line between (0, 0) and (4, 0) (cell (80, 75), x = 2)
  // separates nothing (connectivity goes round it) but blocks that edge.
  Grid belief = ClosedRoom();
  OpenEastDoor(&belief);
  belief.set(80, 75, kUnknown);
  ExplorationGraph graph;
  graph.Update(belief, {0.0, 0.0});
  const int o = NodeAt(graph, 0.0, 0.0);
  const int e = NodeAt(graph, 4.0, 0.0);
  ASSERT_GE(o, 0);
  ASSERT_GE(e, 0);
  EXPECT_FALSE(Linked(graph.store(), o, e));
  EXPECT_LT(graph.store().edge_count(), 168);
  // The cell becomes known FREE; the robot moves to (-4, 0). Every pair that was blocked crosses
  // x = 2 and so has an end at x = 4 or 8, where all nodes have utility 3 and retry their open
  // slots: the lattice becomes complete.
  belief.set(80, 75, kFree);
  graph.Update(belief, {-4.0, 0.0});
  CheckInvariants(graph, belief);
  EXPECT_TRUE(Linked(graph.store(), o, e));
  EXPECT_EQ(graph.store().edge_count(), 168);
}

TEST(ExplorationGraphTest, QuadtreeOrderFollowsBucketsAndChildren) {
  // Root centred at (0, 0), half-width 500, bucket capacity 4; a full leaf splits and pushes its
  // points down (node_store.h). Children order: x<c&y≥c, x≥c&y≥c, x<c&y<c, x≥c&y<c.
  NodeStore store;
  store.Add({1.0, 1.0});    // 0
  store.Add({-1.0, 1.0});   // 1
  store.Add({1.0, -1.0});   // 2
  store.Add({-1.0, -1.0});  // 3
  // Root bucket full: it splits, 0 → x≥0&y≥0, 1 → x<0&y≥0, 2 → x≥0&y<0, 3 → x<0&y<0.
  EXPECT_EQ(store.QuadtreeOrder(), (std::vector<int>{0, 1, 2, 3}));
  store.Add({-1.0, 2.0});  // 4 → x<0&y≥0 with 1
  EXPECT_EQ(store.QuadtreeOrder(), (std::vector<int>{1, 4, 0, 3, 2}));
  store.Add({-2.0, 3.0});  // 5
  store.Add({-3.0, 4.0});  // 6
  // 7 overflows the x<0&y≥0 leaf; its points keep falling into the x≥c&y<c child (centres
  // (-125, 125), (-62.5, 62.5), …) until the leaf centred at (-3.90625, 3.90625) separates
  // them: 7 → x<c&y≥c, 6 → x≥c&y≥c, 1, 4, 5 → x≥c&y<c.
  store.Add({-4.0, 5.0});  // 7
  EXPECT_EQ(store.QuadtreeOrder(), (std::vector<int>{7, 6, 1, 4, 5, 0, 3, 2}));
  store.Add({10.0, 10.0});  // 8: with 0
  store.Add({-1.0, 1.5});   // 9: with 1, 4, 5
  store.Add({5.0, -5.0});   // 10: with 2
  store.Add({-5.0, -5.0});  // 11: with 3
  store.Add({0.0, 0.0});    // 12: x≥0 & y≥0 (ties go to ≥), with 0 and 8
  EXPECT_EQ(store.QuadtreeOrder(), (std::vector<int>{7, 6, 1, 4, 5, 9, 0, 8, 12, 3, 11, 2, 10}));
}

TEST(ExplorationGraphTest, NodeStoreBasics) {
  NodeStore store;
  EXPECT_EQ(store.Find({0.0, 0.0}), -1);
  const int a = store.Add({0.0, 0.0});
  const int b = store.Add({4.0, 4.0});
  EXPECT_EQ(store.Find({R1(0.1 + 0.2 - 0.3), 0.0}), a);
  EXPECT_EQ(store.Find({4.0, 4.0}), b);
  EXPECT_TRUE(store.node(a).resolved[SlotIndex(0, 0)]);
  EXPECT_FALSE(store.node(a).resolved[SlotIndex(1, 1)]);
  EXPECT_TRUE(store.node(a).needs_edges);
  store.Link(a, b);
  EXPECT_EQ(store.edge_count(), 1);
  ASSERT_EQ(store.adjacency()[a].size(), 1u);
  EXPECT_EQ(store.adjacency()[a][0].to, b);
  EXPECT_EQ(store.adjacency()[a][0].cost_cm, 566);
  EXPECT_EQ(store.adjacency()[b][0].to, a);
}

}  // namespace
}  // namespace helm
