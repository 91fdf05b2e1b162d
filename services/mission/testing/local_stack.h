// Test helper: the three service cores behind in-process ports with a mission manager, and a
// one-call "run this mission to its end" for comparisons. Header-only; for tests.
#ifndef HELM_SERVICES_MISSION_TESTING_LOCAL_STACK_H_
#define HELM_SERVICES_MISSION_TESTING_LOCAL_STACK_H_

#include <memory>
#include <optional>

#include "gtest/gtest.h"
#include "services/mission/mission_manager.h"

namespace helm::test_support {

// With HELM_TEMPLATE_DIR defined (the prompt templates), the stack also has the prompt composer
// and an LLM gateway (local unless `gateway` says otherwise), so it runs the llm planner and
// compiles the compiled planner's preferences through the gateway.
struct LocalStack {
  explicit LocalStack(MissionManagerOptions options = {}, LlmGatewayOptions gateway = {})
      : gateway_options(std::move(gateway)),
        manager({sim.get(), map.get(), graph.get(), prompt.get(), llm.get()}, std::move(options)) {}
  LlmGatewayOptions gateway_options;
  SimulationCore sim_core;
  MappingCore map_core;
  GraphCore graph_core;
  std::unique_ptr<SimulationPort> sim = InProcessSimulation(&sim_core);
  std::unique_ptr<MappingPort> map = InProcessMapping(&map_core);
  std::unique_ptr<GraphPort> graph = InProcessGraph(&graph_core);
#ifdef HELM_TEMPLATE_DIR
  std::optional<PromptComposer> composer = [] {
    absl::StatusOr<PromptComposer> c = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? std::optional<PromptComposer>(std::move(*c)) : std::nullopt;
  }();
  LlmGateway gateway = [this] {
    absl::StatusOr<LlmGateway> g = LlmGateway::Create(gateway_options);
    EXPECT_TRUE(g.ok()) << g.status();
    return g.ok() ? std::move(*g) : *LlmGateway::Create("local");
  }();
  std::unique_ptr<PromptPort> prompt = composer ? InProcessPrompt(&*composer) : nullptr;
  std::unique_ptr<LlmPort> llm = InProcessLlm(&gateway);
#else
  std::unique_ptr<PromptPort> prompt;
  std::unique_ptr<LlmPort> llm;
#endif
  MissionManager manager;
};

struct LocalRun {
  MissionSnapshot status;
  MissionReport report;
  Grid final_belief;
};

// Runs `spec` in-process to its end (at most `timeout_ms`); test assertions on failure.
inline LocalRun RunLocalMission(const MissionSpec& spec, int timeout_ms = 120000) {
  LocalStack stack;
  LocalRun run;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  EXPECT_TRUE(id.ok()) << id.status();
  if (!id.ok()) return run;
  EXPECT_TRUE(stack.manager.WaitUntilEnded(*id, timeout_ms));
  run.status = *stack.manager.Get(*id);
  absl::StatusOr<MissionReport> report = stack.manager.Report(*id);
  EXPECT_TRUE(report.ok()) << report.status();
  if (report.ok()) run.report = std::move(*report);
  absl::StatusOr<Grid> belief = stack.manager.FinalBelief(*id);
  if (belief.ok()) run.final_belief = std::move(*belief);
  return run;
}

}  // namespace helm::test_support

#endif  // HELM_SERVICES_MISSION_TESTING_LOCAL_STACK_H_
