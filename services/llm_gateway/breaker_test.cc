#include "services/llm_gateway/breaker.h"

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(EndpointBreakerTest, OpensAfterFailuresInARowAndClosesOnAnAnswer) {
  auto t = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  EndpointBreaker b(3, std::chrono::seconds(30), [&] { return t; });
  EXPECT_FALSE(b.Refusal());
  EXPECT_FALSE(b.Failed("refused"));
  EXPECT_FALSE(b.Failed("refused"));
  EXPECT_FALSE(b.Answered());  // not in a row any more (and it was not open)
  EXPECT_FALSE(b.Failed("refused"));
  EXPECT_FALSE(b.Failed("refused"));
  EXPECT_FALSE(b.Refusal());
  EXPECT_TRUE(b.Failed("no reply within timeout_ms (60000 ms)"));  // the third in a row
  ASSERT_TRUE(b.Refusal());
  EXPECT_EQ(
      *b.Refusal(),
      "the endpoint failed 3 calls in a row (last: no reply within timeout_ms (60000 ms)); it "
      "is not asked again for another 30 s (breaker_cooldown_ms)");
  t += std::chrono::seconds(29);
  EXPECT_TRUE(b.Refusal());
  t += std::chrono::seconds(1);
  EXPECT_FALSE(b.Refusal());         // cooled down: the next call tries
  EXPECT_TRUE(b.Failed("refused"));  // and fails: open again
  EXPECT_TRUE(b.Refusal());
  t += std::chrono::seconds(31);
  EXPECT_FALSE(b.Refusal());
  EXPECT_TRUE(b.Answered());  // it closed (logged once)
  EXPECT_FALSE(b.Answered());
  EXPECT_FALSE(b.Refusal());
  EXPECT_EQ(b.failures_in_a_row(), 0);
}

TEST(EndpointBreakerTest, ZeroFailuresNeverOpens) {
  EndpointBreaker b(0, std::chrono::seconds(30));
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(b.Failed("refused"));
  EXPECT_FALSE(b.Refusal());
}

}  // namespace
}  // namespace helm
