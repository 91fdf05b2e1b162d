#include "services/graph/sparse_graph.h"

#include <algorithm>
#include <queue>

#include "services/graph/shortest_path.h"

namespace helm {

SparseGraph BuildSparseGraph(const NodeStore& store, int robot_node) {
  SparseGraph g;
  const int n = store.size();
  std::vector<int> slot(n, -1);
  for (int i = 0; i < n; ++i) {
    if (store.node(i).utility > 0 || i == robot_node) {
      slot[i] = static_cast<int>(g.nodes.size());
      g.nodes.push_back(i);
    }
  }
  const Adjacency& adj = store.adjacency();
  // From each kept node, a Dijkstra that does not expand through other kept nodes: a kept node
  // it settles at its true (unrestricted) distance is adjacent in the contracted graph.
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const int src = g.nodes[k];
    const ShortestPathTree full = Dijkstra(adj, src);
    std::vector<int64_t> dist(n, kUnreachable);
    std::vector<int> parent(n, -1);
    std::vector<uint8_t> done(n, 0);
    using Item = std::pair<int64_t, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    dist[src] = 0;
    q.push({0, src});
    while (!q.empty()) {
      const auto [d, u] = q.top();
      q.pop();
      if (done[u]) continue;
      done[u] = 1;
      if (u != src && slot[u] >= 0) {
        if (slot[u] > static_cast<int>(k) && d == full.dist_cm[u]) {
          SparseEdge e;
          e.a = static_cast<int>(k);
          e.b = slot[u];
          e.cost_cm = d;
          for (int x = u; x != -1; x = parent[x]) e.path.push_back(x);
          std::reverse(e.path.begin(), e.path.end());
          g.edges.push_back(std::move(e));
        }
        continue;  // do not expand through a kept node
      }
      for (const Edge& e : adj[u]) {
        const int64_t nd = d + e.cost_cm;
        if (nd < dist[e.to]) {
          dist[e.to] = nd;
          parent[e.to] = u;
          q.push({nd, e.to});
        }
      }
    }
  }
  std::sort(g.edges.begin(), g.edges.end(), [](const SparseEdge& x, const SparseEdge& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
  return g;
}

}  // namespace helm
