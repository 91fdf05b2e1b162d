// Shortest paths on the viewpoint graph with the protocol's 2-decimal edge costs (§8), held as
// integer centimetres so that sums and ties are exact.
//
// Tie rule (documented, fixed; the original's Python set order cannot be reproduced): Dijkstra
// settles nodes in (distance, index) order and a predecessor changes only on a strictly shorter
// distance, so among equal-length paths the one found through the earliest-settled node wins.
#ifndef HELM_SERVICES_GRAPH_SHORTEST_PATH_H_
#define HELM_SERVICES_GRAPH_SHORTEST_PATH_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "common/grid.h"
#include "services/graph/node_store.h"

namespace helm {

using Adjacency = std::vector<std::vector<Edge>>;
inline constexpr int64_t kUnreachable = std::numeric_limits<int64_t>::max();

struct ShortestPathTree {
  int source = -1;
  std::vector<int64_t> dist_cm;  // kUnreachable where no path
  std::vector<int> parent;       // -1 at the source and unreachable nodes

  bool Reachable(int v) const { return dist_cm[v] != kUnreachable; }
  // Nodes from the source to v inclusive; empty if unreachable.
  std::vector<int> PathTo(int v) const;
};

// Single-source Dijkstra over all nodes.
ShortestPathTree Dijkstra(const Adjacency& graph, int source);

// The same with every edge into node v costing llround(cost × entry_factor[v]) (factors ≥ 0;
// nodes past the end of `entry_factor` count 1): detours around regions without copying the
// graph.
ShortestPathTree Dijkstra(const Adjacency& graph, int source,
                          const std::vector<double>& entry_factor);

struct Path {
  std::vector<int> nodes;  // source … target
  int64_t cost_cm = 0;
};

// A* from source to target with an admissible Euclidean heuristic: the straight-line distance
// scaled by 0.9995 and floored to centimetres, because rounded edge costs can be a little shorter
// than their true length (8.94 m for 8.944 m is 0.99952 of it). Returns nullopt if unreachable.
// Same optimal cost as Dijkstra.
std::optional<Path> AStar(const Adjacency& graph, const std::vector<Point2>& positions, int source,
                          int target);

// Positions of a node store, indexed like its nodes (for AStar).
std::vector<Point2> Positions(const NodeStore& store);

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_SHORTEST_PATH_H_
