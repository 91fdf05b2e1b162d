#include "services/mission/mission_manager.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/mission/episode.h"
#include "services/mission/testing/local_stack.h"

namespace helm {
namespace {

// In-process ports with a switch that makes the mapping port unreachable for a while.
class FlakyMapping final : public MappingPort {
 public:
  explicit FlakyMapping(MappingCore* core) : inner_(InProcessMapping(core)) {}
  absl::Status CreateMap(const std::string& s, const std::string& b, int w, int h, double x,
                         double y, const Grid* initial) override {
    NoteMissionThread();
    return inner_->CreateMap(s, b, w, h, x, y, initial);
  }
  absl::StatusOr<MapCounts> Integrate(const std::string& s, const std::vector<Scan>& scans,
                                      BeliefDelta* changes, uint64_t seq) override {
    if (down_calls > 0) {
      --down_calls;
      return absl::UnavailableError("connection refused (test)");
    }
    for (const Scan& scan : scans) ++(scan.ray_aims.empty() ? scans_without_rays : scans_with_rays);
    return inner_->Integrate(s, scans, changes, seq);
  }
  absl::StatusOr<Grid> Belief(const std::string& s) override {
    if (hold_final_belief) {
      std::unique_lock<std::mutex> l(mu_);
      if (std::this_thread::get_id() == mission_thread_) {
        // The mission's second belief is the final one (the first starts the graph): it waits
        // (at most a second) for a belief asked for by someone else.
        if (++mission_beliefs_ == 2) {
          cv_.wait_for(l, std::chrono::seconds(1), [&] { return other_beliefs_ > 0; });
        }
      } else {
        // Someone else's (a report's) belief arrives only after the session was dropped.
        ++other_beliefs_;
        cv_.notify_all();
        cv_.wait_for(l, std::chrono::seconds(5), [&] { return dropped_; });
      }
    }
    return inner_->Belief(s);
  }
  absl::Status DropMap(const std::string& s) override {
    absl::Status st = inner_->DropMap(s);
    std::lock_guard<std::mutex> l(mu_);
    dropped_ = true;
    cv_.notify_all();
    return st;
  }
  // With hold_final_belief: the thread that creates the map is the mission's.
  void NoteMissionThread() {
    std::lock_guard<std::mutex> l(mu_);
    mission_thread_ = std::this_thread::get_id();
  }
  std::atomic<bool> hold_final_belief{false};
  std::atomic<int> down_calls{0};
  std::atomic<int> scans_with_rays{0}, scans_without_rays{0};

 private:
  std::unique_ptr<MappingPort> inner_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::thread::id mission_thread_;
  int mission_beliefs_ = 0, other_beliefs_ = 0;
  bool dropped_ = false;
};

class MissionManagerTest : public ::testing::Test {
 protected:
  MissionManagerTest()
      : sim_(InProcessSimulation(&sim_core_)),
        map_(&map_core_),
        graph_(InProcessGraph(&graph_core_)),
        manager_({sim_.get(), &map_, graph_.get()}, {.retry_ms = 20}) {}

  MissionSpec Spec(uint64_t seed, const std::string& planner) {
    MissionSpec s;
    s.world.seed = seed;
    s.planner = planner;
    s.seed = 3;
    return s;
  }

  // Whether `done` holds within 30 s (polled every 5 ms): generous for a loaded machine, and
  // returns as soon as it holds.
  template <typename F>
  static bool Eventually(F&& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  SimulationCore sim_core_;
  MappingCore map_core_;
  GraphCore graph_core_;
  std::unique_ptr<SimulationPort> sim_;
  FlakyMapping map_;
  std::unique_ptr<GraphPort> graph_;
  MissionManager manager_;
};

TEST_F(MissionManagerTest, MissionSucceedsAndMatchesTheBenchmarkEpisode) {
  absl::StatusOr<std::string> id = manager_.Start(Spec(21, "tare_local"));
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  absl::StatusOr<MissionSnapshot> s = manager_.Get(*id);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->state, MissionState::kSucceeded) << s->message;
  EXPECT_LE(s->remaining_free_cells, 250);

  absl::StatusOr<World> world = GenerateWorld(21);
  ASSERT_TRUE(world.ok());
  auto planner = CreatePlanner("tare_local", {.seed = 3});
  ASSERT_TRUE(planner.ok());
  absl::StatusOr<EpisodeResult> episode =
      RunEpisode(*world, **planner, {.max_moves = 512, .stop_on_coverage = true});
  ASSERT_TRUE(episode.ok());
  absl::StatusOr<MissionReport> report = manager_.Report(*id);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->trajectory.size(), episode->trajectory.size());
  for (size_t i = 0; i < report->trajectory.size(); ++i) {
    ASSERT_EQ(report->trajectory[i], episode->trajectory[i]) << "step " << i;
  }
  EXPECT_DOUBLE_EQ(s->travel_distance, episode->coverage_done->distance);
  ASSERT_TRUE(report->coverage_done_distance.has_value());
  EXPECT_EQ(report->png.substr(1, 3), "PNG");
}

TEST_F(MissionManagerTest, AReportAskedForWhileTheMissionWindsUpHasItsPicture) {
  // Between the final state and the end of the mission, the mission keeps its final belief and
  // drops its sessions. A report asked for then must not ask mapping for a session that is gone
  // by the time the call arrives (it was UNAVAILABLE "belief for the report").
  map_.hold_final_belief = true;
  absl::StatusOr<std::string> id = manager_.Start(Spec(2, "nearest"));
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_TRUE(Eventually([&] { return IsFinal(manager_.Get(*id)->state); }));
  absl::StatusOr<MissionReport> report = manager_.Report(*id);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->status.state, MissionState::kSucceeded);
  EXPECT_EQ(report->png.substr(1, 3), "PNG");
}

TEST_F(MissionManagerTest, APacedMissionKeepsItsPaceAfterAPause) {
  // 200 ms a step; paused for 2 s. Resumed, it takes the next step at once and then one step
  // per 200 ms again: it does not run the ten steps "missed" while paused back to back.
  MissionSpec paced = Spec(2, "nearest");
  paced.step_interval_ms = 200;
  absl::StatusOr<std::string> id = manager_.Start(paced);
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->step >= 1; }));
  ASSERT_TRUE(manager_.Pause(*id).ok());
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->state == MissionState::kPaused; }));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const int paused_at = manager_.Get(*id)->step;
  ASSERT_TRUE(manager_.Resume(*id).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_LE(manager_.Get(*id)->step, paused_at + 2);  // was paused_at + 10 or more
  ASSERT_TRUE(manager_.Stop(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 10000));
}

TEST_F(MissionManagerTest, ACallerWhoGaveUpWhileThePreferenceCompiledGetsNoMission) {
  MissionSpec spec = Spec(2, "compiled");
  spec.preference = "explore the bottom-left corner first";
  absl::StatusOr<std::string> id = manager_.Start(spec, [] { return true; });
  EXPECT_EQ(id.status().code(), absl::StatusCode::kCancelled) << id.status();
  EXPECT_NE(id.status().message().find("no mission was started"), std::string::npos);
  EXPECT_TRUE(manager_.List().empty());
  id = manager_.Start(spec, [] { return false; });
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_EQ(*id, "m-0001");  // the abandoned start took no id
  ASSERT_TRUE(manager_.Stop(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 10000));
}

TEST_F(MissionManagerTest, StopAllStopsTheRunningMissionsAndWaitsForTheirEnd) {
  MissionSpec done_spec = Spec(2, "nearest");
  absl::StatusOr<std::string> done = manager_.Start(done_spec);
  ASSERT_TRUE(done.ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*done, 60000));
  std::vector<std::string> ids;
  for (uint64_t seed : {3, 4, 5}) {
    MissionSpec paced = Spec(seed, "nearest");
    paced.step_interval_ms = 200;
    absl::StatusOr<std::string> id = manager_.Start(paced);
    ASSERT_TRUE(id.ok()) << id.status();
    ids.push_back(*id);
  }
  EXPECT_EQ(manager_.StopAll("stopped: the mission service is shutting down", 30000), 3);
  for (const std::string& id : ids) {
    const MissionSnapshot s = *manager_.Get(id);
    EXPECT_EQ(s.state, MissionState::kStopped);
    EXPECT_EQ(s.message, "stopped: the mission service is shutting down");
    absl::StatusOr<MissionReport> r = manager_.Report(id);  // kept whole, with its picture
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_FALSE(r->png.empty());
  }
  EXPECT_EQ(manager_.Get(*done)->state, MissionState::kSucceeded);  // an ended one is left be
  EXPECT_EQ(manager_.StopAll("again", 1000), 0);
  // Shutting down: no mission starts any more (one started then was stopped "on request" by the
  // destructor after the servers had gone, its watchers never told).
  absl::StatusOr<std::string> late = manager_.Start(Spec(6, "nearest"));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kUnavailable) << late.status();
  EXPECT_NE(late.status().message().find("shutting down"), std::string::npos) << late.status();
}

// A nearest-planner mission on dungeon `seed`, `max_moves` long, run to its end; its id.
std::string RunToEnd(test_support::LocalStack& stack, uint64_t seed, int max_moves) {
  MissionSpec spec;
  spec.world.seed = seed;
  spec.planner = "nearest";
  spec.max_moves = max_moves;
  absl::StatusOr<std::string> id = stack.manager.Start(spec);
  EXPECT_TRUE(id.ok()) << id.status();
  EXPECT_TRUE(stack.manager.WaitUntilEnded(*id, 60000));
  return id.value_or("");
}

TEST(MissionRetentionTest, EndedMissionsBeyondTheLimitKeepTheirSummaryOnly) {
  test_support::LocalStack stack({.max_finished_kept = 2});
  std::vector<std::string> ids;
  auto run_one = [&](uint64_t seed) { ids.push_back(RunToEnd(stack, seed, 3)); };
  for (uint64_t seed = 2; seed < 8; ++seed) run_one(seed);
  // A mission is forgotten at a later start or end, once its thread has left: on a loaded
  // machine that may take a mission more.
  for (int more = 0; more < 20 && !stack.manager.Forgotten(ids[2]); ++more) run_one(9);
  for (size_t i = 0; i < 3; ++i) {
    const std::string& id = ids[i];
    EXPECT_TRUE(stack.manager.Forgotten(id)) << id;
    absl::StatusOr<MissionSnapshot> s = stack.manager.Get(id);  // the summary
    ASSERT_TRUE(s.ok()) << s.status();
    EXPECT_EQ(s->id, id);
    EXPECT_EQ(s->state, MissionState::kFailed);  // the move cap of 3
    EXPECT_EQ(s->step, 3);
    absl::StatusOr<MissionReport> r = stack.manager.Report(id);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
    EXPECT_NE(r.status().message().find("no longer kept in memory"), std::string::npos)
        << r.status();
    EXPECT_EQ(stack.manager.Stop(id).status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_EQ(stack.manager.SetPreference(id, "the left half").status().code(),
              absl::StatusCode::kFailedPrecondition);
  }
  EXPECT_FALSE(stack.manager.Forgotten(ids.back()));  // the last to end is kept whole
  EXPECT_TRUE(stack.manager.Report(ids.back()).ok());
  std::vector<std::string> listed;
  for (const MissionSnapshot& s : stack.manager.List()) listed.push_back(s.id);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, ids);  // all of them, whole or summary
}

// Without records on disk the summaries are bounded too (max_summaries: the service's
// max_records); the oldest go, and what is asked of them then says so.
TEST(MissionRetentionTest, SummariesBeyondMaxSummariesAreForgottenOldestFirst) {
  test_support::LocalStack stack({.max_finished_kept = 1, .max_summaries = 1});
  std::vector<std::string> ids;
  auto run_one = [&](uint64_t seed) { ids.push_back(RunToEnd(stack, seed, 2)); };
  for (uint64_t seed = 2; seed < 6; ++seed) run_one(seed);
  // A mission is forgotten at a later start or end, once its thread has left.
  for (int more = 0; more < 50 && stack.manager.Get(ids[0]).ok(); ++more) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    run_one(9);
  }
  // The last (not yet forgotten by anyone), one whole, one summary.
  EXPECT_LE(stack.manager.List().size(), 3u);
  absl::StatusOr<MissionSnapshot> oldest = stack.manager.Get(ids[0]);
  EXPECT_EQ(oldest.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(oldest.status().message().find("is no longer remembered"), std::string::npos)
      << oldest.status();
  EXPECT_NE(stack.manager.Get("m-9999").status().message().find("unknown mission"),
            std::string::npos);
}

// Concurrent starts refused for want of a place take no number (they skipped ids, which the
// records then never saw).
TEST(MissionRetentionTest, StartsRefusedForWantOfAPlaceTakeNoNumber) {
  test_support::LocalStack stack({.max_running = 1});
  std::vector<std::thread> threads;
  std::atomic<int> started{0}, refused{0};
  std::vector<std::string> ids(8);
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      MissionSpec spec;
      spec.world.seed = 3;
      spec.planner = "nearest";
      spec.step_interval_ms = 50;
      absl::StatusOr<std::string> id = stack.manager.Start(spec);
      if (id.ok()) {
        ++started;
        ids[t] = *id;
      } else {
        EXPECT_EQ(id.status().code(), absl::StatusCode::kResourceExhausted) << id.status();
        ++refused;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(started, 1);
  EXPECT_EQ(refused, 7);
  for (const std::string& id : ids) {
    if (id.empty()) continue;
    EXPECT_EQ(id, "m-0001");
    ASSERT_TRUE(stack.manager.Stop(id).ok());
    ASSERT_TRUE(stack.manager.WaitUntilEnded(id, 60000));
  }
  // The thread of the one that ran must have left before a place is free again.
  absl::StatusOr<std::string> next;
  for (int i = 0; i < 100; ++i) {
    MissionSpec spec;
    spec.world.seed = 4;
    spec.planner = "nearest";
    spec.max_moves = 1;
    next = stack.manager.Start(spec);
    if (next.ok() || next.status().code() != absl::StatusCode::kResourceExhausted) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(next.ok()) << next.status();
  EXPECT_EQ(*next, "m-0002");
  stack.manager.WaitUntilEnded(*next, 60000);
}

TEST_F(MissionManagerTest, ScansCarryRaysOnlyForABackendThatReadsThem) {
  for (const std::string backend : {"grid", "octomap"}) {
    map_.scans_with_rays = 0;
    map_.scans_without_rays = 0;
    MissionSpec spec = Spec(5, "nearest");
    spec.mapping_backend = backend;
    absl::StatusOr<std::string> id = manager_.Start(spec);
    ASSERT_TRUE(id.ok()) << id.status();
    ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
    EXPECT_EQ(manager_.Get(*id)->state, MissionState::kSucceeded) << manager_.Get(*id)->message;
    const int steps = manager_.Get(*id)->step;
    if (backend == "grid") {
      EXPECT_EQ(map_.scans_with_rays, 2) << "only the start scan (integrated twice)";
      EXPECT_EQ(map_.scans_without_rays, steps);
    } else {
      EXPECT_EQ(map_.scans_with_rays, steps + 2);
      EXPECT_EQ(map_.scans_without_rays, 0);
    }
  }
}

TEST_F(MissionManagerTest, ValidatesInputAndState) {
  MissionSpec bad = Spec(1, "astar");
  absl::StatusOr<std::string> id = manager_.Start(bad);
  EXPECT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(id.status().message().find("planner"), std::string::npos);
  bad = Spec(1, "nearest");
  bad.max_moves = 0;
  EXPECT_EQ(manager_.Start(bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = Spec(1, "nearest");
  bad.world = {};
  EXPECT_EQ(manager_.Start(bad).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(manager_.Get("m-9999").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager_.Pause("m-9999").status().code(), absl::StatusCode::kNotFound);

  MissionSpec paced = Spec(2, "nearest");
  paced.step_interval_ms = 10;  // slow enough that Pause lands mid-mission even under load
  id = manager_.Start(paced);
  ASSERT_TRUE(id.ok());
  absl::StatusOr<MissionSnapshot> taken = manager_.Pause(*id);
  ASSERT_TRUE(taken.ok());
  EXPECT_EQ(taken->message, "pause requested: the mission pauses before its next step");
  // Wait until it is actually paused, then check the transitions.
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->state == MissionState::kPaused; }));
  const int paused_at = manager_.Get(*id)->step;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(manager_.Get(*id)->step, paused_at);
  EXPECT_EQ(manager_.Pause(*id).status().code(), absl::StatusCode::kFailedPrecondition);
  taken = manager_.Resume(*id);
  ASSERT_TRUE(taken.ok());
  EXPECT_EQ(taken->state, MissionState::kPaused);  // as when the request was taken
  EXPECT_EQ(taken->message, "resume requested: the mission goes on with its next step");
  absl::StatusOr<PreferenceAck> ack = manager_.SetPreference(*id, "explore the left half first");
  ASSERT_TRUE(ack.ok());
  EXPECT_GT(ack->applies_from_step, paused_at);
  taken = manager_.Stop(*id);
  ASSERT_TRUE(taken.ok());
  EXPECT_EQ(taken->message, "stop requested: the mission ends before its next step");
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 10000));
  EXPECT_EQ(manager_.Get(*id)->state, MissionState::kStopped);
  EXPECT_EQ(manager_.Stop(*id).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(manager_.Resume(*id).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(manager_.SetPreference(*id, "x").status().code(),
            absl::StatusCode::kFailedPrecondition);

  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = manager_.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  EXPECT_TRUE(ended);
  ASSERT_FALSE(events->empty());
  EXPECT_EQ(events->front().kind, MissionEvent::Kind::kStarted);
  EXPECT_EQ(events->back().kind, MissionEvent::Kind::kFinished);
  bool saw_preference = false;
  for (const MissionEvent& e : *events) {
    saw_preference |= e.kind == MissionEvent::Kind::kPreferenceChanged;
  }
  EXPECT_TRUE(saw_preference);
}

TEST_F(MissionManagerTest, WordsThatCannotBeAPreferenceAreRefusedForEveryPlanner) {
  const std::string too_long(5000, 'a');
  for (const char* planner : {"compiled", "nearest"}) {
    MissionSpec spec = Spec(3, planner);
    spec.preference = too_long;
    absl::StatusOr<std::string> id = manager_.Start(spec);
    ASSERT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument) << planner;
    EXPECT_NE(id.status().message().find("at most 4000"), std::string::npos) << id.status();
    EXPECT_LT(id.status().message().size(), 200u);
    spec.preference = "left \xff half";
    EXPECT_EQ(manager_.Start(spec).status().code(), absl::StatusCode::kInvalidArgument) << planner;
  }
  MissionSpec paced = Spec(3, "nearest");
  paced.step_interval_ms = 10;
  absl::StatusOr<std::string> id = manager_.Start(paced);
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_EQ(manager_.SetPreference(*id, "   ").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(manager_.SetPreference(*id, too_long).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(manager_.SetPreference(*id, "").ok()) << "an empty text clears the preference";
  ASSERT_TRUE(manager_.Stop(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 10000));
}

TEST(MissionLimitTest, MissionsBeyondTheRunningLimitAreResourceExhausted) {
  test_support::LocalStack stack(MissionManagerOptions{.max_running = 2});
  MissionSpec spec;
  spec.world.seed = 3;
  spec.planner = "nearest";
  spec.step_interval_ms = 50;
  absl::StatusOr<std::string> a = stack.manager.Start(spec);
  absl::StatusOr<std::string> b = stack.manager.Start(spec);
  ASSERT_TRUE(a.ok() && b.ok());
  absl::StatusOr<std::string> c = stack.manager.Start(spec);
  ASSERT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(c.status().message().find("2 missions are running"), std::string::npos) << c.status();
  ASSERT_TRUE(stack.manager.Stop(*a).ok());
  ASSERT_TRUE(stack.manager.WaitUntilEnded(*a, 10000));
  // The ended one's thread is done a moment after it reports the end.
  for (int i = 0; i < 200 && !c.ok(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    c = stack.manager.Start(spec);
  }
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_NE(*c, *a);
  EXPECT_NE(*c, *b);
}

TEST_F(MissionManagerTest, UnreachableServiceDegradesThenContinues) {
  map_.down_calls = 5;  // the first Integrate calls fail as if the service were down
  absl::StatusOr<std::string> id = manager_.Start(Spec(4, "nearest"));
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(manager_.Get(*id)->state, MissionState::kSucceeded);
  bool ended = false;
  auto events = manager_.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  bool degraded = false;
  for (const MissionEvent& e : *events) {
    if (e.state == MissionState::kDegraded) {
      degraded = true;
      EXPECT_NE(e.message.find("mapping unreachable"), std::string::npos) << e.message;
    }
  }
  EXPECT_TRUE(degraded);
}

// A preference changed before the mission started exploring is the one its STARTED event names
// (it named the one it was started with, after the change had been accepted); a report asked for
// meanwhile has the figures.
TEST_F(MissionManagerTest, APreferenceChangedWhileStartingIsTheOneItStartsWith) {
  map_.down_calls = 1 << 30;  // the first scan waits until the test brings mapping back
  MissionSpec spec = Spec(4, "nearest");
  spec.preference = "the right half first";
  absl::StatusOr<std::string> id = manager_.Start(spec);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->state == MissionState::kDegraded; }));
  absl::StatusOr<MissionReport> early = manager_.Report(*id);
  ASSERT_TRUE(early.ok()) << early.status();
  absl::StatusOr<PreferenceAck> ack = manager_.SetPreference(*id, "the left half first");
  ASSERT_TRUE(ack.ok()) << ack.status();
  map_.down_calls = 0;
  ASSERT_TRUE(manager_.Resume(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  bool ended = false;
  absl::StatusOr<std::vector<MissionEvent>> events = manager_.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  int started = 0;
  for (const MissionEvent& e : *events) {
    if (e.kind != MissionEvent::Kind::kStarted) continue;
    ++started;
    EXPECT_NE(e.message.find("preference: the left half first (changed while starting)"),
              std::string::npos)
        << e.message;
    ASSERT_NE(e.preference, nullptr);
    EXPECT_EQ(e.preference->text, "the left half first");
  }
  EXPECT_EQ(started, 1);
}

// A mission paused past session_idle_s has its sessions dropped by the services (when another
// session is made); on resume it rebuilds them from its history and ends as it would have.
TEST_F(MissionManagerTest, SessionsDroppedWhileIdleAreRebuilt) {
  sim_core_.SetSessionLimits({.max_sessions = 100, .idle_ms = 100});
  map_core_.SetSessionLimits({.max_sessions = 100, .idle_ms = 100});
  graph_core_.SetSessionLimits({.max_sessions = 100, .idle_ms = 100});
  MissionSpec spec = Spec(4, "nearest");
  spec.step_interval_ms = 20;
  absl::StatusOr<std::string> id = manager_.Start(spec);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->step >= 3; }));
  ASSERT_TRUE(manager_.Pause(*id).ok());
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->state == MissionState::kPaused; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Sessions made now drop the idle ones.
  ASSERT_TRUE(sim_core_.CreateWorld("other", {.seed = 9}, MotionMode::kGraphJump).ok());
  ASSERT_TRUE(map_core_.CreateMap("other", "grid", 10, 10, 0, 0).ok());
  ASSERT_TRUE(graph_core_.CreateGraph("other", "nearest", 1, std::nullopt).ok());
  EXPECT_EQ(graph_core_.Plan(*id).status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(manager_.Resume(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(manager_.Get(*id)->state, MissionState::kSucceeded) << manager_.Get(*id)->message;
  bool ended = false;
  bool rebuilt = false;
  absl::StatusOr<std::vector<MissionEvent>> events = manager_.Events(*id, 0, &ended);
  ASSERT_TRUE(events.ok());
  for (const MissionEvent& e : *events) {
    rebuilt |= e.message.find("unused for session_idle_s") != std::string::npos;
  }
  EXPECT_TRUE(rebuilt);
}

TEST_F(MissionManagerTest, OneMissionTakesAtMost256PreferenceChanges) {
  MissionSpec spec = Spec(4, "nearest");
  spec.step_interval_ms = 1000;
  absl::StatusOr<std::string> id = manager_.Start(spec);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(manager_.Pause(*id).ok());
  for (int i = 0; i < 256; ++i) {
    ASSERT_TRUE(manager_.SetPreference(*id, i % 2 ? "the left half" : "the top half").ok()) << i;
  }
  absl::StatusOr<PreferenceAck> more = manager_.SetPreference(*id, "the right half");
  EXPECT_EQ(more.status().code(), absl::StatusCode::kResourceExhausted) << more.status();
  EXPECT_NE(more.status().message().find("start a new mission"), std::string::npos);
  EXPECT_EQ(manager_.Get(*id)->preference, "the left half");  // the last one taken
  ASSERT_TRUE(manager_.Stop(*id).ok());
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
}

TEST_F(MissionManagerTest, ResumingADegradedMissionSaysItRetriesAndKeepsTheReason) {
  map_.down_calls = 1 << 30;  // down until the test brings it back
  absl::StatusOr<std::string> id = manager_.Start(Spec(4, "nearest"));
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(Eventually([&] { return manager_.Get(*id)->state == MissionState::kDegraded; }));
  absl::StatusOr<MissionSnapshot> taken = manager_.Resume(*id);
  ASSERT_TRUE(taken.ok()) << taken.status();
  EXPECT_EQ(taken->message.rfind("retry requested: the mission tries the service again now; ", 0),
            0u)
      << taken->message;
  EXPECT_NE(taken->message.find("mapping unreachable"), std::string::npos) << taken->message;
  EXPECT_EQ(manager_.Get(*id)->message.find("retry requested"), std::string::npos)
      << "the request's note is the reply's, not the mission's";
  map_.down_calls = 0;
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(manager_.Get(*id)->state, MissionState::kSucceeded) << manager_.Get(*id)->message;
}

TEST_F(MissionManagerTest, AMapThatDoesNotLoadIsInvalidArgumentAtStart) {
  MissionSpec spec = Spec(1, "nearest");
  spec.world = {};
  const size_t before = manager_.List().size();
  for (const char* path : {"/nonexistent/map.png", "/tmp", "/etc/hostname"}) {
    spec.world.map_path = path;
    absl::StatusOr<std::string> id = manager_.Start(spec);
    ASSERT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument) << path;
    EXPECT_NE(id.status().message().find("world.map_path"), std::string::npos) << id.status();
    EXPECT_NE(id.status().message().find(path), std::string::npos) << id.status();
  }
  EXPECT_EQ(manager_.List().size(), before) << "no mission, no id spent";
}

// Mission ids are predictable: a session another client made under the next one is not the
// mission's to drop. The mission fails, saying so; what it made itself it drops.
// A session another client holds under the mission's id (a killed mission service's, when a
// restart without state_dir began the ids again) is left alone: the mission makes its own under
// the next free name and succeeds (it failed, every new mission, until the ids passed them).
TEST_F(MissionManagerTest, ASessionAnotherClientMadeUnderTheMissionsIdIsLeftAlone) {
  ASSERT_TRUE(sim_core_.CreateWorld("m-0001", {.seed = 5}, MotionMode::kGraphJump).ok());
  absl::StatusOr<std::string> id = manager_.Start(Spec(1, "nearest"));
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_EQ(*id, "m-0001");
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  absl::StatusOr<MissionSnapshot> s = manager_.Get(*id);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->state, MissionState::kSucceeded) << s->message;
  auto said = [&](const std::string& mission, const std::string& text) {
    bool ended = false;
    absl::StatusOr<std::vector<MissionEvent>> events = manager_.Events(mission, 0, &ended);
    if (!events.ok()) return false;
    for (const MissionEvent& e : *events) {
      if (e.message.find(text) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(said(*id,
                   "simulation already holds a session 'm-0001' that this mission did not "
                   "create (another client's?); it is left as it is; this mission's "
                   "sessions are 'm-0001~2'"));
  EXPECT_TRUE(sim_core_.GetCoverage("m-0001").ok()) << "the other client's world is still there";
  EXPECT_EQ(sim_core_.GetCoverage("m-0001~2").status().code(), absl::StatusCode::kNotFound)
      << "the mission's own world is dropped when it ends";
  absl::StatusOr<MissionReport> report = manager_.Report(*id);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_FALSE(report->png.empty());

  ASSERT_TRUE(map_core_.CreateMap("m-0002", "grid", 10, 10, 0, 0).ok());
  id = manager_.Start(Spec(1, "nearest"));
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_EQ(*id, "m-0002");
  ASSERT_TRUE(manager_.WaitUntilEnded(*id, 60000));
  s = manager_.Get(*id);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->state, MissionState::kSucceeded) << s->message;
  EXPECT_TRUE(said(*id, "mapping already holds a session 'm-0002'"));
  absl::StatusOr<Cell> size = map_core_.Size("m-0002");
  ASSERT_TRUE(size.ok()) << "the other client's map is still there";
  EXPECT_EQ(size->c, 10);
  EXPECT_EQ(sim_core_.GetCoverage("m-0002").status().code(), absl::StatusCode::kNotFound)
      << "the world the mission made under the taken name is dropped";
}

TEST_F(MissionManagerTest, SeveralMissionsRunConcurrently) {
  std::vector<std::string> ids;
  for (uint64_t seed : {5, 6, 7}) {
    absl::StatusOr<std::string> id = manager_.Start(Spec(seed, "greedy"));
    ASSERT_TRUE(id.ok());
    ids.push_back(*id);
  }
  EXPECT_EQ(manager_.List().size(), 3u);
  for (const std::string& id : ids) {
    ASSERT_TRUE(manager_.WaitUntilEnded(id, 60000));
    EXPECT_EQ(manager_.Get(id)->state, MissionState::kSucceeded);
  }
}

// Ports over the cores that, once, drop the mission's session in one service just before a call
// — what a restart of that service looks like to the mission.
class RestartingPorts {
 public:
  RestartingPorts(const std::string& service, int at_step) : service_(service), at_step_(at_step) {}
  class GraphWrap final : public GraphPort {
   public:
    GraphWrap(RestartingPorts* o, GraphCore* c) : o_(o), c_(c), inner_(InProcessGraph(c)) {}
    absl::Status CreateGraph(const std::string& s, const std::string& p, uint64_t seed,
                             std::optional<Grid> gt, const std::string& pref,
                             const StructuredPreference* structured) override {
      return inner_->CreateGraph(s, p, seed, std::move(gt), pref, structured);
    }
    absl::StatusOr<std::string> SetPreference(const std::string& s, const std::string& text,
                                              const StructuredPreference* structured) override {
      return inner_->SetPreference(s, text, structured);
    }
    absl::StatusOr<GraphUpdate> Update(const std::string& s, const Grid& b, const Point2& r,
                                       bool plan, uint64_t seq) override {
      return inner_->Update(s, b, r, plan, seq);
    }
    absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& s, const BeliefDelta& d,
                                            const Point2& r, bool plan, uint64_t seq) override {
      if (o_->Trigger("graph")) c_->DropGraph(s);
      return inner_->UpdateDelta(s, d, r, plan, seq);
    }
    absl::StatusOr<PlanResult> Plan(const std::string& s) override { return inner_->Plan(s); }
    absl::StatusOr<GraphView> Graph(const std::string& s, bool sparse) override {
      return inner_->Graph(s, sparse);
    }
    absl::Status DropGraph(const std::string& s) override { return inner_->DropGraph(s); }

   private:
    RestartingPorts* o_;
    GraphCore* c_;
    std::unique_ptr<GraphPort> inner_;
  };
  class MappingWrap final : public MappingPort {
   public:
    MappingWrap(RestartingPorts* o, MappingCore* c) : o_(o), c_(c), inner_(InProcessMapping(c)) {}
    absl::Status CreateMap(const std::string& s, const std::string& b, int w, int h, double x,
                           double y, const Grid* initial) override {
      return inner_->CreateMap(s, b, w, h, x, y, initial);
    }
    absl::StatusOr<MapCounts> Integrate(const std::string& s, const std::vector<Scan>& scans,
                                        BeliefDelta* changes, uint64_t seq) override {
      if (o_->Trigger("mapping")) c_->DropMap(s);
      return inner_->Integrate(s, scans, changes, seq);
    }
    absl::StatusOr<Grid> Belief(const std::string& s) override { return inner_->Belief(s); }
    absl::Status DropMap(const std::string& s) override { return inner_->DropMap(s); }

   private:
    RestartingPorts* o_;
    MappingCore* c_;
    std::unique_ptr<MappingPort> inner_;
  };
  class SimulationWrap final : public SimulationPort {
   public:
    SimulationWrap(RestartingPorts* o, SimulationCore* c)
        : o_(o), c_(c), inner_(InProcessSimulation(c)) {}
    absl::StatusOr<WorldSummary> CreateWorld(const std::string& s, const WorldSpec& w,
                                             MotionMode m) override {
      return inner_->CreateWorld(s, w, m);
    }
    absl::StatusOr<SenseResult> Sense(const std::string& s) override { return inner_->Sense(s); }
    absl::StatusOr<FollowResult> Follow(const std::string& s, const std::vector<Point2>& path,
                                        bool rays, uint64_t seq) override {
      ++o_->follows_;
      if (o_->Trigger("simulation")) c_->DropWorld(s);
      return inner_->Follow(s, path, rays, seq);
    }
    absl::StatusOr<Grid> GroundTruth(const std::string& s) override {
      return inner_->GroundTruth(s);
    }
    absl::Status DropWorld(const std::string& s) override { return inner_->DropWorld(s); }

   private:
    RestartingPorts* o_;
    SimulationCore* c_;
    std::unique_ptr<SimulationPort> inner_;
  };

  bool Trigger(const std::string& service) {
    if (fired_ || service != service_ || follows_ < at_step_) return false;
    fired_ = true;
    return true;
  }

 private:
  std::string service_;
  int at_step_;
  int follows_ = 0;
  bool fired_ = false;
};

class SessionRecoveryTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SessionRecoveryTest, ALostSessionIsRebuiltByReplayAndTheMissionIsUnchanged) {
  MissionSpec spec;
  spec.world.seed = 8;
  spec.planner = "nearest";  // deterministic: the trajectory must not change at all

  // Reference run without any restart.
  const std::vector<Point2> reference = test_support::RunLocalMission(spec).report.trajectory;
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  RestartingPorts restarts(GetParam(), 30);
  RestartingPorts::SimulationWrap s(&restarts, &sc);
  RestartingPorts::MappingWrap m(&restarts, &mc);
  RestartingPorts::GraphWrap g(&restarts, &gc);
  MissionManager manager({&s, &m, &g});
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(manager.Get(*id)->state, MissionState::kSucceeded) << manager.Get(*id)->message;
  EXPECT_EQ(manager.Report(*id)->trajectory, reference);
  bool ended = false;
  auto events = manager.Events(*id, 0, &ended);
  bool rebuilt = false;
  for (const MissionEvent& e : *events) {
    rebuilt |= e.message.find(GetParam() + " lost the mission's session") != std::string::npos;
  }
  EXPECT_TRUE(rebuilt);
}

INSTANTIATE_TEST_SUITE_P(EachService, SessionRecoveryTest,
                         ::testing::Values("simulation", "mapping", "graph"));

// Ports that apply every third move, integration and graph update but lose its reply
// (DEADLINE_EXCEEDED, as when a reply comes after the caller's deadline): the mission retries a
// call that was applied.
class LostReplies {
 public:
  class SimulationService final : public SimulationPort {
   public:
    explicit SimulationService(SimulationCore* c) : inner_(InProcessSimulation(c)) {}
    absl::StatusOr<WorldSummary> CreateWorld(const std::string& s, const WorldSpec& w,
                                             MotionMode m) override {
      return inner_->CreateWorld(s, w, m);
    }
    absl::StatusOr<SenseResult> Sense(const std::string& s) override { return inner_->Sense(s); }
    absl::StatusOr<FollowResult> Follow(const std::string& s, const std::vector<Point2>& path,
                                        bool rays, uint64_t seq) override {
      absl::StatusOr<FollowResult> r = inner_->Follow(s, path, rays, seq);
      if (r.ok() && seq % 3 == 0 && seq != lost_) {
        lost_ = seq;
        ++lost;
        return absl::DeadlineExceededError("simulation.Follow: the reply came too late (test)");
      }
      return r;
    }
    absl::StatusOr<Grid> GroundTruth(const std::string& s) override {
      return inner_->GroundTruth(s);
    }
    absl::Status DropWorld(const std::string& s) override { return inner_->DropWorld(s); }
    int lost = 0;

   private:
    std::unique_ptr<SimulationPort> inner_;
    uint64_t lost_ = 0;
  };
  class MappingService final : public MappingPort {
   public:
    explicit MappingService(MappingCore* c) : inner_(InProcessMapping(c)) {}
    absl::Status CreateMap(const std::string& s, const std::string& b, int w, int h, double x,
                           double y, const Grid* initial) override {
      return inner_->CreateMap(s, b, w, h, x, y, initial);
    }
    absl::StatusOr<MapCounts> Integrate(const std::string& s, const std::vector<Scan>& scans,
                                        BeliefDelta* changes, uint64_t seq) override {
      absl::StatusOr<MapCounts> r = inner_->Integrate(s, scans, changes, seq);
      if (r.ok() && seq % 3 == 0 && seq != lost_) {
        lost_ = seq;
        ++lost;
        if (changes) *changes = {};  // nothing of the reply arrived
        return absl::DeadlineExceededError("mapping.Integrate: the reply came too late (test)");
      }
      return r;
    }
    absl::StatusOr<Grid> Belief(const std::string& s) override { return inner_->Belief(s); }
    absl::Status DropMap(const std::string& s) override { return inner_->DropMap(s); }
    int lost = 0;

   private:
    std::unique_ptr<MappingPort> inner_;
    uint64_t lost_ = 0;
  };
  class GraphService final : public GraphPort {
   public:
    explicit GraphService(GraphCore* c) : inner_(InProcessGraph(c)) {}
    absl::Status CreateGraph(const std::string& s, const std::string& p, uint64_t seed,
                             std::optional<Grid> gt, const std::string& pref,
                             const StructuredPreference* structured) override {
      return inner_->CreateGraph(s, p, seed, std::move(gt), pref, structured);
    }
    absl::StatusOr<std::string> SetPreference(const std::string& s, const std::string& text,
                                              const StructuredPreference* structured) override {
      return inner_->SetPreference(s, text, structured);
    }
    absl::StatusOr<GraphUpdate> Update(const std::string& s, const Grid& b, const Point2& r,
                                       bool plan, uint64_t seq) override {
      return inner_->Update(s, b, r, plan, seq);
    }
    absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& s, const BeliefDelta& d,
                                            const Point2& r, bool plan, uint64_t seq) override {
      absl::StatusOr<GraphUpdate> u = inner_->UpdateDelta(s, d, r, plan, seq);
      if (u.ok() && seq % 3 == 0 && seq != lost_) {
        lost_ = seq;
        ++lost;
        return absl::DeadlineExceededError("graph.Update: the reply came too late (test)");
      }
      return u;
    }
    absl::StatusOr<PlanResult> Plan(const std::string& s) override { return inner_->Plan(s); }
    absl::StatusOr<GraphView> Graph(const std::string& s, bool sparse) override {
      return inner_->Graph(s, sparse);
    }
    absl::Status DropGraph(const std::string& s) override { return inner_->DropGraph(s); }
    int lost = 0;

   private:
    std::unique_ptr<GraphPort> inner_;
    uint64_t lost_ = 0;
  };
};

class LostReplyTest : public ::testing::TestWithParam<std::string> {};

TEST_P(LostReplyTest, AMoveIntegrationOrUpdateAppliedButNotAnsweredIsNotAppliedAgain) {
  // Driven motion (a move applied twice would drive back and out again), a randomised planner
  // (an update applied twice would decide twice) and each mapping backend (an integration applied
  // twice: octomap's tree counts its rays twice, and the mission re-reads the belief after a
  // retry): the retries must leave no trace.
  MissionSpec spec;
  spec.mapping_backend = GetParam();
  spec.world.seed = 8;
  spec.planner = "tare_local";
  spec.seed = 5;
  spec.motion = MotionMode::kContinuous;
  const test_support::LocalRun reference = test_support::RunLocalMission(spec);
  ASSERT_EQ(reference.status.state, MissionState::kSucceeded) << reference.status.message;

  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  LostReplies::SimulationService sim(&sc);
  LostReplies::MappingService map(&mc);
  LostReplies::GraphService graph(&gc);
  MissionManager manager({&sim, &map, &graph}, {.retry_ms = 1});
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 60000));
  const MissionSnapshot done = *manager.Get(*id);
  EXPECT_EQ(done.state, MissionState::kSucceeded) << done.message;
  EXPECT_GT(sim.lost, 5);
  EXPECT_GT(map.lost, 5);
  EXPECT_GT(graph.lost, 5);
  EXPECT_EQ(manager.Report(*id)->trajectory, reference.report.trajectory);
  EXPECT_EQ(done.travel_distance, reference.status.travel_distance);
  EXPECT_EQ(done.mission_time_s, reference.status.mission_time_s);
  EXPECT_EQ(done.remaining_free_cells, reference.status.remaining_free_cells);
  absl::StatusOr<Grid> belief = manager.FinalBelief(*id);
  ASSERT_TRUE(belief.ok()) << belief.status();
  EXPECT_TRUE(belief->cells() == reference.final_belief.cells()) << "the final beliefs differ";
}

INSTANTIATE_TEST_SUITE_P(EachMappingBackend, LostReplyTest, ::testing::Values("grid", "octomap"));

// A gateway whose model puts the kitchen in the bottom-right corner.
class KitchenModel final : public LlmPort {
 public:
  absl::StatusOr<DecideOutput> Decide(const DecideInput&, CallCancel*) override {
    return absl::UnimplementedError("not for the llm planner");
  }
  absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string& text) override {
    PreferenceCompileOutput out;
    out.structured.text = text;
    PreferenceRegion r;
    r.name = "bottom-right corner";
    r.x0 = 0.5;
    r.y1 = 0.5;
    out.structured.stages.push_back({{r}});
    out.source = "llm";
    return out;
  }
};

TEST(CompiledSessionRecoveryTest, ALostGraphSessionIsRebuiltWithTheModelsPreference) {
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  RestartingPorts restarts("graph", 10);
  RestartingPorts::SimulationWrap s(&restarts, &sc);
  RestartingPorts::MappingWrap m(&restarts, &mc);
  RestartingPorts::GraphWrap g(&restarts, &gc);
  KitchenModel model;
  MissionManager manager({&s, &m, &g, nullptr, &model});
  MissionSpec spec;
  spec.world.seed = 8;
  spec.planner = "compiled";
  spec.preference = "where the kitchen is";  // the graph's rule compiler refuses these words
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 60000));
  EXPECT_EQ(manager.Get(*id)->state, MissionState::kSucceeded) << manager.Get(*id)->message;
  bool ended = false;
  auto events = manager.Events(*id, 0, &ended);
  bool rebuilt = false;
  int in_corner_after = 0;
  for (const MissionEvent& e : *events) {
    rebuilt |= e.message.find("graph lost the mission's session") != std::string::npos;
    in_corner_after +=
        rebuilt && e.decision.reasoning.find("(bottom-right corner)") != std::string::npos;
  }
  EXPECT_TRUE(rebuilt);
  EXPECT_GT(in_corner_after, 0);
}

}  // namespace
}  // namespace helm
