#include "services/graph/node_store.h"

namespace helm {

int NodeStore::Add(const Point2& p) {
  const int idx = size();
  GraphNode n;
  n.position = p;
  n.resolved[SlotIndex(0, 0)] = true;
  nodes_.push_back(std::move(n));
  adjacency_.emplace_back();
  index_.emplace(DecimetreKey(p), idx);
  QuadInsert(0, idx);
  return idx;
}

int NodeStore::QuadChild(int q, const Point2& p) const {
  const QuadNode& n = quad_[q];
  const int k = p.x < n.cx ? (p.y >= n.cy ? 0 : 2) : (p.y >= n.cy ? 1 : 3);
  return n.child[k];
}

void NodeStore::QuadInsert(int q, int idx) {
  const Point2 p = nodes_[idx].position;
  while (quad_[q].child[0] != 0) q = QuadChild(q, p);
  if (static_cast<int>(quad_[q].points.size()) < kQuadCapacity) {
    quad_[q].points.push_back(idx);
    return;
  }
  // A full leaf splits and pushes its points down into the children, in insertion order.
  const double h = quad_[q].half / 2;
  const double cx = quad_[q].cx;
  const double cy = quad_[q].cy;
  const int base = static_cast<int>(quad_.size());
  quad_.push_back({cx - h, cy + h, h, {}, {}});  // x<c & y≥c
  quad_.push_back({cx + h, cy + h, h, {}, {}});  // x≥c & y≥c
  quad_.push_back({cx - h, cy - h, h, {}, {}});  // x<c & y<c
  quad_.push_back({cx + h, cy - h, h, {}, {}});  // x≥c & y<c
  for (int k = 0; k < 4; ++k) quad_[q].child[k] = base + k;
  const std::vector<int> moved = std::move(quad_[q].points);
  quad_[q].points.clear();
  for (int m : moved) QuadInsert(q, m);
  QuadInsert(q, idx);
}

std::vector<int> NodeStore::QuadtreeOrder() const {
  std::vector<int> out;
  out.reserve(nodes_.size());
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int q = stack.back();
    stack.pop_back();
    const QuadNode& node = quad_[q];
    out.insert(out.end(), node.points.begin(), node.points.end());
    if (node.child[0] != 0) {
      for (int k = 3; k >= 0; --k) stack.push_back(node.child[k]);
    }
  }
  return out;
}

void NodeStore::Link(int a, int b) {
  const int64_t cost = EdgeCostCm(nodes_[a].position, nodes_[b].position);
  adjacency_[a].push_back({b, cost});
  adjacency_[b].push_back({a, cost});
  ++edge_count_;
}

}  // namespace helm
