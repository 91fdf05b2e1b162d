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
                       .Help("Explored share of the free area, per running mission")
                       .Register(registry);
  auto& distance = prometheus::BuildGauge()
                       .Name("helm_mission_travel_distance_metres")
                       .Help("Travel distance so far, per running mission")
                       .Register(registry);
  auto& ended = prometheus::BuildCounter()
                    .Name("helm_missions_ended_total")
                    .Help("Missions that ended, by final state")
                    .Register(registry);
  // The llm planner's exchanges with the model (steps that asked it).
  auto& llm_calls = prometheus::BuildCounter()
                        .Name("helm_mission_llm_calls_total")
                        .Help("Chat completions the llm planner's decisions made (re-asks count)")
                        .Register(registry);
  auto& llm_retries = prometheus::BuildCounter()
                          .Name("helm_mission_llm_retries_total")
                          .Help("Retries of those calls (timeouts, 429, 5xx)")
                          .Register(registry);
  auto& llm_fallbacks = prometheus::BuildCounter()
                            .Name("helm_mission_llm_fallbacks_total")
                            .Help("Decisions the local reasoner took after an unusable answer")
                            .Register(registry);
  auto& llm_tokens = prometheus::BuildCounter()
                         .Name("helm_mission_llm_tokens_total")
                         .Help(
                             "Tokens of the llm planner's calls, by kind (prompt as the "
                             "endpoint counted them, completion, prompt_estimate)")
                         .Register(registry);
  auto& llm_latency = prometheus::BuildHistogram()
                          .Name("helm_mission_llm_seconds")
                          .Help("Gateway latency of an llm decision (all calls and retries)")
                          .Register(registry)
                          .Add({}, prometheus::Histogram::BucketBoundaries{0.001, 0.01, 0.1, 0.5, 1,
                                                                           2, 5, 10, 30, 60});
  return [&, labels = prometheus::Labels{}](const std::string& id, const MissionEvent& e) {
    if (e.kind == MissionEvent::Kind::kStep) {
      decision.Observe(e.decision.decision_ms / 1000.0);
      steps.Increment();
      if (const auto& x = e.decision.llm) {
        llm_calls.Add(labels).Increment(x->decision.llm_calls);
        llm_retries.Add(labels).Increment(x->decision.retries);
        if (x->decision.fallback) llm_fallbacks.Add(labels).Increment();
        llm_tokens.Add({{"kind", "prompt"}}).Increment(x->decision.prompt_tokens);
        llm_tokens.Add({{"kind", "completion"}}).Increment(x->decision.completion_tokens);
        llm_tokens.Add({{"kind", "prompt_estimate"}}).Increment(x->prompt.token_estimate);
        llm_latency.Observe(x->decision.latency_ms / 1000.0);
      }
    }
    prometheus::Gauge& explored_now = explored.Add({{"mission_id", id}});
    prometheus::Gauge& distance_now = distance.Add({{"mission_id", id}});
    if (e.kind == MissionEvent::Kind::kFinished) {
      ended.Add({{"state", MissionStateName(e.state)}}).Increment();
      // Gauges of running missions only: a long-lived service would list every mission ever.
      explored.Remove(&explored_now);
      distance.Remove(&distance_now);
      return;
    }
    explored_now.Set(e.explored_ratio);
    distance_now.Set(e.travel_distance);
  };
}

}  // namespace helm
