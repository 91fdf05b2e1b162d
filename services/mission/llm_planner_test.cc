#include "services/mission/llm_planner.h"

#include "gtest/gtest.h"
#include "services/mission/episode.h"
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

}  // namespace
}  // namespace helm
