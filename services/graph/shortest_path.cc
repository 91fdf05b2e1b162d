#include "services/graph/shortest_path.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

namespace helm {

std::vector<int> ShortestPathTree::PathTo(int v) const {
  std::vector<int> path;
  if (v < 0 || v >= static_cast<int>(dist_cm.size()) || !Reachable(v)) return path;
  for (int x = v; x != -1; x = parent[x]) path.push_back(x);
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

// Dijkstra with the cost of each edge given by `cost(edge)` (integer centimetres, ≥ 0).
template <typename Cost>
ShortestPathTree DijkstraWith(const Adjacency& graph, int source, Cost cost) {
  const int n = static_cast<int>(graph.size());
  ShortestPathTree t;
  t.source = source;
  t.dist_cm.assign(n, kUnreachable);
  t.parent.assign(n, -1);
  if (source < 0 || source >= n) return t;
  using Item = std::pair<int64_t, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  t.dist_cm[source] = 0;
  queue.push({0, source});
  std::vector<uint8_t> done(n, 0);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (done[u]) continue;
    done[u] = 1;
    for (const Edge& e : graph[u]) {
      const int64_t nd = d + cost(e);
      if (nd < t.dist_cm[e.to]) {
        t.dist_cm[e.to] = nd;
        t.parent[e.to] = u;
        queue.push({nd, e.to});
      }
    }
  }
  return t;
}

}  // namespace

ShortestPathTree Dijkstra(const Adjacency& graph, int source) {
  return DijkstraWith(graph, source, [](const Edge& e) { return e.cost_cm; });
}

ShortestPathTree Dijkstra(const Adjacency& graph, int source,
                          const std::vector<double>& entry_factor) {
  return DijkstraWith(graph, source, [&](const Edge& e) {
    const double f = e.to < static_cast<int>(entry_factor.size()) ? entry_factor[e.to] : 1.0;
    return f == 1.0 ? e.cost_cm : static_cast<int64_t>(std::llround(e.cost_cm * f));
  });
}

std::optional<Path> AStar(const Adjacency& graph, const std::vector<Point2>& positions, int source,
                          int target) {
  const int n = static_cast<int>(graph.size());
  if (source < 0 || source >= n || target < 0 || target >= n) return std::nullopt;
  auto h = [&](int v) {
    return static_cast<int64_t>(std::floor(Distance(positions[v], positions[target]) * 99.95));
  };
  std::vector<int64_t> g(n, kUnreachable);
  std::vector<int> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  using Item = std::tuple<int64_t, int64_t, int>;  // f, g, node
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  g[source] = 0;
  open.push({h(source), 0, source});
  while (!open.empty()) {
    const auto [f, gu, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == target) break;
    for (const Edge& e : graph[u]) {
      const int64_t ng = gu + e.cost_cm;
      if (ng < g[e.to]) {
        g[e.to] = ng;
        parent[e.to] = u;
        open.push({ng + h(e.to), ng, e.to});
      }
    }
  }
  if (g[target] == kUnreachable) return std::nullopt;
  Path p;
  p.cost_cm = g[target];
  for (int x = target; x != -1; x = parent[x]) p.nodes.push_back(x);
  std::reverse(p.nodes.begin(), p.nodes.end());
  return p;
}

std::vector<Point2> Positions(const NodeStore& store) {
  std::vector<Point2> out;
  out.reserve(store.size());
  for (const GraphNode& n : store.nodes()) out.push_back(n.position);
  return out;
}

}  // namespace helm
