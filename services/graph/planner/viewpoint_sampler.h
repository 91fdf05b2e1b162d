// The randomised viewpoint sampling of DARE's expert / ground-truth planners (protocol §10.2,
// §10.3): rounds of randomised greedy set cover over frontier sets, each priced by the open-path
// TSP of §10.4, with an optional warm start replaying the previous best viewpoints.
#ifndef HELM_SERVICES_MISSION_PLANNER_VIEWPOINT_SAMPLER_H_
#define HELM_SERVICES_MISSION_PLANNER_VIEWPOINT_SAMPLER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "common/grid.h"
#include "services/graph/planner/tsp.h"

namespace helm {
using planner::CostMatrix;
using planner::kInfeasibleTourCost;
using planner::kMaxArcCost;
using planner::SolveOpenPathTsp;
using planner::TspResult;
}  // namespace helm

namespace helm {

// A tiny deterministic PRNG (splitmix64) so that seeded runs are identical on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  uint64_t state_;
};

struct SamplerInput {
  int robot = 0;                                // node index of the robot
  std::vector<int> candidates;                  // nodes with u > 0, store order
  std::vector<int> weights;                     // initial u' per candidate (normally |frontiers|)
  std::vector<std::vector<int64_t>> frontiers;  // per candidate: sorted frontier keys
  std::vector<Point2> positions;                // per node index
  // Graph distance between two nodes in centimetres (kUnreachable if none).
  std::function<int64_t(int, int)> distance_cm;
};

struct SampledRoute {
  bool feasible = false;
  int64_t cost = kInfeasibleTourCost;  // TSP cost in integer metres
  std::vector<int> stops;              // node indices in route order, robot first
};

struct WarmStart {
  const std::vector<int>* viewpoints = nullptr;  // previous best, route order (no robot)
  bool replay_radius_inclusive = false;          // first phase: < 40 m (false) or ≤ 40 m
  bool sampling_radius_inclusive = true;         // second phase radius: ≤ 40 m or < 40 m
};

// One sampling round. With warm.viewpoints set, it first replays them and then restricts the
// subtraction to candidates within 40 m.
SampledRoute SampleRound(const SamplerInput& input, SplitMix64* rng, const WarmStart& warm = {});

// The viewpoints of a route (its stops without the robot), for the next warm start.
std::vector<int> RouteViewpoints(const SampledRoute& route, int robot);

// The per-step planning of §10.2/§10.3 with its memory: a warm start replaying the previous best
// viewpoints L (when there are any), then fresh rounds; the cheapest route wins (strictly cheaper
// replaces) and a fresh round that wins sets L. Not thread-safe; one per planner.
class RouteSampler {
 public:
  explicit RouteSampler(uint64_t seed) : rng_(seed) {}
  void Reset() {
    last_.clear();
    has_last_ = false;
  }
  // `warm` gives the radius rules (its viewpoints field is ignored). With `warm_only` and a warm
  // start available, the warm round's result is used as is (L := its viewpoints).
  SampledRoute Plan(const SamplerInput& input, int fresh_rounds, WarmStart warm, bool warm_only);

 private:
  SplitMix64 rng_;
  std::vector<int> last_;
  bool has_last_ = false;
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_PLANNER_VIEWPOINT_SAMPLER_H_
