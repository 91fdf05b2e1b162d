#include "services/graph/exploration_graph.h"

#include <algorithm>

namespace helm {
void ExplorationGraph::Update(const Grid& belief, const Point2& p) {
  // Step 2. Quirk (§7): at t = 0 the store is empty, so the start node is never marked visited
  // and keeps the utility computed at its creation.
  if (store_.size() > 0) {
    const int here = store_.Find(p);
    if (here >= 0) {
      GraphNode& n = store_.mutable_node(here);
      n.visited = true;
      n.utility = 0;
      n.frontiers.clear();
      n.needs_edges = false;
    }
  }

  // Step 3: window, its frontiers, connected candidates.
  window_ = CutWindow(belief, p);
  const Grid& win = window_.grid;
  window_frontiers_ = Frontiers(win);
  const std::vector<uint8_t> connected = ConnectedFree(win, win.CellOf(p));
  std::vector<int> candidates;
  for (const Point2& v : LatticeCandidates(win)) {
    const Cell cell = win.CellOf(v);
    if (!win.Contains(cell.c, cell.r) ||
        !connected[static_cast<size_t>(cell.r) * win.width() + cell.c]) {
      continue;
    }
    // Step 4: create, or refresh a node with utility within 40 m.
    int idx = store_.Find(v);
    if (idx < 0) {
      CreateNode(v, window_frontiers_);
      idx = store_.size() - 1;
    } else if (store_.node(idx).utility > 0 && Distance(v, p) <= kUtilityRefreshRadius) {
      RefreshNode(idx, belief, window_frontiers_);
    }
    candidates.push_back(idx);
  }

  // Step 5: edges of candidates within 24 m that still need them.
  for (int idx : candidates) {
    if (store_.node(idx).needs_edges &&
        Distance(store_.node(idx).position, p) < kEdgeRefreshRadius) {
      LinkEdges(idx);
    }
  }
  robot_node_ = store_.Find(p);
}

void ExplorationGraph::CreateNode(const Point2& v, const std::vector<Point2>& f_win) {
  const int idx = store_.Add(v);
  GraphNode& n = store_.mutable_node(idx);
  for (const Point2& f : f_win) {
    if (Distance(f, v) < kUtilityRange && !Blocked(v, f, window_.grid)) n.frontiers.push_back(f);
  }
  n.utility = static_cast<int>(n.frontiers.size());
  if (n.utility <= kMinUtility) {
    n.utility = 0;
    n.frontiers.clear();
  }
}

void ExplorationGraph::RefreshNode(int idx, const Grid& belief, const std::vector<Point2>& f_win) {
  GraphNode& n = store_.mutable_node(idx);
  // a. drop points that stopped being frontier cells of the global belief;
  std::erase_if(n.frontiers, [&](const Point2& f) { return !IsFrontier(belief, f); });
  // b. add newly observable window frontiers.
  const size_t kept = n.frontiers.size();
  for (const Point2& f : f_win) {
    if (Distance(f, n.position) >= kUtilityRange) continue;
    if (std::find(n.frontiers.begin(), n.frontiers.begin() + kept, f) !=
        n.frontiers.begin() + kept) {
      continue;
    }
    if (!Blocked(n.position, f, window_.grid)) n.frontiers.push_back(f);
  }
  n.utility = static_cast<int>(n.frontiers.size());
  if (n.utility <= kMinUtility) {
    n.utility = 0;
    n.frontiers.clear();
    n.needs_edges = false;
  }
}

void ExplorationGraph::LinkEdges(int idx) {
  for (int i = -kBlockRadius; i <= kBlockRadius; ++i) {
    for (int j = -kBlockRadius; j <= kBlockRadius; ++j) {
      if (store_.node(idx).resolved[SlotIndex(i, j)]) continue;
      const Point2 v = store_.node(idx).position;
      const Point2 w{R1(v.x + i * kNodeResolution), R1(v.y + j * kNodeResolution)};
      const int other = store_.Find(w);
      if (other < 0 || Blocked(v, w, window_.grid)) continue;
      store_.Link(idx, other);
      store_.mutable_node(idx).resolved[SlotIndex(i, j)] = true;
      store_.mutable_node(other).resolved[SlotIndex(-i, -j)] = true;
    }
  }
  GraphNode& n = store_.mutable_node(idx);
  if (n.utility == 0) n.needs_edges = false;
}

GraphTotals ExplorationGraph::Totals() const {
  GraphTotals t;
  t.nodes = store_.size();
  t.edges = store_.edge_count();
  for (const GraphNode& n : store_.nodes()) {
    t.utility_sum += n.utility;
    if (n.utility > 0) ++t.utility_nodes;
    t.max_utility = std::max(t.max_utility, n.utility);
  }
  return t;
}

}  // namespace helm
