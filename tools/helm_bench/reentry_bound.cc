#include "tools/helm_bench/reentry_bound.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "services/graph/geometry.h"
#include "services/mission/environment.h"
#include "services/simulation/lidar.h"

namespace helm::bench {

namespace {

using LatticeKey = std::pair<int64_t, int64_t>;

LatticeKey KeyOf(const Point2& p) {
  return {std::llround(p.x / kNodeResolution), std::llround(p.y / kNodeResolution)};
}

// How many of `sorted_costs` (ascending), cheapest first, fit in `budget`.
int HowManyFit(const std::vector<int64_t>& sorted_costs, int64_t budget) {
  int n = 0;
  for (int64_t c : sorted_costs) {
    if (c > budget) break;
    budget -= c;
    ++n;
  }
  return n;
}

}  // namespace

std::optional<ReentryBound> ReentryLowerBound(const StructuredPreference& p, const Grid& gt,
                                              const Point2& start) {
  if (p.stages.size() < 2) return std::nullopt;
  const MapBounds bounds = BoundsOf(gt);

  // The ground-truth graph: lattice points on free cells, edges to the 24 lattice neighbours in
  // line of sight (either way; the robot's graph checks one way, on a belief with less known).
  std::vector<Point2> nodes;
  std::map<LatticeKey, int> index;
  for (const Point2& q : LatticeCandidates(gt)) {
    const Cell c = gt.CellOf(q);
    if (!gt.Contains(c.c, c.r) || gt.at(c.c, c.r) != kFree) continue;
    index.emplace(KeyOf(q), static_cast<int>(nodes.size()));
    nodes.push_back(q);
  }
  const auto start_it = index.find(KeyOf(start));
  if (start_it == index.end() ||
      std::hypot(nodes[start_it->second].x - start.x, nodes[start_it->second].y - start.y) > 1e-6) {
    return std::nullopt;  // the start is not a node (the protocol's starts are at (0, 0))
  }
  std::vector<std::vector<int>> adjacent(nodes.size());
  for (size_t v = 0; v < nodes.size(); ++v) {
    const LatticeKey k = KeyOf(nodes[v]);
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        if (i == 0 && j == 0) continue;
        const auto w = index.find({k.first + i, k.second + j});
        if (w == index.end()) continue;
        const Point2& q = nodes[w->second];
        if (!Blocked(nodes[v], q, gt) || !Blocked(q, nodes[v], gt)) {
          adjacent[v].push_back(w->second);
        }
      }
    }
  }

  // Nodes reachable from the start, each in stage 1 or stage 2 (the meter's rule: stage 1 wins).
  const int s = start_it->second;
  std::vector<int> stage(nodes.size(), -1);
  std::vector<int> reachable{s};
  std::vector<char> reached(nodes.size(), 0);
  reached[s] = 1;
  for (size_t head = 0; head < reachable.size(); ++head) {
    for (int w : adjacent[reachable[head]]) {
      if (!reached[w]) {
        reached[w] = 1;
        reachable.push_back(w);
      }
    }
  }
  for (int v : reachable) {
    if (AnyRegionContains(p.stages[0].regions, bounds, nodes[v])) {
      stage[v] = 0;
    } else if (AnyRegionContains(p.stages[1].regions, bounds, nodes[v])) {
      stage[v] = 1;
    } else {
      return std::nullopt;
    }
  }

  // Parts: connected within their stage.
  std::vector<int> part(nodes.size(), -1);
  std::vector<int> part_stage;
  for (int seed : reachable) {
    if (part[seed] >= 0) continue;
    const int id = static_cast<int>(part_stage.size());
    part_stage.push_back(stage[seed]);
    std::vector<int> queue{seed};
    part[seed] = id;
    for (size_t head = 0; head < queue.size(); ++head) {
      for (int w : adjacent[queue[head]]) {
        if (part[w] < 0 && stage[w] == stage[seed]) {
          part[w] = id;
          queue.push_back(w);
        }
      }
    }
  }

  // Free cells by which parts' nodes scan them: none (-1), one part (its id), several (-2).
  constexpr int kNone = -1, kSeveral = -2;
  std::vector<int> seen_by(gt.cells().size(), kNone);
  for (int v : reachable) {
    const Scan scan = CastScan(gt, gt.CellOf(nodes[v]));
    for (size_t k = 0; k < scan.cells.size(); ++k) {
      if (scan.values[k] != kFree) continue;
      int& by = seen_by[static_cast<size_t>(scan.cells[k].r) * gt.width() + scan.cells[k].c];
      if (by == kNone) {
        by = part[v];
      } else if (by != part[v]) {
        by = kSeveral;
      }
    }
  }
  int64_t never_seen = 0;
  std::vector<int64_t> alone(part_stage.size(), 0);  // free cells only that part's nodes scan
  for (size_t i = 0; i < gt.cells().size(); ++i) {
    if (gt.cells()[i] != kFree) continue;
    if (seen_by[i] == kNone) {
      ++never_seen;
    } else if (seen_by[i] >= 0) {
      ++alone[seen_by[i]];
    }
  }

  // The start's part is visited before any entry. Parts that may be skipped, per stage.
  const int start_part = part[s];
  std::vector<int64_t> skippable1, skippable2;
  for (size_t id = 0; id < part_stage.size(); ++id) {
    if (static_cast<int>(id) == start_part) continue;
    (part_stage[id] == 0 ? skippable1 : skippable2).push_back(alone[id]);
  }
  std::sort(skippable1.begin(), skippable1.end());
  std::sort(skippable2.begin(), skippable2.end());
  ReentryBound out;
  out.stage1_parts = static_cast<int>(skippable1.size()) + (part_stage[start_part] == 0);
  out.stage2_parts = static_cast<int>(skippable2.size()) + (part_stage[start_part] == 1);
  // Stage 1's parts visited: the start's (where it is one) and the others not skipped; stage 2's
  // that count: those not skipped, the start's left out.
  const int64_t budget = kCoverageDoneRemaining - never_seen;
  int best = -1;
  int64_t spent = 0;
  for (size_t skip1 = 0; skip1 <= skippable1.size(); ++skip1) {
    if (skip1 > 0) spent += skippable1[skip1 - 1];
    if (spent > std::max<int64_t>(budget, 0) && skip1 > 0) break;
    const int skip2 = HowManyFit(skippable2, std::max<int64_t>(budget - spent, 0));
    const int visited1 = out.stage1_parts - static_cast<int>(skip1);
    const int visited2 = static_cast<int>(skippable2.size()) - skip2;
    const int bound = std::max({0, visited1 - 1, visited2 - 1});
    if (best < 0 || bound < best) best = bound;
  }
  out.bound = best;
  return out;
}

}  // namespace helm::bench
