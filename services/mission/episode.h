// The episode loop of the benchmark (protocol §9): planner decision → one move → scan → graph
// update → done tests, recording every step.
#ifndef HELM_SERVICES_MISSION_EPISODE_H_
#define HELM_SERVICES_MISSION_EPISODE_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/graph/planner/planner.h"
#include "services/mission/environment.h"
#include "services/mission/episode_render.h"

namespace helm {

inline constexpr int kDareMoveCap = 128;     // MAX_EPISODE_STEP of the original
inline constexpr int kDefaultMoveCap = 512;  // the headline cap (in effect uncapped)

struct EpisodeOptions {
  int max_moves = kDefaultMoveCap;
  // The loop stops when the utility test holds (the coverage test is recorded on the way), or
  // with stop_on_coverage when the coverage test holds first.
  bool stop_on_coverage = false;
  // Keep the final belief and nodes in the result (for pictures).
  bool keep_final_snapshot = false;
  // Called after the start and after every move with the belief, the robot and the distance so
  // far (measurements that need more than the recorded state, e.g. coverage of regions).
  std::function<void(const Grid& belief, const Point2& robot, double distance)> on_step;
};

struct StepRecord {
  StepState state;           // after the move's scan and graph update (step 0: the start)
  double decision_ms = 0.0;  // wall time of the planner's decision that led here (0 at step 0)
  double step_ms = 0.0;      // the whole step: decision, move, scan and graph update
  std::string reason;        // the planner's one-line reason
};

struct DoneMark {
  int moves = 0;
  double distance = 0.0;
};

struct EpisodeResult {
  std::string map;
  std::string planner;
  uint64_t seed = 0;
  std::vector<StepRecord> steps;
  std::optional<DoneMark> coverage_done;  // first step with ≤ 250 free cells unknown
  std::optional<DoneMark> utility_done;   // first step with Σ u = 0
  DoneMark at_dare_cap;                   // state after 128 moves (or at the end if earlier)
  int remaining_at_dare_cap = 0;
  int moves = 0;
  double distance = 0.0;  // where the loop stopped
  int final_remaining = 0;
  double final_explored_ratio = 0.0;
  bool hit_move_cap = false;
  std::vector<Point2> trajectory;       // visited positions, start first
  std::optional<Grid> final_belief;     // with keep_final_snapshot
  std::vector<RenderNode> final_nodes;  // with keep_final_snapshot

  bool coverage_success(int cap) const { return coverage_done && coverage_done->moves <= cap; }
  bool utility_success(int cap) const { return utility_done && utility_done->moves <= cap; }
};

// Runs one episode of `planner` on `world`. Errors: the planner's own failures and invalid
// moves (a target that is not a free cell), with the step in the message.
absl::StatusOr<EpisodeResult> RunEpisode(const World& world, PlannerInterface& planner,
                                         const EpisodeOptions& options, uint64_t seed = 0);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_EPISODE_H_
