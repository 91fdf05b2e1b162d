#include "services/prompt/prompt_core.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

PromptComposer LoadComposer(int budget = kDefaultTokenBudget) {
  absl::StatusOr<PromptComposer> c = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR, budget);
  EXPECT_TRUE(c.ok()) << c.status();
  return std::move(*c);
}

TEST(PromptTemplateTest, ChecksPlaceholdersAtLoad) {
  absl::StatusOr<PromptTemplate> t =
      PromptTemplate::Parse("at {robot_x} {robot_z}", "t.txt", {"robot_x", "robot_y"});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(t.status().message().find("{robot_z}"), std::string::npos) << t.status();
  EXPECT_NE(t.status().message().find("t.txt"), std::string::npos);
  EXPECT_FALSE(PromptTemplate::Parse("open {robot_x", "t", {"robot_x"}).ok());
  EXPECT_FALSE(PromptTemplate::Parse("stray } here", "t", {}).ok());
  absl::StatusOr<PromptTemplate> ok = PromptTemplate::Parse("{{json}} at {a}", "t", {"a"});
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->Render({{"a", "1"}}), "{json} at 1");
  EXPECT_EQ(PromptTemplate::Load("/nonexistent/x.txt", {}).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(PromptComposerTest, DescribesTheGraphAndListsNeighboursAsCandidates) {
  const PromptComposer composer = LoadComposer();
  PromptInput in;
  in.robot = {0, 0};
  in.nodes = {{10, {0, 0}, 0, true}, {11, {4, 0}, 5, false}, {12, {8, 0}, 3, false}};
  in.edges = {{10, 11, 4.0}, {11, 12, 4.0}};
  in.preference = "explore the left half first";
  in.path_history = {{0, 0}};
  in.explored_ratio = 0.25;
  in.step = 3;
  absl::StatusOr<ComposedPrompt> p = composer.Compose(in);
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->candidates.size(), 1u);
  EXPECT_EQ(p->candidates[0].position, (Point2{4, 0}));
  EXPECT_DOUBLE_EQ(p->candidates[0].distance_m, 4.0);
  ASSERT_EQ(p->messages.size(), 2u);
  const std::string& user = p->messages[1].content;
  EXPECT_NE(user.find("Currently, a robot is at coordinates (0.0, 0.0)."), std::string::npos);
  EXPECT_NE(user.find("node 2: Coordinates: (8.0, 0.0), utility: 3, visited: no, distance: 8.00 m"),
            std::string::npos)
      << user;
  EXPECT_NE(user.find("(node 1, node 2), length: 4.00 m"), std::string::npos);
  EXPECT_NE(user.find("explore the left half first"), std::string::npos);
  EXPECT_NE(user.find("25.0% of the free area"), std::string::npos);
  EXPECT_NE(user.find("Step 3"), std::string::npos);
  EXPECT_TRUE(p->trimmed.empty());
  EXPECT_EQ(p->token_estimate,
            EstimateTokens(p->messages[0].content) + EstimateTokens(p->messages[1].content));
}

TEST(PromptTemplateTest, TheQuestionerMayNameWhatWasUnderstood) {
  const std::set<std::string>& q = PromptComposer::QuestionerPlaceholders();
  EXPECT_TRUE(
      PromptTemplate::Parse("Preference:\n{preference}{preference_understood}\n", "q", q).ok());
  absl::StatusOr<PromptTemplate> typo =
      PromptTemplate::Parse("{preference}{preference_understod}", "q.txt", q);
  ASSERT_EQ(typo.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(typo.status().message().find("{preference_understood}"), std::string::npos)
      << typo.status();  // the known ones are listed
  // The shipped template uses it.
  absl::StatusOr<PromptTemplate> shipped =
      PromptTemplate::Load(std::string(HELM_TEMPLATE_DIR) + "/task_questioner.txt", q);
  ASSERT_TRUE(shipped.ok()) << shipped.status();
  EXPECT_EQ(shipped->placeholders().count("preference_understood"), 1u);
}

PromptInput SmallGraph() {
  PromptInput in;
  in.robot = {0, 0};
  in.nodes = {{10, {0, 0}, 0, true}, {11, {4, 0}, 5, false}};
  in.edges = {{10, 11, 4.0}};
  return in;
}

TEST(PromptComposerTest, TheUnderstoodRegionsFollowTheWordsInMetres) {
  const PromptComposer composer = LoadComposer();
  PromptInput in = SmallGraph();
  in.preference = "explore the bottom-left corner first, avoid within 5 m of (30, 30)";
  absl::StatusOr<StructuredPreference> compiled = CompilePreference(in.preference);
  ASSERT_TRUE(compiled.ok()) << compiled.status();
  in.preference_regions = InWorldFrame(*compiled, {-40, -30, 60, 70});
  absl::StatusOr<ComposedPrompt> p = composer.Compose(in);
  ASSERT_TRUE(p.ok()) << p.status();
  const std::string& user = p->messages[1].content;
  EXPECT_NE(user.find("Preference:\n" + in.preference +
                      "\nUnderstood as (x to the right, y up, metres): stage 1 [bottom-left "
                      "corner: x -40.0 to 10.0 m, y -30.0 to 20.0 m]; avoid [within 5 m of (30, "
                      "30): centre (30.0, 30.0), radius 5.0 m]\n\nIntermediate memory:"),
            std::string::npos)
      << user;
}

TEST(PromptComposerTest, WithoutAnUnderstoodPreferenceNothingIsAdded) {
  const PromptComposer composer = LoadComposer();
  PromptInput in = SmallGraph();
  absl::StatusOr<ComposedPrompt> none = composer.Compose(in);
  ASSERT_TRUE(none.ok());
  EXPECT_NE(none->messages[1].content.find(
                "Preference:\nNone: explore efficiently.\n\nIntermediate memory:"),
            std::string::npos)
      << none->messages[1].content;
  EXPECT_EQ(none->messages[1].content.find("Understood"), std::string::npos);
  // Words alone (the compiler found nothing, or the caller sent no regions): the words only.
  in.preference = "explore the kitchen";
  absl::StatusOr<ComposedPrompt> words = composer.Compose(in);
  ASSERT_TRUE(words.ok());
  EXPECT_NE(
      words->messages[1].content.find("Preference:\nexplore the kitchen\n\nIntermediate memory:"),
      std::string::npos);
  // The same prompt as without a preference, but for the words.
  std::string expected = none->messages[1].content;
  expected.replace(expected.find("None: explore efficiently."), 26, in.preference);
  EXPECT_EQ(words->messages[1].content, expected);
}

TEST(PromptComposerTest, ATemplateWithoutWhatTheModelNeedsIsRefusedAtLoad) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / absl::StrFormat("helm_tpl_%d", ::getpid());
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::filesystem::path(HELM_TEMPLATE_DIR) / "graph_describer.txt",
                             dir / "graph_describer.txt");
  std::ofstream(dir / "task_questioner.txt") << "Pick one: {candidates}\n";
  absl::StatusOr<PromptComposer> c = PromptComposer::FromDirectory(dir.string());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("task_questioner.txt' has no {graph_description}"),
            std::string::npos)
      << c.status();
  std::ofstream(dir / "task_questioner.txt", std::ios::trunc) << "";
  EXPECT_EQ(PromptComposer::FromDirectory(dir.string()).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::filesystem::remove_all(dir);
}

TEST(PromptComposerTest, RejectsMalformedGraphs) {
  const PromptComposer composer = LoadComposer();
  PromptInput in;
  in.robot = {1, 1};
  in.nodes = {{0, {0, 0}, 0, false}};
  EXPECT_EQ(composer.Compose(in).status().code(), absl::StatusCode::kInvalidArgument);
  in.robot = {0, 0};
  in.edges = {{0, 7, 4.0}};
  EXPECT_EQ(composer.Compose(in).status().message(), "edges[0]: node 7 is not one of the nodes");
  in.nodes.push_back({1, {4, 0}, 3, false});
  in.edges = {{0, 1, std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(composer.Compose(in).status().message(),
            "edges[0].length_m: inf is not a finite length >= 0");
  in.edges = {{0, 1, std::nan("")}};
  EXPECT_EQ(composer.Compose(in).status().code(), absl::StatusCode::kInvalidArgument);
  in.edges = {{1, 1, 0.0}};
  EXPECT_EQ(composer.Compose(in).status().message(), "edges[0]: joins node 1 to itself");
  in.edges = {{0, 1, 4.0}};
  EXPECT_TRUE(composer.Compose(in).ok());
}

TEST(PromptComposerTest, TrimsFarNodesToTheBudgetAndSaysSo) {
  const PromptComposer composer = LoadComposer();
  PromptInput in;
  in.robot = {0, 0};
  for (int i = 0; i < 300; ++i) {
    in.nodes.push_back({i, {4.0 * i, 0}, i % 7 == 0 ? 0 : 3 + i % 5, false});
    if (i > 0) in.edges.push_back({i - 1, i, 4.0});
  }
  in.token_budget = 1200;
  absl::StatusOr<ComposedPrompt> p = composer.Compose(in);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_LE(p->token_estimate, 1200);
  EXPECT_NE(p->trimmed.find("of 300 nodes"), std::string::npos) << p->trimmed;
  ASSERT_EQ(p->candidates.size(), 1u);  // the neighbour is never trimmed
  EXPECT_NE(p->messages[1].content.find("Coordinates: (4.0, 0.0)"), std::string::npos);
  EXPECT_EQ(p->messages[1].content.find("Coordinates: (1196.0, 0.0)"), std::string::npos);
}

TEST(PromptComposerTest, AStarOfNeighboursAndALongHistoryStillFitTheBudget) {
  // The robot in the middle of 60 kept nodes, every pair linked (an open hall), after 400 moves:
  // even with no node left to drop, edges, old poses and the weakest candidates go.
  const PromptComposer composer = LoadComposer();
  PromptInput in;
  in.robot = {0, 0};
  in.nodes.push_back({0, {0, 0}, 0, true});
  for (int i = 1; i <= 60; ++i) in.nodes.push_back({i, {4.0 * i, 4.0 * (i % 5)}, i % 9 + 1, false});
  for (int a = 0; a <= 60; ++a) {
    for (int b = a + 1; b <= 60; ++b) in.edges.push_back({a, b, 4.0 * (b - a)});
  }
  for (int i = 0; i < 400; ++i) in.path_history.push_back({4.0 * (i % 20), 4.0 * (i / 20)});
  in.token_budget = 1500;
  absl::StatusOr<ComposedPrompt> p = composer.Compose(in);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_LE(p->token_estimate, 1500) << p->trimmed;
  EXPECT_NE(p->trimmed.find("edges away from the robot"), std::string::npos) << p->trimmed;
  EXPECT_NE(p->trimmed.find("oldest poses"), std::string::npos) << p->trimmed;
  EXPECT_NE(p->trimmed.find("candidates"), std::string::npos) << p->trimmed;
  ASSERT_GE(p->candidates.size(), 1u);
  EXPECT_LT(p->candidates.size(), 60u);
  // Every candidate left is listed in the prompt, and the best per metre is among them.
  for (const PromptCandidate& c : p->candidates) {
    EXPECT_NE(p->messages[1].content.find(
                  absl::StrFormat("- (%.1f, %.1f): utility", c.position.x, c.position.y)),
              std::string::npos);
  }
  EXPECT_NE(p->messages[1].content.find("earlier poses"), std::string::npos);
}

}  // namespace
}  // namespace helm
