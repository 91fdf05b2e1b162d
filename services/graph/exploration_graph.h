// The incremental exploration graph of the protocol (§7–8): after each scan, cut the local
// window, compute its frontiers, create / refresh viewpoint nodes and their utilities, and link
// edges. Reproduces the original's order of operations and quirks exactly.
#ifndef HELM_SERVICES_GRAPH_EXPLORATION_GRAPH_H_
#define HELM_SERVICES_GRAPH_EXPLORATION_GRAPH_H_

#include <vector>

#include "common/grid.h"
#include "services/graph/geometry.h"
#include "services/graph/node_store.h"

namespace helm {

struct GraphTotals {
  int nodes = 0;
  int edges = 0;          // undirected
  int utility_sum = 0;    // Σ u over all nodes
  int utility_nodes = 0;  // nodes with u > 0
  int max_utility = 0;
};

class ExplorationGraph {
 public:
  ExplorationGraph() = default;

  // One graph update (§7 "Order of one graph update", steps 2–5) after the robot arrived at `p`
  // and the belief integrated the scan there. Not thread-safe.
  void Update(const Grid& belief, const Point2& p);

  const NodeStore& store() const { return store_; }
  // Index of the node at the robot's position after the last update (-1 before any).
  int robot_node() const { return robot_node_; }
  const Window& window() const { return window_; }
  const std::vector<Point2>& window_frontiers() const { return window_frontiers_; }

  GraphTotals Totals() const;
  // Utility test of §9: Σ u over all nodes is 0.
  bool UtilityDone() const { return Totals().utility_sum == 0; }

 private:
  void CreateNode(const Point2& v, const std::vector<Point2>& f_win);
  void RefreshNode(int idx, const Grid& belief, const std::vector<Point2>& f_win);
  void LinkEdges(int idx);

  NodeStore store_;
  Window window_;
  std::vector<Point2> window_frontiers_;
  int robot_node_ = -1;
};

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_EXPLORATION_GRAPH_H_
