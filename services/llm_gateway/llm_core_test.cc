#include "services/llm_gateway/llm_core.h"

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

TEST(LlmGatewayTest, ValidatesInput) {
  absl::StatusOr<LlmGateway> g = LlmGateway::Create("local");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->Decide({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g->Complete({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g->Complete({{"user", "hi"}}).status().code(), absl::StatusCode::kFailedPrecondition);
  absl::StatusOr<LlmGateway> bad = LlmGateway::Create("gpt-9");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("local"), std::string::npos);
}

}  // namespace
}  // namespace helm
