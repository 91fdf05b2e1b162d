// The sparse information graph of the HELM paper (G^s = (V^s, E^s)): the nodes with u > 0 (plus
// the robot's own node, so the robot is always on it) and, between them, path-weighted edges
// that keep the connectivity of the full graph: a and b are linked iff a shortest path between
// them in the full graph passes through no other kept node; the edge carries that path's length
// and its intermediate (pruned) nodes. A query over the node store; consumed by the prompt work.
#ifndef HELM_SERVICES_GRAPH_SPARSE_GRAPH_H_
#define HELM_SERVICES_GRAPH_SPARSE_GRAPH_H_

#include <cstdint>
#include <vector>

#include "services/graph/node_store.h"

namespace helm {

struct SparseEdge {
  int a = 0;  // index into SparseGraph::nodes
  int b = 0;  // index into SparseGraph::nodes, a < b
  int64_t cost_cm = 0;
  std::vector<int> path;  // store indices from nodes[a] to nodes[b] inclusive
};

struct SparseGraph {
  std::vector<int> nodes;  // store indices, store order; includes robot_node if ≥ 0
  std::vector<SparseEdge> edges;
};

SparseGraph BuildSparseGraph(const NodeStore& store, int robot_node);

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_SPARSE_GRAPH_H_
