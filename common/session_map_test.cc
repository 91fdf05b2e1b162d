#include "common/session_map.h"

#include <thread>

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(SessionMapTest, HoldsAtMostMaxSessions) {
  SessionMap<int> m("world", "SimulationService.CreateWorld");
  m.set_limits({.max_sessions = 2, .idle_ms = 0});
  ASSERT_TRUE(m.Insert("a", 1).ok());
  ASSERT_TRUE(m.Insert("b", 2).ok());
  const absl::Status s = m.Insert("c", 3);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_NE(s.message().find("max_sessions"), std::string::npos) << s;
  EXPECT_TRUE(m.Erase("a"));
  EXPECT_TRUE(m.Insert("c", 3).ok());
}

// A session no call used for idle_ms is dropped when another is made (a killed client's stayed
// for the life of the process); one in use is kept, and the entry a call holds stays valid.
TEST(SessionMapTest, DropsSessionsLeftIdle) {
  SessionMap<int> m("map", "MappingService.CreateMap");
  m.set_limits({.max_sessions = 10, .idle_ms = 200});
  ASSERT_TRUE(m.Insert("left", 1).ok());
  ASSERT_TRUE(m.Insert("used", 2).ok());
  absl::StatusOr<std::shared_ptr<SessionMap<int>::Entry>> held = m.Find("left");
  ASSERT_TRUE(held.ok());
  for (int i = 0; i < 6; ++i) {  // 300 ms: "used" is used every 50 ms, "left" not at all
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(m.Find("used").ok());
  }
  ASSERT_TRUE(m.Insert("new", 3).ok());
  EXPECT_EQ(m.Find("left").status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(m.Find("used").ok());
  EXPECT_EQ((*held)->value, 1);  // the caller's entry is still its own
  EXPECT_EQ(m.size(), 2u);
}

}  // namespace
}  // namespace helm
