#include "services/llm_gateway/answer.h"

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(AnswerTest, ThinkBlocksAreSplitFromTheAnswer) {
  SplitAnswer s = SplitThink("<think>first</think> Go to [4, 8]. <think> second </think>");
  EXPECT_EQ(s.reasoning, "first\n\nsecond");
  EXPECT_EQ(s.answer, "Go to [4, 8].");
  s = SplitThink("<think>ran out of tokens while thinking (1, 2)");
  EXPECT_EQ(s.reasoning, "ran out of tokens while thinking (1, 2)");
  EXPECT_EQ(s.answer, "");
  EXPECT_EQ(SplitThink("plain [1, 2]").answer, "plain [1, 2]");
}

TEST(AnswerTest, TheLastCoordinatePairOrTheNextKeyIsTheChoice) {
  auto p = ExtractCoordinate(
      "From (0.0, 4.0) I could go to [8, 4] or (12.5, -4); I choose (12.5, -4.0).");
  ASSERT_TRUE(p.has_value());
  EXPECT_DOUBLE_EQ(p->x, 12.5);
  EXPECT_DOUBLE_EQ(p->y, -4.0);
  p = ExtractCoordinate(R"({"next": [16.0, 20.0], "seen": [[1, 2], [3, 4]]})");
  ASSERT_TRUE(p.has_value());
  EXPECT_DOUBLE_EQ(p->x, 16.0);
  EXPECT_DOUBLE_EQ(p->y, 20.0);
  EXPECT_FALSE(ExtractCoordinate("I am not sure where to go.").has_value());
  EXPECT_FALSE(ExtractCoordinate("[1e999, 2]").has_value());  // no throw, no infinity
}

TEST(AnswerTest, NumbersAndSpacingOfEveryKindAreRead) {
  EXPECT_EQ(ExtractCoordinate("go to [ .5 ,\n\t-3. ]"), (Point2{0.5, -3.0}));
  EXPECT_EQ(ExtractCoordinate("(+1e1, 2E-1)"), (Point2{10, 0.2}));
  EXPECT_EQ(ExtractCoordinate("[1.5e, 2] then [3, 4"), std::nullopt);  // neither is a pair
  EXPECT_EQ(ExtractCoordinate("[[1, 2], [3, 4]]"), (Point2{3, 4}));
  EXPECT_EQ(ExtractCoordinate(R"("next" : [bad], "next": [7, 8], [1, 1])"), (Point2{7, 8}));
  EXPECT_EQ(ExtractCoordinate("[. , 1] (-, 2) [1, 2)"), (Point2{1, 2}));
}

TEST(AnswerTest, AnAnswerOfMegabytesIsReadWithoutRecursion) {
  // Long runs of spaces or digits overflowed std::regex's recursion (the gateway crashed).
  EXPECT_EQ(ExtractCoordinate("[" + std::string(1 << 20, ' ') + "1, 1]"), (Point2{1, 1}));
  EXPECT_EQ(ExtractCoordinate("[" + std::string(1 << 20, '1') + ", 1]"), std::nullopt);  // inf
  EXPECT_EQ(ExtractCoordinate(std::string(1 << 20, '[') + "2, 3]"), (Point2{2, 3}));
  const std::string next = R"({"next": [)" + std::string(1 << 20, ' ') + "4, 5]}";
  EXPECT_EQ(ExtractCoordinate(next), (Point2{4, 5}));
}

TEST(AnswerTest, CandidatesMatchWithinFiveCentimetres) {
  std::vector<PromptCandidate> c(2);
  c[0].position = {4, 8};
  c[1].position = {8, 8};
  EXPECT_EQ(MatchCandidate({4.04, 8.0}, c), 0);
  EXPECT_EQ(MatchCandidate({8.0, 7.97}, c), 1);
  EXPECT_EQ(MatchCandidate({4.1, 8.0}, c), -1);
}

}  // namespace
}  // namespace helm
