#include "services/mission/llm_planner.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "absl/strings/str_format.h"
#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "services/llm_gateway/testing/fake_openai_server.h"
#include "services/mission/environment.h"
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
  spec.step_interval_ms = 30;  // still running when the change comes, on a slow machine too
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (stack.manager.Get(*id)->step < 10 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  absl::StatusOr<PreferenceAck> ack =
      stack.manager.SetPreference(*id, "avoid the corridors; finish the big hall first");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_NE(ack->understood.find("language model"), std::string::npos) << ack->understood;
  // The rule compiler names no region in these words: the reply says the model reads them alone.
  EXPECT_NE(ack->understood.find("could not use the words"), std::string::npos) << ack->understood;
  EXPECT_EQ(stack.manager.SetPreference(*id, "  ").status().code(),
            absl::StatusCode::kInvalidArgument);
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
  // The figures-only report (the progress records on disk) has the counts, not the exchanges.
  absl::StatusOr<MissionReport> figures = stack.manager.Report(*id, /*picture=*/false);
  ASSERT_TRUE(figures.ok());
  EXPECT_TRUE(figures->llm_steps.empty());
  EXPECT_TRUE(figures->png.empty());
  EXPECT_EQ(figures->llm_calls, r->llm_calls);
  EXPECT_GT(figures->llm_calls, 0);
}

// Waits (up to 30 s) until mission `id` has made `step` decisions.
void WaitForStep(MissionManager& manager, const std::string& id, int step) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (manager.Get(id)->step < step && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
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
  WaitForStep(stack.manager, *id, 10);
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

// The coverage of the right half of `world` (its ground-truth free cells there that the belief
// knows) after each step of `trajectory`, replayed in the protocol's environment.
std::vector<double> RightHalfCoverage(const World& world, const std::vector<Point2>& trajectory) {
  const Grid& gt = world.ground_truth;
  const MapBounds b = BoundsOf(gt);
  const double mid = (b.x0 + b.x1) / 2;
  std::vector<size_t> cells;
  for (int r = 0; r < gt.height(); ++r) {
    for (int c = 0; c < gt.width(); ++c) {
      if (gt.at(c, r) == kFree && gt.WorldOf(c, r).x > mid) cells.push_back(r * gt.width() + c);
    }
  }
  ExplorationEnv env(world);
  std::vector<double> out;
  auto measure = [&]() {
    int known = 0;
    for (size_t k : cells) known += env.belief().grid().cells()[k] != kUnknown;
    out.push_back(static_cast<double>(known) / cells.size());
  };
  measure();
  for (size_t i = 1; i < trajectory.size(); ++i) {
    EXPECT_TRUE(env.MoveTo(trajectory[i]).ok()) << "step " << i;
    measure();
  }
  return out;
}

// The paper's turn: a mission told "bottom-left" and switched to "bottom-right" at step 15 turns
// right — the right half's coverage grows faster in the 15 steps after the switch than in the
// steps before it.
TEST(CompiledMissionTest, SwitchingFromBottomLeftToBottomRightAtStep15TurnsTheRobot) {
  HELM_REQUIRE_SHARED(shared);
  for (const char* map : {"1.png", "106.png", "14.png"}) {
    SCOPED_TRACE(map);
    const std::string path = (*shared / "maps" / "dare_train" / map).string();
    absl::StatusOr<World> world = LoadDareMap(path);
    ASSERT_TRUE(world.ok()) << world.status();
    // The switch is made when step 15's event arrives, on the mission's thread between two
    // decisions: it applies from step 16 however fast or slow the machine is.
    MissionManager* manager = nullptr;
    std::optional<absl::StatusOr<PreferenceAck>> ack;
    test_support::LocalStack stack({.on_event = [&](const std::string& id, const MissionEvent& e) {
      if (e.kind == MissionEvent::Kind::kStep && e.step == 15 && !ack) {
        ack = manager->SetPreference(id, "explore the bottom-right corner first");
      }
    }});
    manager = &stack.manager;
    MissionSpec spec;
    spec.world.map_path = path;
    spec.planner = "compiled";
    spec.preference = "explore the bottom-left corner first";
    absl::StatusOr<std::string> id = stack.manager.Start(spec);
    ASSERT_TRUE(id.ok()) << id.status();
    ASSERT_TRUE(stack.manager.WaitUntilEnded(*id, 300000));
    ASSERT_TRUE(ack.has_value()) << "the mission ended before step 15";
    ASSERT_TRUE(ack->ok()) << ack->status();
    absl::StatusOr<MissionReport> report = stack.manager.Report(*id);
    ASSERT_TRUE(report.ok()) << report.status();
    const int s = (*ack)->applies_from_step;
    ASSERT_EQ(s, 16);
    ASSERT_GT(report->trajectory.size(), static_cast<size_t>(s + 15));
    const std::vector<double> cov = RightHalfCoverage(*world, report->trajectory);
    const double before = (cov[s] - cov[0]) / s;
    const double after = (cov[s + 15] - cov[s]) / 15;
    EXPECT_GT(after, before) << absl::StrFormat(
        "right-half coverage per step: %.4f before the switch at step %d, %.4f in the 15 after",
        before, s, after);
    std::cout << absl::StrFormat(
        "%s: right half %.3f at start, %.3f at the switch (step %d), "
        "%.3f 15 steps later\n",
        map, cov[0], cov[s], s, cov[s + 15]);
  }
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

// A model's JSON answer naming one extent corner as the only stage.
std::string CornerAnswer(const std::string& name, double x0, double y0) {
  return absl::StrFormat(
      R"({"stages": [{"regions": [{"name": "%s", "shape": "box", "frame": "extent", "x0": %g,
          "y0": %g, "x1": %g, "y1": %g}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})",
      name, x0, y0, x0 + 0.5, y0 + 0.5);
}

LlmGatewayOptions OpenAiGateway(const test_support::FakeOpenAiServer& server) {
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = server.base_url();
  o.openai.model = "fake-model";
  o.openai.retries = 0;
  o.openai.timeout_ms = 5000;
  return o;
}

const MissionEvent* FirstOf(const std::vector<MissionEvent>& events, MissionEvent::Kind kind) {
  for (const MissionEvent& e : events) {
    if (e.kind == kind) return &e;
  }
  return nullptr;
}

TEST(CompiledMissionTest, TheGatewaysModelCompilesThePreference) {
  // A model stand-in: the kitchen is in the bottom-right corner, the sunny side top-left.
  test_support::FakeOpenAiServer server([](const test_support::FakeOpenAiServer::Request& r) {
    const nlohmann::json body = nlohmann::json::parse(r.body);
    if (body["messages"].back()["content"] == "start where the kitchen is") {
      return test_support::Completion(CornerAnswer("bottom-right corner", 0.5, 0));
    }
    return test_support::Completion(CornerAnswer("top-left corner", 0, 0.5));
  });
  test_support::LocalStack stack({}, OpenAiGateway(server));
  MissionSpec spec;
  spec.world.seed = 3;
  spec.planner = "compiled";
  spec.preference = "start where the kitchen is";  // words the rule compiler cannot use
  spec.step_interval_ms = 10;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  WaitForStep(stack.manager, *id, 8);
  absl::StatusOr<PreferenceAck> ack = stack.manager.SetPreference(*id, "now the sunny side");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(ack->source, "llm");
  EXPECT_FALSE(ack->fallback);
  EXPECT_EQ(ack->understood, "first the top-left corner");
  ASSERT_TRUE(ack->structured);
  EXPECT_EQ(ack->structured->stages[0].regions[0].y0, 0.5);
  ASSERT_TRUE(stack.manager.WaitUntilEnded(*id, 120000));
  EXPECT_EQ(server.requests().size(), 2u);

  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = stack.manager.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  const MissionEvent* started = FirstOf(*events, MissionEvent::Kind::kStarted);
  ASSERT_TRUE(started && started->preference);
  EXPECT_EQ(started->preference->source, "llm");
  EXPECT_EQ(started->preference->understood, "first the bottom-right corner");
  EXPECT_EQ(started->preference->applies_from_step, 1);
  const MissionEvent* changed = FirstOf(*events, MissionEvent::Kind::kPreferenceChanged);
  ASSERT_TRUE(changed && changed->preference);
  EXPECT_EQ(changed->preference->source, "llm");
  EXPECT_EQ(changed->preference->text, "now the sunny side");
  EXPECT_EQ(changed->preference->understood, "first the top-left corner");
  EXPECT_EQ(changed->preference->applies_from_step, ack->applies_from_step);
  // The graph's planner followed the model's regions: the corner before the change, the other
  // one after it.
  int before = 0, after = 0;
  for (const MissionEvent& e : *events) {
    if (e.kind != MissionEvent::Kind::kStep) continue;
    const bool br = e.decision.reasoning.find("(bottom-right corner)") != std::string::npos;
    const bool tl = e.decision.reasoning.find("(top-left corner)") != std::string::npos;
    if (e.step < ack->applies_from_step) {
      before += br;
      EXPECT_FALSE(tl) << "step " << e.step;
    } else {
      after += tl;
      EXPECT_FALSE(br) << "step " << e.step;
    }
  }
  EXPECT_GT(before, 0);
  EXPECT_GT(after, 0);
}

TEST(CompiledMissionTest, AnUnusableAnswerFallsBackToTheRulesAndTheEventsSaySo) {
  test_support::FakeOpenAiServer server(
      {test_support::Completion("The robot should go south-east, I think.")});
  test_support::LocalStack stack({}, OpenAiGateway(server));
  MissionSpec spec;
  spec.world.seed = 3;
  spec.planner = "compiled";
  spec.preference = "explore the bottom-right corner first";
  spec.step_interval_ms = 20;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  // Once it has started (a change before that is the preference STARTED names).
  for (int i = 0; i < 3000 && stack.manager.Get(*id)->state == MissionState::kStarting; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  absl::StatusOr<PreferenceAck> ack =
      stack.manager.SetPreference(*id, "now the top-left corner first");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(ack->source, "rules");
  EXPECT_TRUE(ack->fallback);
  EXPECT_EQ(ack->fallback_reason.rfind("the answer is not JSON", 0), 0u) << ack->fallback_reason;
  EXPECT_EQ(ack->understood, "first the top-left corner");
  ASSERT_TRUE(stack.manager.Stop(*id).ok());
  ASSERT_TRUE(stack.manager.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(server.requests().size(), 2u);

  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = stack.manager.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  const MissionEvent* started = FirstOf(*events, MissionEvent::Kind::kStarted);
  ASSERT_TRUE(started && started->preference);
  EXPECT_EQ(started->preference->source, "rules");
  EXPECT_TRUE(started->preference->fallback);
  EXPECT_NE(started->preference->fallback_reason.find("not JSON"), std::string::npos);
  EXPECT_EQ(started->preference->understood, "first the bottom-right corner");
  const MissionEvent* changed = FirstOf(*events, MissionEvent::Kind::kPreferenceChanged);
  ASSERT_TRUE(changed && changed->preference);
  EXPECT_EQ(changed->preference->source, "rules");
  EXPECT_TRUE(changed->preference->fallback);
  EXPECT_EQ(changed->preference->fallback_reason, ack->fallback_reason);
}

// An llm port whose gateway cannot be reached.
class UnreachableLlm final : public LlmPort {
 public:
  absl::StatusOr<DecideOutput> Decide(const DecideInput&, CallCancel*) override { return Down(); }
  absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string&) override {
    ++compiles;
    return Down();
  }
  static absl::Status Down() {
    return absl::UnavailableError("llm_gateway.CompilePreference: failed to connect");
  }
  int compiles = 0;
};

TEST(CompiledMissionTest, AnUnreachableGatewayLeavesTheRulesToTheMission) {
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  auto s = InProcessSimulation(&sc);
  auto m = InProcessMapping(&mc);
  auto g = InProcessGraph(&gc);
  UnreachableLlm llm;
  MissionManager manager({s.get(), m.get(), g.get(), nullptr, &llm});
  MissionSpec spec;
  spec.world.seed = 2;
  spec.planner = "compiled";
  spec.preference = "the left half first";
  spec.step_interval_ms = 20;
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  absl::StatusOr<PreferenceAck> ack = manager.SetPreference(*id, "hurry");
  EXPECT_EQ(ack.status().code(), absl::StatusCode::kInvalidArgument);  // the rules refuse it
  EXPECT_NE(ack.status().message().find("could not use: hurry"), std::string::npos);
  ack = manager.SetPreference(*id, "avoid the right half");
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(ack->source, "rules");
  EXPECT_TRUE(ack->fallback);
  EXPECT_EQ(ack->fallback_reason,
            "the llm gateway could not compile it: UNAVAILABLE: llm_gateway.CompilePreference: "
            "failed to connect");
  EXPECT_EQ(ack->understood, "stay out of the right half");
  EXPECT_EQ(llm.compiles, 3);
  ASSERT_TRUE(manager.Stop(*id).ok());
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 60000));
  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = manager.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  const MissionEvent* started = FirstOf(*events, MissionEvent::Kind::kStarted);
  ASSERT_TRUE(started && started->preference);
  EXPECT_EQ(started->preference->source, "rules");
  EXPECT_TRUE(started->preference->fallback);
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
