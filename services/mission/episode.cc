#include "services/mission/episode.h"

#include <chrono>

#include "absl/strings/str_cat.h"

namespace helm {

absl::StatusOr<EpisodeResult> RunEpisode(const World& world, PlannerInterface& planner,
                                         const EpisodeOptions& options, uint64_t seed) {
  EpisodeResult result;
  result.map = world.name;
  result.planner = planner.name();
  result.seed = seed;
  ExplorationEnv env(world);

  auto context = [&]() {
    return PlannerContext{&world.ground_truth, env.belief().grid(), env.graph(), env.robot(),
                          env.step()};
  };
  auto record = [&](double ms, double step_ms, std::string reason) {
    StepRecord rec;
    rec.state = env.State();
    rec.decision_ms = ms;
    rec.step_ms = step_ms;
    rec.reason = std::move(reason);
    const DoneMark mark{env.step(), env.travel_distance()};
    if (!result.coverage_done && env.CoverageDone()) result.coverage_done = mark;
    if (!result.utility_done && env.UtilityDone()) result.utility_done = mark;
    if (env.step() <= kDareMoveCap) {
      result.at_dare_cap = mark;
      result.remaining_at_dare_cap = env.RemainingFree();
    }
    result.steps.push_back(std::move(rec));
    if (options.on_step) options.on_step(env.belief().grid(), env.robot(), env.travel_distance());
  };

  if (absl::Status s = planner.Reset(context()); !s.ok()) return s;
  record(0.0, 0.0, "start");
  while (!result.utility_done && !(options.stop_on_coverage && result.coverage_done)) {
    if (env.step() >= options.max_moves) {
      result.hit_move_cap = true;
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<Decision> decision = planner.Decide(context());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!decision.ok()) {
      return absl::Status(decision.status().code(),
                          absl::StrCat(planner.name(), " failed at step ", env.step(), " on '",
                                       world.name, "': ", decision.status().message()));
    }
    if (absl::Status s = env.MoveTo(decision->target); !s.ok()) {
      return absl::Status(s.code(),
                          absl::StrCat(planner.name(), " at step ", env.step(), ": ", s.message()));
    }
    const double step_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    record(ms, step_ms, std::move(decision->reason));
  }
  result.moves = env.step();
  result.distance = env.travel_distance();
  result.final_remaining = env.RemainingFree();
  result.final_explored_ratio = result.steps.back().state.explored_ratio;
  result.trajectory = env.trajectory();
  if (options.keep_final_snapshot) {
    result.final_belief = env.belief().grid();
    for (const GraphNode& n : env.graph().store().nodes()) {
      result.final_nodes.push_back({n.position, n.utility, n.visited});
    }
  }
  return result;
}

}  // namespace helm
