#include "services/llm_gateway/llm_core.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(LlmGatewayTest, LocalReasonerPicksUtilityPerMetre) {
  absl::StatusOr<LlmGateway> g = LlmGateway::Create("");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->backend(), "local");
  DecideInput in;
  in.robot = {0, 0};
  in.candidates = {{{4, 0}, 10, 4.0, false}, {{0, 8}, 12, 8.0, false}, {{-4, 0}, 30, 4.0, true}};
  absl::StatusOr<DecideOutput> d = g->Decide(in);
  ASSERT_TRUE(d.ok());
  // 30/4 halved for the revisit = 3.75 > 10/4 = 2.5 > 12/8 = 1.5.
  EXPECT_EQ(d->choice, (Point2{-4, 0}));
  EXPECT_NE(d->raw_answer.find("[-4.0, 0.0]"), std::string::npos) << d->raw_answer;
  EXPECT_NE(d->reasoning.find("(0.0, 8.0) to the north has utility 12 at 8.00 m"),
            std::string::npos)
      << d->reasoning;
  EXPECT_NE(d->reasoning.find("(-4.0, 0.0) to the west"), std::string::npos);
  EXPECT_FALSE(d->fallback);
  EXPECT_EQ(d->backend, "local");
  in.candidates[2].utility = 6;  // 6/4/2 = 0.75 now loses
  EXPECT_EQ(g->Decide(in)->choice, (Point2{4, 0}));
}

TEST(LlmGatewayTest, MalformedCandidatesAreInvalidArgumentNamingTheCandidate) {
  absl::StatusOr<LlmGateway> g = LlmGateway::Create("local");
  ASSERT_TRUE(g.ok());
  DecideInput in;
  in.candidates = {{{4, 0}, 10, 4.0, false}, {{0, 8}, -12, 8.0, false}};
  absl::StatusOr<DecideOutput> d = g->Decide(in);
  EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("candidates[1]"), std::string::npos) << d.status();
  in.candidates[1].utility = 12;
  in.candidates[1].distance_m = std::nan("");
  EXPECT_EQ(g->Decide(in).status().code(), absl::StatusCode::kInvalidArgument);
  in.candidates[1].distance_m = 8.0;
  in.candidates[1].position.x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(g->Decide(in).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LlmGatewayTest, TheLocalReasonerAlwaysChoosesACandidate) {
  // Called directly (in-process) with candidates worth nothing, it still names one of them.
  DecideInput in;
  in.candidates = {{{4, 0}, 0, 4.0, true}, {{0, 8}, 0, 8.0, true}};
  const DecideOutput d = LocalDecide(in);
  EXPECT_TRUE(d.choice == (Point2{4, 0}) || d.choice == (Point2{0, 8}));
}

// A box in world metres, as the llm planner resolves a named region for the map's bounds.
PreferenceRegion Box(const std::string& name, double x0, double y0, double x1, double y1) {
  PreferenceRegion r;
  r.name = name;
  r.frame = PreferenceRegion::Frame::kWorld;
  r.x0 = x0;
  r.y0 = y0;
  r.x1 = x1;
  r.y1 = y1;
  return r;
}

StructuredPreference Stage(const PreferenceRegion& r) {
  StructuredPreference p;
  p.text = "explore the " + r.name + " first";
  p.stages.push_back({{r}});
  return p;
}

// Robot at (0, 0): A (4, 0) has a little more utility per metre than B (-4, 0); the graph also
// holds C (-8, 0) behind B.
DecideInput TwoCandidates() {
  DecideInput in;
  in.robot = {0, 0};
  in.candidates = {{{4, 0}, 10, 4.0, false}, {{-4, 0}, 8, 4.0, false}};
  in.nodes = {
      {0, {0, 0}, 0, true}, {1, {4, 0}, 10, false}, {2, {-4, 0}, 8, false}, {3, {-8, 0}, 6, false}};
  return in;
}

TEST(LocalReasonerTest, PicksTheCandidateInThePreferredRegionOverASlightlyBetterOne) {
  DecideInput in = TwoCandidates();
  const DecideOutput plain = LocalDecide(in);
  EXPECT_EQ(plain.choice, (Point2{4, 0}));
  in.preference = "explore the bottom-left corner first";
  in.preference_regions = Stage(Box("bottom-left corner", -40, -30, -2, 20));
  const DecideOutput d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{-4, 0}));
  EXPECT_NE(d.reasoning.find("(-4.0, 0.0) to the west has utility 8 at 4.00 m, in the bottom-left "
                             "corner;"),
            std::string::npos)
      << d.reasoning;
  EXPECT_NE(d.reasoning.find("Serving stage 1 of 1 (bottom-left corner): (-4.0, 0.0) offers the "
                             "most unexplored frontier per metre in or near it"),
            std::string::npos)
      << d.reasoning;
  EXPECT_NE(d.raw_answer.find("[-4.0, 0.0]"), std::string::npos);
  // Much better outside still loses while the region has a candidate with utility in it.
  in.candidates[0].utility = 30;
  EXPECT_EQ(LocalDecide(in).choice, (Point2{-4, 0}));
}

TEST(LocalReasonerTest, WeighsAStagesRegions) {
  // One stage, both sides: A (4, 0) in the east at weight 0.3, B (-4, 0) in the west at 1.
  DecideInput in = TwoCandidates();
  StructuredPreference p;
  p.text = "mostly the west, a bit of the east";
  PreferenceRegion west = Box("left half", -40, -30, 0, 20);
  PreferenceRegion east = Box("right half", 0, -30, 40, 20);
  east.weight = 0.3;
  p.stages.push_back({{west, east}});
  in.preference_regions = p;
  EXPECT_EQ(LocalDecide(in).choice, (Point2{-4, 0})) << "A's 10 counts 3 against B's 8";
  // Much better in the lighter half wins: 30 x 0.3 = 9 > 8.
  in.candidates[0].utility = 30;
  EXPECT_EQ(LocalDecide(in).choice, (Point2{4, 0}));
  // The same weights given as 2 and 0.6 mean the same.
  in.preference_regions->stages[0].regions[0].weight = 2;
  in.preference_regions->stages[0].regions[1].weight = 0.6;
  EXPECT_EQ(LocalDecide(in).choice, (Point2{4, 0}));
  in.candidates[0].utility = 20;  // 6 < 8
  EXPECT_EQ(LocalDecide(in).choice, (Point2{-4, 0}));
}

TEST(LocalReasonerTest, HeadsForAStageNoCandidateIsNearYet) {
  DecideInput in = TwoCandidates();
  in.nodes.push_back({4, {-70, 0}, 5, false});  // utility left in the far region
  in.preference_regions = Stage(Box("left end", -100, -10, -60, 10));
  const DecideOutput d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{-4, 0}));  // towards it, though A has more utility per metre
  EXPECT_NE(d.reasoning.find("Serving stage 1 of 1 (left end): no neighbour is near it yet"),
            std::string::npos)
      << d.reasoning;
  // No utility left in or near it: the stage is done, plain utility per metre decides.
  in.nodes.pop_back();
  const DecideOutput done = LocalDecide(in);
  EXPECT_EQ(done.choice, (Point2{4, 0}));
  EXPECT_NE(done.reasoning.find("No unexplored space is left in or near the preferred regions"),
            std::string::npos)
      << done.reasoning;
}

TEST(LocalReasonerTest, StagesComeInOrder) {
  // Stage 1 far to the east, stage 2 far to the west; A (8, 0) heads east, B (-8, 0) west.
  DecideInput in;
  in.robot = {0, 0};
  in.candidates = {{{8, 0}, 10, 8.0, false}, {{-8, 0}, 3, 8.0, false}};
  in.nodes = {{0, {0, 0}, 0, true},
              {1, {8, 0}, 10, false},
              {2, {-8, 0}, 3, false},
              {3, {40, 0}, 5, false},
              {4, {-40, 0}, 4, false}};
  StructuredPreference p = Stage(Box("right end", 30, -20, 80, 20));
  p.stages.push_back({{Box("left end", -80, -20, -30, 20)}});
  in.preference_regions = p;
  DecideOutput d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{8, 0}));
  EXPECT_NE(d.reasoning.find("Serving stage 1 of 2 (right end): no neighbour is near it yet"),
            std::string::npos)
      << d.reasoning;
  in.nodes[3].utility = 0;  // the right end is explored: stage 2, though A has more utility
  d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{-8, 0}));
  EXPECT_NE(d.reasoning.find("Serving stage 2 of 2 (left end)"), std::string::npos) << d.reasoning;
}

TEST(LocalReasonerTest, AvoidedRegionsComeLast) {
  DecideInput in = TwoCandidates();
  StructuredPreference p;
  p.avoid = {Box("right half", 2, -50, 50, 50)};
  in.preference_regions = p;
  DecideOutput d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{-4, 0}));
  EXPECT_NE(d.reasoning.find("The right half stays avoided."), std::string::npos) << d.reasoning;
  in.candidates.pop_back();  // only the avoided one is left
  d = LocalDecide(in);
  EXPECT_EQ(d.choice, (Point2{4, 0}));
  EXPECT_NE(d.reasoning.find("taken only because no other neighbour is left"), std::string::npos)
      << d.reasoning;
}

TEST(LocalReasonerTest, WithoutRegionsTheWordsDoNotChangeTheChoice) {
  DecideInput in = TwoCandidates();
  const DecideOutput plain = LocalDecide(in);
  in.preference = "explore the kitchen";  // nothing the compiler could use: no regions
  const DecideOutput words = LocalDecide(in);
  EXPECT_EQ(words.choice, plain.choice);
  EXPECT_EQ(words.reasoning.substr(0, plain.reasoning.size()), plain.reasoning);
  EXPECT_NE(words.reasoning.find("found none it can steer by"), std::string::npos);
  // Without a preference nothing in the answer mentions one.
  EXPECT_EQ(plain.reasoning.find("prefer"), std::string::npos) << plain.reasoning;
  in.preference.clear();
  in.nodes.clear();  // the graph alone changes nothing either
  EXPECT_EQ(LocalDecide(in).raw_answer, plain.raw_answer);
}

TEST(LlmGatewayTest, ValidatesInput) {
  absl::StatusOr<LlmGateway> g = LlmGateway::Create("local");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->Decide({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g->Complete({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g->Complete({{"user", "hi"}}).status().code(), absl::StatusCode::kFailedPrecondition);
  // What goes to an endpoint is checked before the backend is looked at.
  EXPECT_EQ(g->Complete({{"hacker", "hi"}}).status().message(),
            "messages[0].role: 'hacker' is none of system, developer, user, assistant");
  EXPECT_EQ(g->Complete({{"", "hi"}}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g->Complete(std::vector<ChatTurn>(300, {"user", "hi"})).status().message(),
            "messages: 300; at most 256");
  EXPECT_EQ(g->Complete({{"user", std::string(2 << 20, 'x')}}).status().message(),
            "messages: 2097152 bytes of content; at most 1048576");
  absl::StatusOr<LlmGateway> bad = LlmGateway::Create("gpt-9");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("local"), std::string::npos);
}

}  // namespace
}  // namespace helm
