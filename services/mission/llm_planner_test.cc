#include "services/mission/llm_planner.h"

#include <algorithm>
#include <thread>

#include "gtest/gtest.h"
#include "services/mission/episode.h"
#include "services/mission/testing/local_stack.h"
#include "services/simulation/world.h"

namespace helm {
namespace {

// Robot at A (0, 0); sparse neighbours B (12, 0) through the pruned nodes (4, 0), (8, 0), and
// C (0, 8) through (0, 4).
GraphView View(bool with_b = true) {
  GraphView v;
  v.nodes.push_back({0, {0, 0}, 0, true});
  if (with_b) v.nodes.push_back({1, {12, 0}, 5, false});
  v.nodes.push_back({2, {0, 8}, 1, false});
  if (with_b) v.edges.push_back({0, 1, 12.0, {5, 6}, {{4, 0}, {8, 0}}});
  v.edges.push_back({2, 0, 8.0, {7}, {{0, 4}}});  // stored the other way round
  return v;
}

struct Calls {
  int composed = 0;
  int decided = 0;
  Point2 answer;
};

LlmPolicy::ComposeFn Compose(Calls* calls) {
  return [calls](const PromptInput& in) -> absl::StatusOr<ComposedPrompt> {
    ++calls->composed;
    ComposedPrompt p;
    p.messages = {{"user", "pick"}};
    for (const PromptNode& n : in.nodes) {
      if (!(n.position == in.robot)) p.candidates.push_back({n.position, n.utility, 0, false});
    }
    return p;
  };
}
LlmPolicy::DecideFn Decide(Calls* calls) {
  return [calls](const DecideInput&) -> absl::StatusOr<DecideOutput> {
    ++calls->decided;
    DecideOutput d;
    d.choice = calls->answer;
    d.backend = "test";
    return d;
  };
}

TEST(LlmPolicyTest, FollowsTheChosenEdgeOneNodeAtATimeThenAsksAgain) {
  LlmPolicy policy;
  Calls calls;
  calls.answer = {12, 0};
  const GraphView v = View();
  LlmPolicy::Context c{v, {0, 0}};
  absl::StatusOr<LlmStep> s = policy.Next(c, Compose(&calls), Decide(&calls));
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(s->asked);
  EXPECT_EQ(s->next, (Point2{4, 0}));
  EXPECT_EQ(s->target, (Point2{12, 0}));
  c.robot = {4, 0};
  s = policy.Next(c, Compose(&calls), Decide(&calls));
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->asked);
  EXPECT_EQ(s->next, (Point2{8, 0}));
  c.robot = {8, 0};
  EXPECT_EQ(policy.Next(c, Compose(&calls), Decide(&calls))->next, (Point2{12, 0}));
  EXPECT_EQ(calls.decided, 1);
  // Arrived (the view would now be centred on B; here the same one serves): it asks again.
  c.robot = {0, 0};
  calls.answer = {0, 8};
  s = policy.Next(c, Compose(&calls), Decide(&calls));
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->asked);
  EXPECT_EQ(s->next, (Point2{0, 4}));  // the reversed edge's via points, from the robot's end
  EXPECT_EQ(calls.decided, 2);
}

TEST(LlmPolicyTest, AsksAgainWhenTheTargetLeavesTheSparseGraphOrOnForget) {
  LlmPolicy policy;
  Calls calls;
  calls.answer = {12, 0};
  const GraphView v = View();
  ASSERT_TRUE(policy.Next({v, {0, 0}}, Compose(&calls), Decide(&calls)).ok());
  // On the way, B's frontier was seen (utility 0): B is pruned; the policy asks again.
  GraphView without_b = View(false);
  without_b.nodes.push_back({9, {4, 0}, 0, true});  // the robot's node is always kept
  without_b.edges.push_back({9, 2, 6.0, {}, {}});
  calls.answer = {0, 8};
  absl::StatusOr<LlmStep> s = policy.Next({without_b, {4, 0}}, Compose(&calls), Decide(&calls));
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(s->asked);
  EXPECT_EQ(s->next, (Point2{0, 8}));
  policy.Forget();
  calls.answer = {12, 0};
  s = policy.Next({v, {0, 0}}, Compose(&calls), Decide(&calls));
  EXPECT_TRUE(s->asked);
  EXPECT_EQ(calls.decided, 3);
}

TEST(LlmPolicyTest, ANonNeighbourChoiceIsAnInternalError) {
  LlmPolicy policy;
  Calls calls;
  calls.answer = {100, 100};
  EXPECT_EQ(policy.Next({View(), {0, 0}}, Compose(&calls), Decide(&calls)).status().code(),
            absl::StatusCode::kInternal);
}

TEST(LlmPolicyTest, APreferenceReachesPromptAndGatewayWithItsRegionsInMetres) {
  LlmPolicy policy;
  const GraphView v = View();
  LlmPolicy::Context c{v, {0, 0}};
  c.preference = "explore the bottom-left corner first";
  c.bounds = MapBounds{-40, -30, 60, 70};
  std::optional<PromptInput> composed;
  std::optional<DecideInput> asked;
  Calls calls;
  auto compose = [&](const PromptInput& in) {
    composed = in;
    return Compose(&calls)(in);  // candidates: the other nodes
  };
  auto decide = [&](const DecideInput& in) -> absl::StatusOr<DecideOutput> {
    asked = in;
    DecideOutput d;
    d.choice = {0, 8};
    return d;
  };
  ASSERT_TRUE(policy.Next(c, compose, decide).ok());
  ASSERT_TRUE(asked.has_value());
  EXPECT_EQ(asked->preference, c.preference);
  ASSERT_TRUE(asked->preference_regions.has_value());
  ASSERT_EQ(asked->preference_regions->stages.size(), 1u);
  const PreferenceRegion& r = asked->preference_regions->stages[0].regions.at(0);
  EXPECT_EQ(r.name, "bottom-left corner");
  EXPECT_EQ(r.frame, PreferenceRegion::Frame::kWorld);
  EXPECT_DOUBLE_EQ(r.x0, -40);
  EXPECT_DOUBLE_EQ(r.x1, 10);
  EXPECT_DOUBLE_EQ(r.y0, -30);
  EXPECT_DOUBLE_EQ(r.y1, 20);
  // The gateway also gets the graph the prompt describes; the composer the same regions.
  EXPECT_EQ(asked->nodes.size(), v.nodes.size());
  ASSERT_TRUE(composed.has_value() && composed->preference_regions.has_value());
  EXPECT_EQ(composed->preference_regions->Summary(), asked->preference_regions->Summary());
  EXPECT_DOUBLE_EQ(composed->preference_regions->stages[0].regions[0].x1, 10);

  // Words the compiler cannot use, or no bounds: the words alone.
  policy.Forget();
  c.preference = "explore the kitchen";
  ASSERT_TRUE(policy.Next(c, compose, decide).ok());
  EXPECT_EQ(asked->preference, "explore the kitchen");
  EXPECT_FALSE(asked->preference_regions.has_value());
  EXPECT_FALSE(composed->preference_regions.has_value());
  policy.Forget();
  c.preference = "explore the top half first";
  c.bounds.reset();
  ASSERT_TRUE(policy.Next(c, compose, decide).ok());
  EXPECT_FALSE(asked->preference_regions.has_value());
  // Bounds again, and a new preference: resolved anew.
  policy.Forget();
  c.bounds = MapBounds{0, 0, 100, 50};
  ASSERT_TRUE(policy.Next(c, compose, decide).ok());
  ASSERT_TRUE(asked->preference_regions.has_value());
  EXPECT_EQ(asked->preference_regions->stages[0].regions[0].name, "top half");
  EXPECT_DOUBLE_EQ(asked->preference_regions->stages[0].regions[0].y0, 25);
  EXPECT_DOUBLE_EQ(asked->preference_regions->stages[0].regions[0].y1, 50);
}

TEST(LlmPlannerTest, ExploresAGeneratedDungeonWithTheLocalReasoner) {
  absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
  ASSERT_TRUE(composer.ok()) << composer.status();
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create("local");
  ASSERT_TRUE(gateway.ok());
  LlmPlanner planner(std::make_shared<const PromptComposer>(std::move(*composer)),
                     std::make_shared<const LlmGateway>(std::move(*gateway)));
  absl::StatusOr<World> world = GenerateWorld(3);
  ASSERT_TRUE(world.ok());
  absl::StatusOr<EpisodeResult> r = RunEpisode(*world, planner, {.stop_on_coverage = true});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->coverage_success(kDefaultMoveCap));
  const LlmCallStats& st = planner.stats();
  EXPECT_EQ(st.decisions, r->moves);
  EXPECT_GT(st.llm_calls, 0);
  EXPECT_LT(st.llm_calls, st.decisions);  // a choice is followed over several edges
  EXPECT_EQ(st.fallbacks, 0);
  for (double t : st.prompt_tokens) EXPECT_LE(t, kDefaultTokenBudget);
}

TEST(LlmMissionTest, AnLlmMissionRecordsEveryExchangeAndMatchesTheBenchmarkPlanner) {
  MissionSpec spec;
  spec.world.seed = 6;
  spec.planner = "llm";
  spec.preference = "explore the rooms on the left first";
  const test_support::LocalRun run = test_support::RunLocalMission(spec);
  EXPECT_EQ(run.status.state, MissionState::kSucceeded) << run.status.message;
  const MissionReport& r = run.report;
  ASSERT_FALSE(r.llm_steps.empty());
  EXPECT_EQ(r.llm_calls, static_cast<int>(r.llm_steps.size()));  // local: one call each
  EXPECT_EQ(r.llm_fallbacks, 0);
  EXPECT_LT(r.llm_steps.size(), static_cast<size_t>(r.status.step));  // answers span several moves
  int previous = -1;
  for (const auto& [step, x] : r.llm_steps) {
    EXPECT_GT(step, previous);
    previous = step;
    ASSERT_EQ(x->prompt.messages.size(), 2u);
    EXPECT_NE(x->prompt.messages[1].content.find(spec.preference), std::string::npos);
    // "left" was understood: the left half, in metres of this map.
    EXPECT_NE(x->prompt.messages[1].content.find(
                  "Understood as (x to the right, y up, metres): stage 1 [left half: x "),
              std::string::npos);
    EXPECT_LE(x->prompt.token_estimate, kDefaultTokenBudget);
    EXPECT_FALSE(x->decision.reasoning.empty());
    EXPECT_FALSE(x->decision.raw_answer.empty());
    EXPECT_TRUE(
        std::any_of(x->prompt.candidates.begin(), x->prompt.candidates.end(),
                    [&](const PromptCandidate& c) { return c.position == x->decision.choice; }));
  }

  // The same world through helm-bench's planner: the same moves.
  absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
  ASSERT_TRUE(composer.ok());
  LlmPlanner planner(std::make_shared<const PromptComposer>(std::move(*composer)),
                     std::make_shared<const LlmGateway>(*LlmGateway::Create("local")),
                     spec.preference);
  absl::StatusOr<World> world = GenerateWorld(6);
  ASSERT_TRUE(world.ok());
  absl::StatusOr<EpisodeResult> e = RunEpisode(*world, planner, {.stop_on_coverage = true});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(r.trajectory, e->trajectory);
}

TEST(LlmMissionTest, APreferenceChangeReachesTheNextPrompt) {
  test_support::LocalStack stack;
  MissionSpec spec;
  spec.world.seed = 7;
  spec.planner = "llm";
  spec.step_interval_ms = 5;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  for (int i = 0; i < 400 && stack.manager.Get(*id)->step < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  absl::StatusOr<PreferenceAck> ack =
      stack.manager.SetPreference(*id, "avoid the corridors; finish the big hall first");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_NE(ack->understood.find("language model"), std::string::npos) << ack->understood;
  ASSERT_TRUE(stack.manager.WaitUntilEnded(*id, 120000));
  absl::StatusOr<MissionReport> r = stack.manager.Report(*id);
  ASSERT_TRUE(r.ok());
  // The first decision at or after the change asked the model, with the new words.
  bool asked_after = false;
  for (const auto& [step, x] : r->llm_steps) {
    const bool has = x->prompt.messages[1].content.find("avoid the corridors") != std::string::npos;
    if (step < ack->applies_from_step) {
      EXPECT_FALSE(has) << "step " << step;
    } else if (step == ack->applies_from_step) {
      asked_after = true;  // the preference change made the planner ask at once
      EXPECT_TRUE(has);
    } else {
      EXPECT_TRUE(has) << "step " << step;
    }
  }
  EXPECT_TRUE(asked_after) << "applies from " << ack->applies_from_step;
}

TEST(CompiledMissionTest, APreferenceChangeReachesTheGraphPlanner) {
  test_support::LocalStack stack;
  MissionSpec spec;
  spec.world.seed = 3;
  spec.planner = "compiled";
  spec.preference = "explore the bottom-left corner first";
  spec.step_interval_ms = 10;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  for (int i = 0; i < 2000 && stack.manager.Get(*id)->step < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  absl::StatusOr<PreferenceAck> ack =
      stack.manager.SetPreference(*id, "now the bottom-right corner first");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(ack->understood, "first the bottom-right corner");
  ASSERT_TRUE(stack.manager.WaitUntilEnded(*id, 120000));
  EXPECT_EQ(stack.manager.Get(*id)->state, MissionState::kSucceeded);
  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = stack.manager.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  int left = 0, right_before = 0, right_after = 0;
  for (const MissionEvent& e : *events) {
    if (e.kind != MissionEvent::Kind::kStep) continue;
    const bool bl = e.decision.reasoning.find("(bottom-left corner)") != std::string::npos;
    const bool br = e.decision.reasoning.find("(bottom-right corner)") != std::string::npos;
    left += bl && e.step < ack->applies_from_step;
    (e.step < ack->applies_from_step ? right_before : right_after) += br;
    if (e.step >= ack->applies_from_step) {
      EXPECT_FALSE(bl) << "step " << e.step;
    }
  }
  EXPECT_GT(left, 0);
  EXPECT_EQ(right_before, 0);
  EXPECT_GT(right_after, 0);
}

TEST(CompiledMissionTest, WordsThatNameNothingAreRefusedWithAnExplanation) {
  test_support::LocalStack stack;
  MissionSpec spec;
  spec.world.seed = 1;
  spec.planner = "compiled";
  spec.preference = "explore the kitchen";
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  EXPECT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(id.status().message().find("could not use: kitchen"), std::string::npos);
  spec.preference = "";
  spec.step_interval_ms = 20;
  id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  absl::StatusOr<PreferenceAck> ack = stack.manager.SetPreference(*id, "hurry");
  EXPECT_EQ(ack.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(stack.manager.Get(*id)->preference, "");  // unchanged
  ASSERT_TRUE(stack.manager.Stop(*id).ok());
}

TEST(LlmMissionTest, WithoutPromptAndGatewayTheLlmPlannerIsRefused) {
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  auto s = InProcessSimulation(&sc);
  auto m = InProcessMapping(&mc);
  auto g = InProcessGraph(&gc);
  MissionManager manager({s.get(), m.get(), g.get()});
  MissionSpec spec;
  spec.world.seed = 1;
  spec.planner = "llm";
  absl::StatusOr<std::string> id = manager.Start(spec);
  EXPECT_EQ(id.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(id.status().message().find("llm_gateway"), std::string::npos);
}

}  // namespace
}  // namespace helm
