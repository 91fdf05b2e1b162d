// The persistent viewpoint store of the protocol (§7): nodes keyed by exact coordinates, created
// the first time they appear as connected lattice candidates and never deleted.
#ifndef HELM_SERVICES_GRAPH_NODE_STORE_H_
#define HELM_SERVICES_GRAPH_NODE_STORE_H_

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "common/grid.h"

namespace helm {

// A directed half of an undirected edge; cost is round(‖v − w‖, 2) in centimetres (§8), so path
// sums are exact integers.
struct Edge {
  int to = 0;
  int64_t cost_cm = 0;
};

inline int64_t EdgeCostCm(const Point2& a, const Point2& b) {
  return static_cast<int64_t>(std::nearbyint(Distance(a, b) * 100.0));
}

// 5 × 5 neighbour slots around a node, offsets −2…2 in x and y (§8).
inline constexpr int kBlockRadius = 2;
inline constexpr int kBlockSide = 2 * kBlockRadius + 1;
inline int SlotIndex(int i, int j) { return (i + kBlockRadius) * kBlockSide + (j + kBlockRadius); }

struct GraphNode {
  Point2 position;
  std::vector<Point2> frontiers;  // F_v: observable frontier points
  int utility = 0;                // u_v = |F_v| (0 when ≤ 1)
  bool visited = false;
  bool needs_edges = true;
  std::array<bool, kBlockSide * kBlockSide> resolved{};  // slot linked (own slot: true)
};

// Nodes in insertion order ("store order": the tie-break order of the planners), edges as
// adjacency lists (the neighbour list of §7 without the node itself, in link order).
class NodeStore {
 public:
  // Index of the node at exactly `p` (coordinates that went through R1), or -1.
  int Find(const Point2& p) const {
    auto it = index_.find(DecimetreKey(p));
    return it == index_.end() ? -1 : it->second;
  }
  // Adds a node at `p` (must be absent) and returns its index.
  int Add(const Point2& p);
  // Links a and b both ways (no check for duplicates; callers resolve slots first).
  void Link(int a, int b);

  int size() const { return static_cast<int>(nodes_.size()); }
  const GraphNode& node(int i) const { return nodes_[i]; }
  GraphNode& mutable_node(int i) { return nodes_[i]; }
  const std::vector<GraphNode>& nodes() const { return nodes_; }
  const std::vector<std::vector<Edge>>& adjacency() const { return adjacency_; }
  // Number of undirected edges.
  int edge_count() const { return edge_count_; }

  // Node indices in the original's store iteration order: DARE keeps nodes in a point quadtree
  // centred at (0, 0), 1000 m wide, bucket capacity 4; it yields a bucket's points in insertion
  // order, then the children x<c&y≥c, x≥c&y≥c, x<c&y<c, x≥c&y<c; a full leaf splits and pushes
  // its points down. Only tie-breaks depend on it (this rule explains every tied choice of the
  // reference Nearest traces).
  std::vector<int> QuadtreeOrder() const;

 private:
  std::vector<GraphNode> nodes_;
  std::vector<std::vector<Edge>> adjacency_;
  std::unordered_map<int64_t, int> index_;
  int edge_count_ = 0;

  struct QuadNode {
    double cx = 0, cy = 0, half = 0;
    std::vector<int> points;     // up to kQuadCapacity, insertion order
    std::array<int, 4> child{};  // indices into quad_, 0 = none (the root is never a child)
  };
  static constexpr int kQuadCapacity = 4;
  void QuadInsert(int q, int idx);
  int QuadChild(int q, const Point2& p) const;
  std::vector<QuadNode> quad_{QuadNode{0.0, 0.0, 500.0, {}, {}}};
};

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_NODE_STORE_H_
