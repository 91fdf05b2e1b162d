#include "services/mission/mission_metrics.h"

#include "prometheus/counter.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"

namespace helm {

std::function<void(const std::string&, const MissionEvent&)> MissionMetrics(
    prometheus::Registry& registry) {
  auto& decision = prometheus::BuildHistogram()
                       .Name("helm_mission_decision_seconds")
                       .Help("Planner decision time per step, seconds")
                       .Register(registry)
                       .Add({}, prometheus::Histogram::BucketBoundaries{
                                    0.00005, 0.0001, 0.0005, 0.001, 0.005, 0.01, 0.05, 0.1, 1});
  auto& steps = prometheus::BuildCounter()
                    .Name("helm_mission_steps_total")
                    .Help("Decision steps taken, all missions")
                    .Register(registry)
                    .Add({});
  auto& explored = prometheus::BuildGauge()
                       .Name("helm_mission_explored_ratio")
                       .Help("Explored share of the free area, per mission")
                       .Register(registry);
  auto& distance = prometheus::BuildGauge()
                       .Name("helm_mission_travel_distance_metres")
                       .Help("Travel distance so far, per mission")
                       .Register(registry);
  auto& ended = prometheus::BuildCounter()
                    .Name("helm_missions_ended_total")
                    .Help("Missions that ended, by final state")
                    .Register(registry);
  return [&decision, &steps, &explored, &distance, &ended](const std::string& id,
                                                           const MissionEvent& e) {
    if (e.kind == MissionEvent::Kind::kStep) {
      decision.Observe(e.decision.decision_ms / 1000.0);
      steps.Increment();
    }
    explored.Add({{"mission_id", id}}).Set(e.explored_ratio);
    distance.Add({{"mission_id", id}}).Set(e.travel_distance);
    if (e.kind == MissionEvent::Kind::kFinished) {
      ended.Add({{"state", MissionStateName(e.state)}}).Increment();
    }
  };
}

}  // namespace helm
