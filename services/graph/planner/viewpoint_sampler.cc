#include "services/graph/planner/viewpoint_sampler.h"

#include <algorithm>

#include "services/graph/shortest_path.h"

namespace helm {
namespace {

constexpr double kSubtractRadius = 40.0;

int ThresholdedSize(const std::vector<int64_t>& f) {
  const int n = static_cast<int>(f.size());
  return n <= 1 ? 0 : n;
}

void Subtract(std::vector<int64_t>* from, const std::vector<int64_t>& what) {
  if (what.empty() || from->empty()) return;
  std::vector<int64_t> out;
  out.reserve(from->size());
  std::set_difference(from->begin(), from->end(), what.begin(), what.end(),
                      std::back_inserter(out));
  *from = std::move(out);
}

bool Within(const Point2& a, const Point2& b, bool inclusive) {
  const double d = Distance(a, b);
  return inclusive ? d <= kSubtractRadius : d < kSubtractRadius;
}

}  // namespace

SampledRoute SampleRound(const SamplerInput& in, SplitMix64* rng, const WarmStart& warm) {
  const int n = static_cast<int>(in.candidates.size());
  std::vector<std::vector<int64_t>> f = in.frontiers;  // F' copies
  std::vector<int> u = in.weights;                     // u'
  std::vector<uint8_t> alive(n, 1);
  std::vector<int> stops{in.robot};

  // Removes candidate c's current F' from the remaining candidates with u' > 0 (optionally only
  // those within 40 m of it), recomputing u' with the ≤ 1 → 0 rule.
  auto subtract_from_others = [&](int c, bool restricted, bool inclusive) {
    const Point2& pc = in.positions[in.candidates[c]];
    for (int k = 0; k < n; ++k) {
      if (!alive[k] || u[k] <= 0) continue;
      if (restricted && !Within(in.positions[in.candidates[k]], pc, inclusive)) continue;
      Subtract(&f[k], f[c]);
      u[k] = ThresholdedSize(f[k]);
      if (u[k] == 0) f[k].clear();
    }
  };

  const bool restricted = warm.viewpoints != nullptr;
  if (restricted) {
    for (int l : *warm.viewpoints) {
      const auto it = std::find(in.candidates.begin(), in.candidates.end(), l);
      if (it == in.candidates.end()) continue;
      const int c = static_cast<int>(it - in.candidates.begin());
      if (!alive[c] || u[c] <= 0) continue;
      stops.push_back(l);
      alive[c] = 0;
      subtract_from_others(c, true, warm.replay_radius_inclusive);
    }
  }

  for (;;) {
    int64_t total = 0;
    for (int k = 0; k < n; ++k) {
      if (alive[k]) total += u[k];
    }
    if (total <= 0) break;
    // Draw a candidate with probability proportional to u'.
    const double r = rng->Uniform() * static_cast<double>(total);
    int64_t acc = 0;
    int pick = -1;
    for (int k = 0; k < n; ++k) {
      if (!alive[k] || u[k] <= 0) continue;
      acc += u[k];
      pick = k;
      if (r < static_cast<double>(acc)) break;
    }
    alive[pick] = 0;
    if (in.distance_cm(in.robot, in.candidates[pick]) == kUnreachable) continue;
    stops.push_back(in.candidates[pick]);
    subtract_from_others(pick, restricted, warm.sampling_radius_inclusive);
  }

  // Price the round with the open-path TSP over integer metres (§10.4).
  const int m = static_cast<int>(stops.size());
  CostMatrix cost(m, std::vector<int64_t>(m, 0));
  for (int i = 0; i < m; ++i) {
    for (int j = 1; j < m; ++j) {
      if (i == j) continue;
      const int64_t d = in.distance_cm(stops[i], stops[j]);
      cost[i][j] = d == kUnreachable ? kMaxArcCost : d / 100;  // trunc(round(d, 2))
    }
  }
  const TspResult tour = SolveOpenPathTsp(cost);
  SampledRoute route;
  route.feasible = tour.feasible;
  route.cost = tour.feasible ? tour.cost : kInfeasibleTourCost;
  if (tour.feasible) {
    for (int idx : tour.order) route.stops.push_back(stops[idx]);
  }
  return route;
}

std::vector<int> RouteViewpoints(const SampledRoute& route, int robot) {
  std::vector<int> out;
  for (size_t i = 1; i < route.stops.size(); ++i) {
    if (route.stops[i] != robot) out.push_back(route.stops[i]);
  }
  return out;
}

SampledRoute RouteSampler::Plan(const SamplerInput& input, int fresh_rounds, WarmStart warm,
                                bool warm_only) {
  SampledRoute best;
  int64_t best_cost = kUnreachable;
  if (has_last_) {
    warm.viewpoints = &last_;
    best = SampleRound(input, &rng_, warm);
    best_cost = best.cost;
    if (warm_only) {
      last_ = RouteViewpoints(best, input.robot);
      return best;
    }
  }
  for (int round = 0; round < fresh_rounds; ++round) {
    SampledRoute r = SampleRound(input, &rng_);
    if (r.cost < best_cost) {
      best_cost = r.cost;
      best = std::move(r);
      if (best.feasible) {
        last_ = RouteViewpoints(best, input.robot);
        has_last_ = true;
      }
    }
  }
  return best;
}

}  // namespace helm
