// The mission service's core: one exploration loop per mission over the ports (simulation →
// mapping → graph → plan → follow), several missions at once, pause / resume / stop, preference
// changes at any time, an event log per mission that watchers follow, and reports. No gRPC.
//
// Thread-safety: all public methods are thread-safe. Each mission runs on its own thread.
#ifndef HELM_SERVICES_MISSION_MISSION_MANAGER_H_
#define HELM_SERVICES_MISSION_MISSION_MANAGER_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "services/mission/ports.h"

namespace helm {

struct MissionSpec {
  WorldSpec world;
  std::string planner = "tare_local";
  std::string preference;
  int max_moves = 512;
  int done_remaining_cells = 250;  // coverage test threshold
  uint64_t seed = 1;
  MotionMode motion = MotionMode::kGraphJump;
  std::string mapping_backend = "grid";
  int step_interval_ms = 0;  // minimum wall time per decision (human-paced demos)
};

enum class MissionState { kStarting, kRunning, kPaused, kDegraded, kSucceeded, kFailed, kStopped };
const char* MissionStateName(MissionState s);
inline bool IsFinal(MissionState s) {
  return s == MissionState::kSucceeded || s == MissionState::kFailed || s == MissionState::kStopped;
}

// The llm planner's exchange with the model in one decision.
struct LlmExchange {
  ComposedPrompt prompt;  // the messages, candidates, token estimate and what was trimmed
  DecideOutput decision;  // the gateway's answer: choice, raw text, reasoning, figures, fallback
};

struct MissionDecision {
  Point2 target;  // the next move (one graph edge)
  std::string reasoning;
  double decision_ms = 0;
  std::shared_ptr<const LlmExchange> llm;  // llm planner, when this decision asked the model
};

// A preference as the mission took it: the reply to SetPreference, and what KIND_PREFERENCE_CHANGED
// (and KIND_STARTED, when the mission starts with one) carry.
struct PreferenceAck {
  std::string text;        // the person's words; empty: cleared
  std::string understood;  // what the mission will act on, in words
  int applies_from_step = 0;
  // Compiled planner: "llm" or "rules" (who compiled it) and the structured form the graph's
  // planner follows; empty / null for other planners and for no preference.
  std::string source;
  std::shared_ptr<const StructuredPreference> structured;
  bool fallback = false;  // the rule compiler stood in for the model or an unreachable gateway
  std::string fallback_reason;
};

struct MissionEvent {
  enum class Kind { kStarted, kStep, kPreferenceChanged, kStateChanged, kFinished };
  Kind kind = Kind::kStarted;
  int step = 0;
  MissionState state = MissionState::kStarting;
  Point2 pose;
  MissionDecision decision;  // kStep
  double travel_distance = 0;
  double explored_ratio = 0;
  std::string message;
  std::shared_ptr<const PreferenceAck> preference;  // kPreferenceChanged; kStarted with one
};

struct MissionSnapshot {
  std::string id;
  MissionState state = MissionState::kStarting;
  std::string world;
  std::string planner;
  std::string preference;
  int step = 0;
  Point2 pose;
  double travel_distance = 0;
  double mission_time_s = 0;
  double explored_ratio = 0;
  int remaining_free_cells = 0;
  MissionDecision last_decision;
  std::string message;
  int max_moves = 0;
};

struct MissionReport {
  MissionSnapshot status;
  std::vector<Point2> trajectory;
  std::optional<double> coverage_done_distance;
  int coverage_done_step = 0;
  double decision_ms_p50 = 0;
  double decision_ms_p99 = 0;
  std::string png;  // encoded picture
  // llm planner: every exchange with the model (step, exchange), and totals.
  std::vector<std::pair<int, std::shared_ptr<const LlmExchange>>> llm_steps;
  int llm_calls = 0;
  int llm_fallbacks = 0;
};

struct MissionManagerOptions {
  int retry_ms = 500;  // wait between retries while a service is unreachable
  // Called on the mission's thread for every event (metrics, logs); must be thread-safe.
  std::function<void(const std::string& mission_id, const MissionEvent& event)> on_event;
  int first_mission_number = 1;  // ids are m-0001, m-0002, …; a restarted service continues
  // Missions not yet ended (each holds a thread and sessions in the other services); Start is
  // RESOURCE_EXHAUSTED beyond it.
  int max_running = 64;
  // Ended missions kept whole in memory (events, trajectory, report, picture); older ones keep
  // only their summary (Get, List), their record being on disk when the service has state_dir.
  // -1: all.
  int max_finished_kept = 200;
  // Summaries of forgotten missions kept at most (the oldest go first; -1: all). Without records
  // on disk the service sets it to max_records; with them, deleting a record drops its summary.
  int max_summaries = -1;
  // Called with a mission's number before its id is handed out (the records keep it, so that no
  // id is handed out twice, even after a kill); Start fails with its error when it fails. May be
  // empty.
  std::function<absl::Status(int number)> reserve_number;
};

class MissionManager {
 public:
  MissionManager(MissionPorts ports, MissionManagerOptions options = {});
  ~MissionManager();  // stops every mission and joins its thread
  MissionManager(const MissionManager&) = delete;
  MissionManager& operator=(const MissionManager&) = delete;

  // Validates the spec (INVALID_ARGUMENT naming the field; a map file the simulation cannot load
  // too) and starts the loop on its own thread. A compiled mission's preference is compiled
  // first, as in SetPreference.
  // `abandoned` (may be null) says whether the caller gave up (its deadline passed, it
  // cancelled): checked once the preference is compiled (which may wait for a model), so that a
  // caller who never hears of the mission gets none; CANCELLED then.
  absl::StatusOr<std::string> Start(const MissionSpec& spec,
                                    const std::function<bool()>& abandoned = nullptr);
  // The new preference, from the next decision on. With the compiled planner the words are
  // compiled by the llm port's CompilePreference (the gateway: model or rule compiler; it may take
  // as long as a model call) or, without an llm port or when the gateway is unreachable or fails,
  // by the rule compiler here (the fallback recorded in the ack); INVALID_ARGUMENT, with what is
  // accepted, when nothing could use them. FAILED_PRECONDITION once the mission has ended.
  // Changes to one mission are taken one at a time, in the order they come.
  absl::StatusOr<PreferenceAck> SetPreference(const std::string& id, const std::string& text);
  absl::StatusOr<MissionSnapshot> Pause(const std::string& id);   // only when running
  absl::StatusOr<MissionSnapshot> Resume(const std::string& id);  // when paused or degraded
  absl::StatusOr<MissionSnapshot> Stop(const std::string& id);    // unless ended
  absl::StatusOr<MissionSnapshot> Get(const std::string& id) const;
  std::vector<MissionSnapshot> List() const;
  // The report with its picture (the final belief once the mission ended, else mapping's
  // current one). Without `picture`, the figures only — no picture, no model exchanges (their
  // counts stay) — at no cost to the other services (the progress records kept on disk). An ended
  // mission whose belief is gone gets no picture rather than no report.
  absl::StatusOr<MissionReport> Report(const std::string& id, bool picture = true);
  // The belief as it was when the mission ended; FAILED_PRECONDITION before that.
  absl::StatusOr<Grid> FinalBelief(const std::string& id) const;

  // Events from index `from`, at most `max_count`; `*ended` tells whether the mission has ended
  // (no more events will be added).
  absl::StatusOr<std::vector<MissionEvent>> Events(
      const std::string& id, size_t from, bool* ended,
      size_t max_count = std::numeric_limits<size_t>::max()) const;
  // Calls `wake` (on the mission's thread, without locks held) whenever events are added or the
  // mission ends; returns a token for Unsubscribe. NOT_FOUND for an unknown mission.
  absl::StatusOr<int> Subscribe(const std::string& id, std::function<void()> wake);
  void Unsubscribe(const std::string& id, int token);
  // Blocks until the mission has ended (and its final belief is kept) or `timeout_ms` passed;
  // true if it ended.
  bool WaitUntilEnded(const std::string& id, int timeout_ms) const;
  // Stops every running mission, its state message `reason`, and waits (at most `timeout_ms`)
  // until each has kept its final report and released its sessions; for a service that is
  // shutting down, so that watchers see the missions end. From then on Start is UNAVAILABLE
  // ("shutting down"). Returns how many were stopped.
  int StopAll(const std::string& reason, int timeout_ms);
  // Whether `id` ended and was forgotten beyond max_finished_kept (Get has its summary only).
  bool Forgotten(const std::string& id) const;
  // Drops the summaries of forgotten missions (their records were deleted: max_records); a
  // mission still kept whole is left.
  void ForgetSummaries(const std::vector<std::string>& ids);

 private:
  struct Mission;
  absl::StatusOr<std::shared_ptr<Mission>> Find(const std::string& id) const;
  // The compiled planner's preference: `text` compiled as SetPreference says (understood, source,
  // structured, fallback; applies_from_step left 0). INVALID_ARGUMENT when nothing could use it.
  absl::StatusOr<PreferenceAck> Compile(const std::string& text) const;
  void Run(std::shared_ptr<Mission> m);
  absl::Status RunLoop(Mission& m);
  // Calls f() until it succeeds or fails for good; while the service is unreachable the mission
  // is DEGRADED with the reason. Returns CANCELLED if the mission was stopped meanwhile.
  template <typename F>
  auto Retry(Mission& m, const char* what, F&& f) -> decltype(f());

  MissionPorts ports_;
  MissionManagerOptions options_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Mission>> missions_;
  // Ended missions forgotten beyond max_finished_kept: their summaries (no llm exchange).
  std::map<std::string, MissionSnapshot> forgotten_;
  // Missions kept whole whose records were deleted (ForgetSummaries): no summary when forgotten.
  std::set<std::string> unsummarized_;
  // Find for the calls that change a mission: FAILED_PRECONDITION for a forgotten one.
  absl::StatusOr<std::shared_ptr<Mission>> FindToChange(const std::string& id) const;
  // Joins the threads of missions that have ended and forgets the oldest beyond
  // max_finished_kept (not while a watcher reads one).
  void ReapExited();
  int next_id_;
  int running_ = 0;                  // missions whose thread has not finished (guarded by mu_)
  bool closing_ = false;             // StopAll was called: Start refuses (guarded by mu_)
  std::atomic<uint64_t> probes_{0};  // numbers the sessions that try a map file in Start
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_MISSION_MANAGER_H_
