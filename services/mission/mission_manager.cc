#include "services/mission/mission_manager.h"

#include <algorithm>
#include <chrono>
#include <future>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/image.h"
#include "common/utf8.h"
#include "services/graph/planner/planner.h"
#include "services/mapping/belief_backend.h"
#include "services/mapping/grid_belief.h"
#include "services/mission/episode_render.h"
#include "services/mission/llm_planner.h"
#include "spdlog/spdlog.h"

namespace helm {
namespace {

// The reply to Pause, Resume or Stop: the status when the request was taken (the change comes
// between steps), its message saying what was asked and when it acts (a degraded mission's
// reason kept after it).
MissionSnapshot Requested(MissionSnapshot snap, const std::string& what) {
  const bool keep = snap.state == MissionState::kDegraded && !snap.message.empty();
  snap.message = keep ? absl::StrCat(what, "; ", snap.message) : what;
  return snap;
}

const absl::Status& StatusOf(const absl::Status& s) { return s; }
template <typename T>
const absl::Status& StatusOf(const absl::StatusOr<T>& s) {
  return s.status();
}

bool Retryable(const absl::Status& s) {
  return s.code() == absl::StatusCode::kUnavailable ||
         s.code() == absl::StatusCode::kDeadlineExceeded;
}

// What a planner that does not compile makes of a preference, in words.
std::string UncompiledUnderstood(const std::string& planner, const std::string& text,
                                 int applies_from_step) {
  if (text.empty()) return StructuredPreference().Understood();  // "no preference: …"
  if (planner == "llm") {
    // The llm planner sends the regions the rule compiler understood along with the words.
    absl::StatusOr<StructuredPreference> regions = CompilePreference(text);
    return absl::StrCat(
        "given to the language model from step ", applies_from_step,
        " (it decides afresh then): \"", text, "\"",
        regions.ok()
            ? absl::StrCat("; with the regions the rule compiler understood: ",
                           regions->Understood())
            : absl::StrCat("; the rule compiler could not use the words (",
                           regions.status().message(),
                           "), so the model reads them alone — the offline reasoner (the local "
                           "backend) acts only on regions, so there it changes nothing"));
  }
  return absl::StrCat("kept as free text: \"", text, "\". The ", planner,
                      " planner does not read preferences; the llm and compiled planners act on "
                      "them");
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * v.size()));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

}  // namespace

const char* MissionStateName(MissionState s) {
  switch (s) {
    case MissionState::kStarting:
      return "starting";
    case MissionState::kRunning:
      return "running";
    case MissionState::kPaused:
      return "paused";
    case MissionState::kDegraded:
      return "degraded";
    case MissionState::kSucceeded:
      return "succeeded";
    case MissionState::kFailed:
      return "failed";
    case MissionState::kStopped:
      return "stopped";
  }
  return "unknown";
}

struct MissionManager::Mission {
  std::string id;
  MissionSpec spec;

  mutable std::mutex mu;
  mutable std::condition_variable cv;
  MissionSnapshot snap;
  bool stop_requested = false;
  std::string stop_reason = "stopped on request";
  std::atomic<bool> exited{false};  // Run has returned all but: its thread may be joined
  bool pause_requested = false;
  bool retry_now = false;
  std::vector<MissionEvent> events;
  std::vector<Point2> trajectory;
  std::vector<double> decision_ms;
  std::vector<std::pair<int, std::shared_ptr<const LlmExchange>>> llm_steps;
  int llm_calls = 0;
  int llm_fallbacks = 0;
  std::optional<double> coverage_distance;
  int coverage_step = 0;
  int world_free_cells = 0;
  // The compiled planner's preference in force (null: none); changes with snap.preference.
  std::shared_ptr<const PreferenceAck> preference;
  std::mutex set_preference_mu;  // one SetPreference at a time (a compile may take a while)
  std::shared_ptr<const PreferenceAck> started_with;  // the preference given at the start
  std::shared_ptr<const PreferenceAck> last_change;   // the last SetPreference's
  int preference_version = 0;  // bumped by SetPreference: a precomputed plan is then stale
  bool deciding = false;       // a decision is in flight (it read preference_version already)
  bool finished = false;       // the thread is done: final state, belief and nodes are kept
  std::optional<Grid> final_belief;
  // The mission's own copy of mapping's belief when its loop ended: the final belief where
  // mapping cannot be asked any more (it stopped first).
  std::optional<Grid> mirror_belief;
  std::vector<RenderNode> final_nodes;
  std::string png;

  std::recursive_mutex notify_mu;  // held while listeners run; Unsubscribe waits on it
  std::map<int, std::function<void()>> listeners;
  int next_token = 1;
  std::thread thread;
  // The sessions this mission created in the other services (the mission thread's): the only
  // ones it drops when it ends. A session of its id that another client made is left alone.
  bool owns_world = false, owns_map = false, owns_graph = false;
  // The name of its sessions there: its id, or — another client holds a session of that name (a
  // killed mission service's, before a restart without state_dir began the ids again) — its id
  // with "~2", "~3", …. Set under mu before the sessions are made.
  std::string session;
  std::thread::id runner;  // the thread running the mission, set (under mu) when it starts
  CallCancel llm_cancel;   // a Stop cancels the model's decision in flight

  // Appends an event (with the mission's lock held by the caller).
  void AddLocked(MissionEvent::Kind kind, std::string message,
                 std::shared_ptr<const PreferenceAck> preference = nullptr) {
    MissionEvent e;
    e.kind = kind;
    e.step = snap.step;
    e.state = snap.state;
    e.pose = snap.pose;
    e.decision = snap.last_decision;
    e.travel_distance = snap.travel_distance;
    e.explored_ratio = snap.explored_ratio;
    e.message = std::move(message);
    e.preference = std::move(preference);
    events.push_back(std::move(e));
  }
  void SetStateLocked(MissionState s, std::string message) {
    if (snap.state == s && snap.message == message) return;
    snap.state = s;
    snap.message = message;
    AddLocked(IsFinal(s) ? MissionEvent::Kind::kFinished : MissionEvent::Kind::kStateChanged,
              std::move(message));
    cv.notify_all();
  }
  void Notify() {
    std::lock_guard<std::recursive_mutex> lock(notify_mu);
    std::vector<std::function<void()>> fns;
    std::vector<MissionEvent> fresh;
    {
      std::lock_guard<std::mutex> l(mu);
      for (auto& [t, f] : listeners) fns.push_back(f);
      if (on_event) fresh.assign(events.begin() + reported, events.end());
      reported = events.size();
    }
    for (const MissionEvent& e : fresh) on_event(id, e);
    for (auto& f : fns) f();
  }
  std::function<void(const std::string&, const MissionEvent&)> on_event;
  size_t reported = 0;  // events already passed to on_event
};

MissionManager::MissionManager(MissionPorts ports, MissionManagerOptions options)
    : ports_(ports), options_(options), next_id_(std::max(1, options.first_mission_number)) {}

MissionManager::~MissionManager() {
  std::vector<std::shared_ptr<Mission>> all;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, m] : missions_) all.push_back(m);
  }
  for (auto& m : all) {
    {
      std::lock_guard<std::mutex> l(m->mu);
      m->stop_requested = true;
      m->cv.notify_all();
    }
    m->llm_cancel.Cancel();
  }
  for (auto& m : all) {
    // Taken out under the lock: a mission's own wind-up (ReapExited) may take it meanwhile.
    std::thread t;
    {
      std::lock_guard<std::mutex> lock(mu_);
      t = std::move(m->thread);
    }
    if (t.joinable()) t.join();
  }
}

absl::StatusOr<std::shared_ptr<MissionManager::Mission>> MissionManager::Find(
    const std::string& id) const {
  if (id.empty()) return absl::InvalidArgumentError("mission_id: must not be empty");
  std::lock_guard<std::mutex> lock(mu_);
  auto it = missions_.find(id);
  if (it == missions_.end()) {
    if (forgotten_.count(id)) {
      return absl::NotFoundError(absl::StrCat(
          "mission '", id, "' ended and is no longer kept in memory (the last ",
          options_.max_finished_kept,
          " ended missions are: max_finished_kept); GetMission and ListMissions have its summary, "
          "and with state_dir its whole record is on disk"));
    }
    int n = 0;
    if (absl::StartsWith(id, "m-") && absl::SimpleAtoi(id.substr(2), &n) && n > 0 && n < next_id_ &&
        absl::StrFormat("m-%04d", n) == id) {
      return absl::NotFoundError(
          absl::StrCat("mission '", id,
                       "' is no longer remembered (the service keeps the last max_records "
                       "ended missions; ListMissions shows them)"));
    }
    return absl::NotFoundError(
        absl::StrCat("unknown mission '", Utf8Abbrev(id), "' (ListMissions shows them)"));
  }
  return it->second;
}

absl::StatusOr<std::shared_ptr<MissionManager::Mission>> MissionManager::FindToChange(
    const std::string& id) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto it = forgotten_.find(id); it != forgotten_.end()) {
      return absl::FailedPreconditionError(absl::StrCat("mission '", id, "' has already ended (",
                                                        MissionStateName(it->second.state), ")"));
    }
  }
  return Find(id);
}

void MissionManager::ForgetSummaries(const std::vector<std::string>& ids) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const std::string& id : ids) {
    // One still kept whole keeps no summary when it is forgotten later.
    if (forgotten_.erase(id) == 0 && missions_.count(id)) unsummarized_.insert(id);
  }
}

bool MissionManager::Forgotten(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  return forgotten_.count(id) > 0;
}

absl::StatusOr<std::string> MissionManager::Start(const MissionSpec& spec,
                                                  const std::function<bool()>& abandoned) {
  if (!spec.world.seed && spec.world.map_path.empty()) {
    return absl::InvalidArgumentError("world: give a map_path or a generator_seed");
  }
  const std::vector<std::string>& names = PlannerNames();
  if (spec.planner == "llm") {
    if (ports_.prompt == nullptr || ports_.llm == nullptr) {
      return absl::FailedPreconditionError(
          "planner: the llm planner needs the prompt and llm_gateway services, which this "
          "mission service was not given");
    }
  } else if (std::find(names.begin(), names.end(), spec.planner) == names.end()) {
    absl::StatusOr<std::unique_ptr<PlannerInterface>> p = CreatePlanner(spec.planner, {});
    return absl::InvalidArgumentError(
        absl::StrCat("planner: ", p.status().message(), ", or llm (a language model decides)"));
  }
  if (spec.max_moves < 1 || spec.max_moves > 100000) {
    return absl::InvalidArgumentError("limits.max_moves: must be in 1..100000");
  }
  if (spec.step_interval_ms < 0 || spec.step_interval_ms > 10000) {
    return absl::InvalidArgumentError("limits.step_interval_ms: must be in 0..10000");
  }
  if (spec.done_remaining_cells < 0) {
    return absl::InvalidArgumentError("limits.done_remaining_cells: must not be negative");
  }
  if (spec.mapping_backend != "grid" && spec.mapping_backend != "octomap") {
    return absl::InvalidArgumentError(absl::StrCat("mapping_backend: unknown backend '",
                                                   Utf8Abbrev(spec.mapping_backend),
                                                   "'; known: grid, octomap"));
  }
  if (absl::Status s = CheckPreferenceText(spec.preference); !s.ok()) return s;
  auto closing = [] {
    return absl::UnavailableError(
        "the mission service is shutting down; no mission was started (start it again once the "
        "service is back)");
  };
  auto full = [this] {  // with mu_ held
    return absl::ResourceExhaustedError(
        absl::StrCat(running_,
                     " missions are running, the most this service takes (max_running_missions); "
                     "stop one (Stop) or wait for one to end"));
  };
  {
    // Before the map is loaded or a model asked (checked again when the mission is added).
    std::lock_guard<std::mutex> lock(mu_);
    if (closing_) return closing();
    if (running_ >= options_.max_running) return full();
  }
  // A map file that does not load is the caller's mistake: say so now, not as a failed mission.
  // (Only when the simulation answers; while it is unreachable the mission starts and retries.)
  if (!spec.world.map_path.empty()) {
    const std::string probe = absl::StrCat("probe-", probes_.fetch_add(1));
    absl::StatusOr<WorldSummary> w = ports_.simulation->CreateWorld(probe, spec.world, spec.motion);
    if (w.ok()) {
      (void)ports_.simulation->DropWorld(probe);
    } else if (w.status().code() == absl::StatusCode::kInvalidArgument ||
               w.status().code() == absl::StatusCode::kNotFound) {
      return absl::InvalidArgumentError(absl::StrCat("world.map_path: ", w.status().message()));
    }
  }
  // Last, as it may ask a model: what the mission will act on.
  std::shared_ptr<const PreferenceAck> preference;
  if (!spec.preference.empty()) {
    PreferenceAck ack;
    if (spec.planner == "compiled") {
      absl::StatusOr<PreferenceAck> compiled = Compile(spec.preference);
      if (!compiled.ok()) return compiled.status();
      ack = std::move(*compiled);
    } else {
      ack.text = spec.preference;
      ack.understood = UncompiledUnderstood(spec.planner, spec.preference, 1);
    }
    ack.applies_from_step = 1;
    preference = std::make_shared<const PreferenceAck>(std::move(ack));
  }
  if (abandoned && abandoned()) {
    return absl::CancelledError(
        "the caller gave up (deadline or cancel) while the preference was compiled; no mission "
        "was started");
  }
  // Its place among the running and its number together (a call refused for want of a place
  // takes no number: concurrent refusals skipped numbers); the number kept by the records before
  // the id is handed out (one they could not keep is skipped, not handed out).
  int number;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closing_) return closing();
    if (running_ >= options_.max_running) return full();
    ++running_;
    number = next_id_++;
  }
  if (options_.reserve_number) {
    if (absl::Status s = options_.reserve_number(number); !s.ok()) {
      std::lock_guard<std::mutex> lock(mu_);
      --running_;
      return s;
    }
  }
  auto m = std::make_shared<Mission>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closing_) {
      --running_;
      return closing();
    }
    // Everything set before the mission is visible to other calls (and to its thread).
    m->id = absl::StrFormat("m-%04d", number);
    m->session = m->id;
    if (preference && preference->structured) m->preference = preference;
    m->started_with = std::move(preference);
    m->spec = spec;
    m->on_event = options_.on_event;
    m->snap.id = m->id;
    m->snap.planner = spec.planner;
    m->snap.preference = spec.preference;
    m->snap.max_moves = spec.max_moves;
    m->snap.world = spec.world.seed ? GeneratedWorldName(*spec.world.seed) : spec.world.map_path;
    missions_[m->id] = m;
    m->thread = std::thread([this, m] { Run(m); });
  }
  ReapExited();
  return m->id;
}

void MissionManager::ReapExited() {
  std::vector<std::thread> exited;
  std::vector<std::shared_ptr<Mission>> forgotten;
  {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::pair<int, std::string>> ended;  // (number, id), to forget the oldest first
    for (auto& [id, m] : missions_) {
      if (!m->exited.load()) continue;
      if (m->thread.joinable()) exited.push_back(std::move(m->thread));
      ended.emplace_back(std::atoi(id.c_str() + 2), id);
    }
    std::sort(ended.begin(), ended.end());
    const int keep = options_.max_finished_kept;
    for (size_t i = 0; keep >= 0 && ended.size() - i > static_cast<size_t>(keep); ++i) {
      std::shared_ptr<Mission>& m = missions_[ended[i].second];
      {
        std::lock_guard<std::mutex> l(m->mu);
        if (!m->listeners.empty()) continue;  // a watcher still reads it: later
        MissionSnapshot summary = m->snap;
        summary.last_decision.llm = nullptr;
        if (unsummarized_.erase(m->id) == 0) forgotten_[m->id] = std::move(summary);
      }
      forgotten.push_back(std::move(m));
      missions_.erase(ended[i].second);
    }
    if (options_.max_summaries >= 0) {
      // The oldest first (by number: "m-10000" sorts before "m-9999").
      std::vector<std::pair<int, std::string>> kept;
      for (const auto& [id, summary] : forgotten_) kept.emplace_back(std::atoi(id.c_str() + 2), id);
      std::sort(kept.begin(), kept.end());
      for (size_t i = 0; kept.size() - i > static_cast<size_t>(options_.max_summaries); ++i) {
        forgotten_.erase(kept[i].second);
      }
    }
  }
  // Threads that have left Run: joining them takes no time and frees their stacks.
  for (std::thread& t : exited) t.join();
}

template <typename F>
auto MissionManager::Retry(Mission& m, const char* what, F&& f) -> decltype(f()) {
  for (;;) {
    auto r = f();
    const absl::Status& s = StatusOf(r);
    if (s.ok() || !Retryable(s)) {
      if (s.ok()) {
        std::lock_guard<std::mutex> l(m.mu);
        if (m.snap.state == MissionState::kDegraded) {
          m.SetStateLocked(MissionState::kRunning, absl::StrCat(what, " is reachable again"));
        }
      }
      return r;
    }
    {
      std::unique_lock<std::mutex> l(m.mu);
      m.SetStateLocked(MissionState::kDegraded,
                       absl::StrCat(what, " unreachable: ", s.message(), "; retrying"));
      l.unlock();
      m.Notify();
      l.lock();
      m.cv.wait_for(l, std::chrono::milliseconds(options_.retry_ms),
                    [&] { return m.stop_requested || m.retry_now; });
      m.retry_now = false;
      if (m.stop_requested) return absl::CancelledError("stopped");
    }
  }
}

void MissionManager::Run(std::shared_ptr<Mission> m) {
  {
    std::lock_guard<std::mutex> l(m->mu);
    m->runner = std::this_thread::get_id();
  }
  const absl::Status s = RunLoop(*m);
  {
    std::lock_guard<std::mutex> l(m->mu);
    if (!s.ok() && !IsFinal(m->snap.state)) {
      if (s.code() == absl::StatusCode::kCancelled && m->stop_requested) {
        m->SetStateLocked(MissionState::kStopped, m->stop_reason);
      } else {
        m->SetStateLocked(MissionState::kFailed, std::string(s.message()));
      }
    }
  }
  // Keep the final picture's inputs, then release the sessions in the other services.
  std::string session;
  {
    std::lock_guard<std::mutex> l(m->mu);
    session = m->session;
  }
  absl::StatusOr<Grid> belief = ports_.mapping->Belief(session);
  absl::StatusOr<GraphView> graph = ports_.graph->Graph(session, false);
  {
    std::lock_guard<std::mutex> l(m->mu);
    if (belief.ok()) {
      m->final_belief = std::move(*belief);
    } else if (m->mirror_belief) {
      m->final_belief = std::move(m->mirror_belief);
    }
    m->mirror_belief.reset();
    if (graph.ok()) {
      for (const NodeView& n : graph->nodes)
        m->final_nodes.push_back({n.position, n.utility, n.visited});
    }
  }
  if (m->owns_graph) (void)ports_.graph->DropGraph(session);
  if (m->owns_map) (void)ports_.mapping->DropMap(session);
  if (m->owns_world) (void)ports_.simulation->DropWorld(session);
  {
    std::lock_guard<std::mutex> l(m->mu);
    m->finished = true;
    m->cv.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    --running_;
  }
  m->Notify();
  ReapExited();      // the missions that ended before this one (never itself: still running)
  m->exited = true;  // the last it does: from here its thread touches nothing
}

namespace {

// A service answered NOT_FOUND for the mission's session: it lost its state (it restarted).
bool LostSession(const absl::Status& s) {
  return s.code() == absl::StatusCode::kNotFound &&
         s.message().find("unknown session") != absl::string_view::npos;
}

// What the mission keeps to rebuild a service's session by replay: everything is deterministic
// given the moves, so a restarted simulation, mapping or graph service gets back exactly the
// state it lost (a randomised planner restarts its random stream, nothing else differs).
struct History {
  WorldSummary world;
  std::optional<Grid> ground_truth;
  Grid initial_belief;                     // after the start scans
  Grid belief;                             // the current belief (a mirror of mapping's)
  std::vector<Point2> poses;               // poses[0] = start, poses[i] = after step i
  std::vector<std::vector<Point2>> paths;  // paths[i - 1]: the path followed in step i
  std::vector<BeliefDelta> deltas;         // deltas[i - 1]: the cells step i changed
};

BeliefDelta Diff(const Grid& before, const Grid& after) {
  BeliefDelta d;
  for (size_t i = 0; i < after.cells().size(); ++i) {
    if (before.cells()[i] != after.cells()[i]) d.Add(static_cast<uint32_t>(i), after.cells()[i]);
  }
  return d;
}

}  // namespace

absl::Status MissionManager::RunLoop(Mission& m) {
  std::string id = m.id;  // the sessions' name (Mission::session)
  const MissionSpec& spec = m.spec;
  History h;
  // However the loop ends, keep its copy of the belief (Run falls back on it).
  struct KeepMirror {
    Mission& m;
    const History& h;
    ~KeepMirror() {
      if (h.belief.width() == 0) return;
      std::lock_guard<std::mutex> l(m.mu);
      m.mirror_belief = h.belief;
    }
  } keep_mirror{m, h};
  absl::StatusOr<BeliefBackendTraits> backend = TraitsOfBeliefBackend(spec.mapping_backend);
  if (!backend.ok()) return backend.status();
  // With the llm planner the mission decides (prompt → gateway); the graph only keeps up.
  const bool llm = spec.planner == "llm";
  const std::string graph_planner = llm ? kNoPlanner : spec.planner;
  LlmPolicy policy;

  // The preference in force: the words, and the compiled planner's structured form (may be null).
  auto CurrentPreference = [&] {
    std::lock_guard<std::mutex> l(m.mu);
    return std::pair{m.snap.preference, m.preference ? m.preference->structured : nullptr};
  };
  // Creates the mission's session in a service, with retries. A session of its id found at the
  // first try is another client's (the ids are predictable): left alone (`taken`; the mission
  // takes the next name). One found after a try whose reply was lost is the mission's own:
  // dropped and made again (for its reply).
  bool taken = false;  // a create found another client's session of the name
  auto create = [&](const char* service, bool& owned, auto&& make,
                    auto&& drop) -> decltype(make()) {
    bool unanswered = false;
    auto r = Retry(m, service, [&] {
      auto x = make();
      if (StatusOf(x).code() == absl::StatusCode::kAlreadyExists && unanswered) {
        (void)drop();
        x = make();
      }
      if (Retryable(StatusOf(x))) unanswered = true;
      return x;
    });
    if (StatusOf(r).ok() || unanswered) owned = true;
    if (StatusOf(r).code() == absl::StatusCode::kAlreadyExists) {
      taken = true;
      return absl::FailedPreconditionError(
          absl::StrCat(service, " already holds a session '", id,
                       "' that this mission did not create (another client's?); it is left as it "
                       "is"));
    }
    return r;
  };
  // The graph session, with the preference in force now (the compiled planner's stages start
  // over when it is rebuilt).
  auto create_graph = [&] {
    const auto [text, structured] = CurrentPreference();
    return create(
        "graph", m.owns_graph,
        [&] {
          return ports_.graph->CreateGraph(id, graph_planner, spec.seed, h.ground_truth, text,
                                           structured.get());
        },
        [&] { return ports_.graph->DropGraph(id); });
  };
  auto note = [&](const std::string& text) {
    {
      std::lock_guard<std::mutex> l(m.mu);
      m.AddLocked(MissionEvent::Kind::kStateChanged, text);
    }
    m.Notify();
  };
  // Rebuilds one service's session from the history.
  auto recover = [&](const std::string& service) -> absl::Status {
    note(absl::StrCat(service,
                      " lost the mission's session (restarted, or it was unused for "
                      "session_idle_s); rebuilding it from the ",
                      h.paths.size(), " steps so far"));
    if (service == "simulation") {
      absl::StatusOr<WorldSummary> w = Retry(m, "simulation", [&] {
        return ports_.simulation->CreateWorld(id, spec.world, spec.motion);
      });
      if (!w.ok()) return w.status();
      for (const std::vector<Point2>& path : h.paths) {
        absl::StatusOr<FollowResult> f =
            Retry(m, "simulation", [&] { return ports_.simulation->Follow(id, path, false, 0); });
        if (!f.ok()) return f.status();
      }
      return absl::OkStatus();
    }
    if (service == "mapping") {
      return Retry(m, "mapping", [&] {
        return ports_.mapping->CreateMap(id, spec.mapping_backend, h.world.width, h.world.height,
                                         h.world.origin_x, h.world.origin_y, &h.belief);
      });
    }
    if (absl::Status st = create_graph(); !st.ok()) return st;
    absl::StatusOr<GraphUpdate> u = Retry(m, "graph", [&] {
      return ports_.graph->Update(id, h.initial_belief, h.poses[0], false, 0);
    });
    for (size_t i = 0; u.ok() && i < h.deltas.size(); ++i) {
      u = Retry(m, "graph", [&] {
        return ports_.graph->UpdateDelta(id, h.deltas[i], h.poses[i + 1], false, 0);
      });
    }
    return u.status();
  };
  // A port call with retries while the service is unreachable, and one rebuild of its session
  // if it comes back without it.
  auto call = [&](const char* service, auto&& f) -> decltype(f()) {
    auto r = Retry(m, service, f);
    if (StatusOf(r).ok() || !LostSession(StatusOf(r)) || h.poses.empty()) return r;
    if (absl::Status st = recover(service); !st.ok()) return st;
    return Retry(m, service, f);
  };

  // The sessions, under the mission's id or, where another client holds one of that name, the
  // next free name (its sessions are left alone).
  absl::StatusOr<WorldSummary> world;
  constexpr int kNames = 10;
  for (int k = 1;; ++k) {
    taken = false;
    world = create(
        "simulation", m.owns_world,
        [&] { return ports_.simulation->CreateWorld(id, spec.world, spec.motion); },
        [&] { return ports_.simulation->DropWorld(id); });
    absl::Status st = world.status();
    if (st.ok()) {
      h.world = *world;
      st = create(
          "mapping", m.owns_map,
          [&] {
            return ports_.mapping->CreateMap(id, spec.mapping_backend, world->width, world->height,
                                             world->origin_x, world->origin_y, nullptr);
          },
          [&] { return ports_.mapping->DropMap(id); });
    }
    if (st.ok() && spec.planner == "optimal") {
      absl::StatusOr<Grid> g =
          Retry(m, "simulation", [&] { return ports_.simulation->GroundTruth(id); });
      if (g.ok()) h.ground_truth = std::move(*g);
      st = g.status();
    }
    if (st.ok()) st = create_graph();
    if (st.ok()) break;
    if (!taken || k == kNames) return st;
    // Ours made under this name go; the next name.
    if (m.owns_map) (void)ports_.mapping->DropMap(id);
    if (m.owns_world) (void)ports_.simulation->DropWorld(id);
    m.owns_world = m.owns_map = false;
    const std::string next = absl::StrCat(m.id, "~", k + 1);
    note(absl::StrCat(st.message(), "; this mission's sessions are '", next, "'"));
    id = next;
    std::lock_guard<std::mutex> l(m.mu);
    m.session = id;
  }
  absl::StatusOr<SenseResult> sense =
      Retry(m, "simulation", [&] { return ports_.simulation->Sense(id); });
  if (!sense.ok()) return sense.status();
  // The original applies the start scan twice; harmless, kept so trajectories match the benchmark.
  absl::StatusOr<MapCounts> counts = Retry(m, "mapping", [&] {
    return ports_.mapping->Integrate(id, {sense->scan, sense->scan}, nullptr, 1);
  });
  if (!counts.ok()) return counts.status();
  Point2 pose = sense->pose;
  absl::StatusOr<Grid> initial = Retry(m, "mapping", [&] { return ports_.mapping->Belief(id); });
  if (!initial.ok()) return initial.status();
  h.initial_belief = *initial;
  h.belief = std::move(*initial);
  // The graph keeps its own copy of the belief: the first update carries the whole grid, later
  // ones only the cells the scans changed, and each plans the next move in the same call.
  absl::StatusOr<GraphUpdate> update =
      Retry(m, "graph", [&] { return ports_.graph->Update(id, h.initial_belief, pose, !llm, 1); });
  if (!update.ok()) return update.status();
  h.poses.push_back(pose);
  int plan_preference_version = 0;

  {
    std::lock_guard<std::mutex> l(m.mu);
    m.world_free_cells = world->free_cells;
    m.snap.world = world->name;
    m.snap.pose = pose;
    m.snap.remaining_free_cells = world->free_cells - counts->free_cells;
    m.snap.explored_ratio = static_cast<double>(counts->free_cells) / world->free_cells;
    m.trajectory.push_back(pose);
    m.snap.state = MissionState::kRunning;
    // The preference in force: one changed while the mission was starting replaced the one it
    // was started with (the STARTED event after that change carried the old one).
    const bool changed = m.preference_version > 0;
    const std::string& words = changed ? m.snap.preference : spec.preference;
    m.AddLocked(MissionEvent::Kind::kStarted,
                absl::StrCat("exploring ", world->name, " with ", spec.planner,
                             words.empty() ? "" : "; preference: " + words,
                             changed ? " (changed while starting)" : ""),
                !changed        ? m.started_with
                : words.empty() ? nullptr
                                : m.last_change);
  }
  m.Notify();

  auto next_step_at = std::chrono::steady_clock::now();
  for (;;) {
    {
      std::unique_lock<std::mutex> l(m.mu);
      if (spec.step_interval_ms > 0) {
        // One step per interval from the last one; after a pause or an outage the pace starts
        // afresh (it does not run the missed steps back to back to catch up).
        next_step_at = std::max(next_step_at + std::chrono::milliseconds(spec.step_interval_ms),
                                std::chrono::steady_clock::now());
        m.cv.wait_until(l, next_step_at, [&] { return m.stop_requested; });
      }
      if (m.pause_requested && m.snap.state == MissionState::kRunning) {
        m.SetStateLocked(MissionState::kPaused, "paused on request");
        l.unlock();
        m.Notify();
        l.lock();
      }
      m.cv.wait(l, [&] { return m.stop_requested || !m.pause_requested; });
      if (m.stop_requested) {
        m.SetStateLocked(MissionState::kStopped, m.stop_reason);
        return absl::OkStatus();
      }
      if (m.snap.state == MissionState::kPaused) {
        m.SetStateLocked(MissionState::kRunning, "resumed");
      }
      if (m.snap.step >= spec.max_moves) {
        m.SetStateLocked(MissionState::kFailed,
                         absl::StrCat("move cap of ", spec.max_moves, " reached with ",
                                      m.snap.remaining_free_cells, " free cells unexplored"));
        return absl::OkStatus();
      }
    }
    // The plan came with the last update unless the preference changed since, or the graph was
    // rebuilt without one: then plan anew.
    absl::StatusOr<PlanResult> plan = absl::UnknownError("no plan");
    int version;
    // The preference this decision uses, read with its version: a SetPreference from here on
    // applies from the next decision, as its reply says.
    std::string preference_text;
    std::shared_ptr<const StructuredPreference> preference_structured;
    {
      std::lock_guard<std::mutex> l(m.mu);
      version = m.preference_version;
      preference_text = m.snap.preference;
      preference_structured = m.preference ? m.preference->structured : nullptr;
      m.deciding = true;  // this decision uses `version`; a newer preference waits for the next
    }
    std::shared_ptr<const LlmExchange> exchange;
    if (llm) {
      if (version != plan_preference_version) policy.Forget();  // a new preference: ask anew
      absl::StatusOr<GraphView> view = call("graph", [&] { return ports_.graph->Graph(id, true); });
      if (!view.ok()) return view.status();
      LlmPolicy::Context ctx{*view, pose};
      {
        std::lock_guard<std::mutex> l(m.mu);
        ctx.preference = preference_text;
        ctx.explored_ratio = m.snap.explored_ratio;
        ctx.step = m.snap.step;
      }
      ctx.path_history = h.poses;
      ctx.bounds = BoundsOf(h.belief);
      const auto t0 = std::chrono::steady_clock::now();
      absl::StatusOr<LlmStep> st = policy.Next(
          ctx,
          [&](const PromptInput& in) {
            return call("prompt", [&] { return ports_.prompt->Compose(in); });
          },
          [&](const DecideInput& in) {
            return call("llm", [&] { return ports_.llm->Decide(in, &m.llm_cancel); });
          });
      if (!st.ok()) return st.status();
      PlanResult p;
      p.target = st->next;
      p.path = {pose};
      if (!(st->next == pose)) p.path.push_back(st->next);
      p.reason = st->asked && !st->decision.reasoning.empty()
                     ? absl::StrCat(st->reason, ": ", st->decision.reasoning)
                     : st->reason;
      p.decision_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (st->asked && !st->prompt.candidates.empty()) {
        exchange = std::make_shared<const LlmExchange>(
            LlmExchange{std::move(st->prompt), std::move(st->decision)});
      }
      plan = std::move(p);
    } else if (update->plan && version == plan_preference_version) {
      plan = *update->plan;
    } else {
      if (spec.planner == "compiled" && version != plan_preference_version) {
        absl::StatusOr<std::string> understood = call("graph", [&] {
          return ports_.graph->SetPreference(id, preference_text, preference_structured.get());
        });
        if (!understood.ok()) return understood.status();
      }
      plan = call("graph", [&] { return ports_.graph->Plan(id); });
      if (!plan.ok()) return plan.status();
    }
    plan_preference_version = version;
    // Moves, integrations and graph updates are numbered (a retry repeats the number: applied
    // once however often it is sent; the start's integration and update are number 1); the
    // replays that rebuild a session are not.
    const uint64_t move_number = h.paths.size() + 1;
    absl::StatusOr<FollowResult> follow = call("simulation", [&] {
      return ports_.simulation->Follow(id, plan->path, backend->needs_rays, move_number);
    });
    if (!follow.ok()) return follow.status();
    pose = follow->pose;
    BeliefDelta changes;
    if (backend->first_seen_rule) {
      // The graph need not wait for the mapping service: with this backend a scan changes the
      // belief by the grid rule, which the mission applies to its own copy. Mapping integrates
      // the same scans meanwhile, and its answer must confirm the change.
      for (const Scan& scan : follow->scans) IntegrateFirstSeen(scan, &h.belief, &changes);
      BeliefDelta confirmed;
      std::future<absl::StatusOr<MapCounts>> integrating =
          ports_.mapping->StartIntegrate(id, follow->scans, &confirmed, move_number + 1);
      update = call("graph", [&] {
        return ports_.graph->UpdateDelta(id, changes, pose, !llm, move_number + 1);
      });
      counts = integrating.get();
      if (!counts.ok() || confirmed.index != changes.index || confirmed.value != changes.value) {
        // The first try failed (the service is down or lost the session) or its reply was lost:
        // integrate again (the same number: not applied twice) and compare the whole belief with
        // the copy.
        if (!counts.ok()) {
          counts = call("mapping", [&] {
            return ports_.mapping->Integrate(id, follow->scans, nullptr, move_number + 1);
          });
          if (!counts.ok()) return counts.status();
        }
        absl::StatusOr<Grid> belief = call("mapping", [&] { return ports_.mapping->Belief(id); });
        if (!belief.ok()) return belief.status();
        if (BeliefDelta fix = Diff(h.belief, *belief); !fix.index.empty()) {
          return absl::InternalError(absl::StrCat(
              "mapping's belief differs from the grid rule in ", fix.index.size(),
              " cells after step ", h.paths.size() + 1, " (backend '", spec.mapping_backend, "')"));
        }
      }
    } else {
      int attempts = 0;
      counts = call("mapping", [&] {
        ++attempts;
        changes = {};
        return ports_.mapping->Integrate(id, follow->scans, &changes, move_number + 1);
      });
      if (!counts.ok()) return counts.status();
      if (attempts > 1) {
        // A retry answers the first try's changes if that was applied (numbered), but the
        // session may have been rebuilt in between (a restarted service): read the belief back
        // and send the graph exactly what changed since the copy.
        absl::StatusOr<Grid> belief = call("mapping", [&] { return ports_.mapping->Belief(id); });
        if (!belief.ok()) return belief.status();
        changes = Diff(h.belief, *belief);
      }
      for (size_t k = 0; k < changes.index.size(); ++k) {
        h.belief.mutable_cells()[changes.index[k]] = changes.value[k];
      }
      update = call("graph", [&] {
        return ports_.graph->UpdateDelta(id, changes, pose, !llm, move_number + 1);
      });
    }
    if (!update.ok()) return update.status();
    h.paths.push_back(plan->path);
    h.deltas.push_back(std::move(changes));
    h.poses.push_back(pose);

    std::unique_lock<std::mutex> l(m.mu);
    MissionSnapshot& s = m.snap;
    ++s.step;
    m.deciding = false;
    s.pose = pose;
    s.travel_distance = follow->travel_distance;
    s.mission_time_s = follow->mission_time_s;
    s.remaining_free_cells = m.world_free_cells - counts->free_cells;
    s.explored_ratio = static_cast<double>(counts->free_cells) / m.world_free_cells;
    s.last_decision = {plan->target, plan->reason, plan->decision_ms, exchange};
    if (exchange) {
      m.llm_steps.push_back({s.step, exchange});
      m.llm_calls += exchange->decision.llm_calls;
      m.llm_fallbacks += exchange->decision.fallback ? 1 : 0;
    }
    m.trajectory.push_back(pose);
    m.decision_ms.push_back(plan->decision_ms);
    m.AddLocked(MissionEvent::Kind::kStep, "");
    if (s.remaining_free_cells <= spec.done_remaining_cells) {
      m.coverage_distance = s.travel_distance;
      m.coverage_step = s.step;
      m.SetStateLocked(MissionState::kSucceeded,
                       absl::StrFormat("explored: %d free cells left unseen (done at <= %d)",
                                       s.remaining_free_cells, spec.done_remaining_cells));
      return absl::OkStatus();
    }
    if (update->utility_done) {
      m.SetStateLocked(MissionState::kFailed,
                       absl::StrFormat("no reachable frontier left with %d free cells unseen",
                                       s.remaining_free_cells));
      return absl::OkStatus();
    }
    l.unlock();
    m.Notify();
  }
}

absl::StatusOr<PreferenceAck> MissionManager::Compile(const std::string& text) const {
  PreferenceAck ack;
  ack.text = text;
  std::optional<StructuredPreference> structured;
  if (ports_.llm != nullptr) {
    absl::StatusOr<PreferenceCompileOutput> c = ports_.llm->CompilePreference(text);
    if (c.ok()) {
      if (absl::Status valid = ValidatePreference(c->structured); valid.ok()) {
        structured = std::move(c->structured);
        ack.source = c->source;
        ack.fallback = c->fallback;
        ack.fallback_reason = c->fallback_reason;
      } else {
        ack.fallback_reason =
            absl::StrCat("the gateway's structured preference is invalid: ", valid.message());
      }
    } else if (c.status().code() == absl::StatusCode::kInvalidArgument) {
      return c.status();  // neither the model nor the rule compiler could use the words
    } else {
      ack.fallback_reason = absl::StrCat(
          "the llm gateway could not compile it: ", absl::StatusCodeToString(c.status().code()),
          ": ", c.status().message());
    }
    if (!structured) {
      spdlog::warn("mission: the rule compiler compiles the preference: {}", ack.fallback_reason);
      ack.fallback = true;
    }
  }
  if (!structured) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    if (!p.ok()) return p.status();
    // The graph takes only valid structured forms: say so here, not in the middle of the loop.
    if (absl::Status valid = ValidatePreference(*p); !valid.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("preference: ", valid.message()));
    }
    structured = std::move(*p);
    ack.source = "rules";
  }
  ack.understood = structured->Understood();
  ack.structured = std::make_shared<const StructuredPreference>(std::move(*structured));
  return ack;
}

absl::StatusOr<PreferenceAck> MissionManager::SetPreference(const std::string& id,
                                                            const std::string& text) {
  absl::StatusOr<std::shared_ptr<Mission>> found = FindToChange(id);
  if (!found.ok()) return found.status();
  Mission& m = **found;
  // Each change is an event the mission keeps (with its words, up to 4,000 bytes): a flood of
  // them grew the service by 12 KB a call, without end.
  constexpr int kMaxPreferenceChanges = 256;
  auto ended = [&]() -> absl::Status {
    if (IsFinal(m.snap.state)) {
      return absl::FailedPreconditionError(
          absl::StrCat("mission '", id, "' has ended (", MissionStateName(m.snap.state), ")"));
    }
    if (m.preference_version >= kMaxPreferenceChanges) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "mission '", id, "' has taken ", kMaxPreferenceChanges,
          " preference changes, the most one mission takes; start a new mission to go on"));
    }
    return absl::OkStatus();
  };
  // Words that cannot be a preference at all are refused for every planner (empty clears it).
  if (absl::Status s = CheckPreferenceText(text); !s.ok()) return s;
  std::lock_guard<std::mutex> serial(m.set_preference_mu);
  {
    std::lock_guard<std::mutex> l(m.mu);
    if (absl::Status s = ended(); !s.ok()) return s;
  }
  // The compiled planner acts on the structured form: words that name nothing are refused.
  PreferenceAck ack;
  ack.text = text;
  const bool compiled = m.spec.planner == "compiled" && !text.empty();
  if (compiled) {
    absl::StatusOr<PreferenceAck> c = Compile(text);
    if (!c.ok()) return c.status();
    ack = std::move(*c);
  }
  {
    std::lock_guard<std::mutex> l(m.mu);
    if (absl::Status s = ended(); !s.ok()) return s;  // it ended while the words were compiled
    m.snap.preference = text;
    ++m.preference_version;
    // The decision in flight (if any) already read the old preference.
    ack.applies_from_step = m.snap.step + (m.deciding ? 2 : 1);
    if (!compiled)
      ack.understood = UncompiledUnderstood(m.snap.planner, text, ack.applies_from_step);
    auto shared = std::make_shared<const PreferenceAck>(ack);
    m.preference = compiled ? shared : nullptr;
    m.last_change = shared;
    m.AddLocked(MissionEvent::Kind::kPreferenceChanged,
                absl::StrCat("from step ", ack.applies_from_step, ": ", text), std::move(shared));
  }
  m.Notify();
  return ack;
}

absl::StatusOr<MissionSnapshot> MissionManager::Pause(const std::string& id) {
  absl::StatusOr<std::shared_ptr<Mission>> m = FindToChange(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  const MissionState st = (*m)->snap.state;
  if (st != MissionState::kRunning && st != MissionState::kStarting &&
      st != MissionState::kDegraded) {
    return absl::FailedPreconditionError(absl::StrCat(
        "mission '", id, "' is ", MissionStateName(st), "; only a running mission can be paused"));
  }
  (*m)->pause_requested = true;
  return Requested((*m)->snap, "pause requested: the mission pauses before its next step");
}

absl::StatusOr<MissionSnapshot> MissionManager::Resume(const std::string& id) {
  absl::StatusOr<std::shared_ptr<Mission>> m = FindToChange(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  const MissionState st = (*m)->snap.state;
  if (st != MissionState::kPaused && st != MissionState::kDegraded && !(*m)->pause_requested) {
    return absl::FailedPreconditionError(
        absl::StrCat("mission '", id, "' is ", MissionStateName(st),
                     "; only a paused or degraded mission can be resumed"));
  }
  (*m)->pause_requested = false;
  (*m)->retry_now = true;
  (*m)->cv.notify_all();
  return Requested((*m)->snap, st == MissionState::kDegraded
                                   ? "retry requested: the mission tries the service again now"
                                   : "resume requested: the mission goes on with its next step");
}

absl::StatusOr<MissionSnapshot> MissionManager::Stop(const std::string& id) {
  absl::StatusOr<std::shared_ptr<Mission>> m = FindToChange(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  if (IsFinal((*m)->snap.state)) {
    return absl::FailedPreconditionError(absl::StrCat("mission '", id, "' has already ended (",
                                                      MissionStateName((*m)->snap.state), ")"));
  }
  (*m)->stop_requested = true;
  (*m)->cv.notify_all();
  (*m)->llm_cancel.Cancel();  // a model deciding now is not waited for
  return Requested((*m)->snap, "stop requested: the mission ends before its next step");
}

int MissionManager::StopAll(const std::string& reason, int timeout_ms) {
  std::vector<std::shared_ptr<Mission>> running;
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;  // no mission starts after these are stopped
    for (auto& [id, m] : missions_) running.push_back(m);
  }
  int stopped = 0;
  for (auto& m : running) {
    std::lock_guard<std::mutex> l(m->mu);
    if (IsFinal(m->snap.state) || m->stop_requested) continue;
    m->stop_requested = true;
    m->stop_reason = reason;
    m->cv.notify_all();
    m->llm_cancel.Cancel();
    ++stopped;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (auto& m : running) {
    std::unique_lock<std::mutex> l(m->mu);
    m->cv.wait_until(l, deadline, [&] { return m->finished; });
  }
  return stopped;
}

absl::StatusOr<MissionSnapshot> MissionManager::Get(const std::string& id) const {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto it = forgotten_.find(id); it != forgotten_.end()) return it->second;
    return m.status();
  }
  std::lock_guard<std::mutex> l((*m)->mu);
  return (*m)->snap;
}

std::vector<MissionSnapshot> MissionManager::List() const {
  std::vector<std::shared_ptr<Mission>> all;
  std::vector<MissionSnapshot> out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, m] : missions_) all.push_back(m);
    for (const auto& [id, summary] : forgotten_) out.push_back(summary);
  }
  for (auto& m : all) {
    std::lock_guard<std::mutex> l(m->mu);
    out.push_back(m->snap);
  }
  return out;
}

absl::StatusOr<MissionReport> MissionManager::Report(const std::string& id, bool picture) {
  absl::StatusOr<std::shared_ptr<Mission>> found = Find(id);
  if (!found.ok()) return found.status();
  Mission& m = **found;
  std::optional<Grid> belief;
  std::vector<RenderNode> nodes;
  std::string session;
  MissionReport r;
  {
    std::unique_lock<std::mutex> l(m.mu);
    // Between the final state and the end of Run, the mission keeps the final belief and then
    // releases its sessions: a report asked for then waits for that (a few calls), rather than
    // asking mapping for a session that may be gone by the time the call arrives. (Never on the
    // mission's own thread, which is the one that finishes it.)
    if (picture && IsFinal(m.snap.state) && !m.finished && std::this_thread::get_id() != m.runner) {
      m.cv.wait_for(l, std::chrono::seconds(30), [&] { return m.finished; });
    }
    r.status = m.snap;
    session = m.session;
    r.trajectory = m.trajectory;
    r.coverage_done_distance = m.coverage_distance;
    r.coverage_done_step = m.coverage_step;
    r.decision_ms_p50 = Percentile(m.decision_ms, 50);
    r.decision_ms_p99 = Percentile(m.decision_ms, 99);
    // The exchanges with the model (prompts of kilobytes each) only with the whole report: the
    // progress records on disk keep the figures and the counts.
    if (picture) r.llm_steps = m.llm_steps;
    r.llm_calls = m.llm_calls;
    r.llm_fallbacks = m.llm_fallbacks;
    if (!m.png.empty()) {
      if (picture) r.png = m.png;
      return r;
    }
    if (!picture) return r;
    belief = m.final_belief;
    nodes = m.final_nodes;
    // Ended without a belief (it failed before the first scan): the figures, no picture.
    if (m.finished && !belief) return r;
  }
  const bool ended = IsFinal(r.status.state) && belief.has_value();
  if (!belief) {
    absl::StatusOr<Grid> b = ports_.mapping->Belief(session);
    // No map yet (the mission is starting) or no more (it ended meanwhile, or mapping restarted
    // and the mission rebuilds it): the figures without the picture, as for an ended mission
    // whose belief is gone. Only a mapping service that cannot be reached fails the report.
    if (!b.ok() && (b.status().code() == absl::StatusCode::kNotFound ||
                    r.status.state == MissionState::kStarting)) {
      return r;
    }
    if (!b.ok())
      return absl::UnavailableError(absl::StrCat("belief for the report: ", b.status().message()));
    belief = std::move(*b);
    absl::StatusOr<GraphView> g = ports_.graph->Graph(session, false);
    if (g.ok()) {
      for (const NodeView& n : g->nodes) nodes.push_back({n.position, n.utility, n.visited});
    }
  }
  EpisodeRenderInput in;
  in.belief = &*belief;
  in.trajectory = r.trajectory;
  in.nodes = nodes;
  in.title = absl::StrFormat("%s  %s  %s  %.1f m  %d moves", r.status.id, r.status.world,
                             r.status.planner, r.status.travel_distance, r.status.step);
  absl::StatusOr<std::string> png = EncodeRgbPng(RenderEpisode(in));
  if (!png.ok()) return png.status();
  r.png = std::move(*png);
  if (ended) {
    std::lock_guard<std::mutex> l(m.mu);
    m.png = r.png;
  }
  return r;
}

absl::StatusOr<Grid> MissionManager::FinalBelief(const std::string& id) const {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  if (!(*m)->final_belief) {
    return absl::FailedPreconditionError(absl::StrCat("mission '", id, "' has not ended yet"));
  }
  return *(*m)->final_belief;
}

absl::StatusOr<std::vector<MissionEvent>> MissionManager::Events(const std::string& id, size_t from,
                                                                 bool* ended,
                                                                 size_t max_count) const {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  const auto& ev = (*m)->events;
  std::vector<MissionEvent> out;
  if (from < ev.size())
    out.assign(ev.begin() + from, ev.begin() + from + std::min(max_count, ev.size() - from));
  *ended = IsFinal((*m)->snap.state);
  return out;
}

absl::StatusOr<int> MissionManager::Subscribe(const std::string& id, std::function<void()> wake) {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) return m.status();
  std::lock_guard<std::mutex> l((*m)->mu);
  const int token = (*m)->next_token++;
  (*m)->listeners[token] = std::move(wake);
  return token;
}

void MissionManager::Unsubscribe(const std::string& id, int token) {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) return;
  std::lock_guard<std::recursive_mutex> n((*m)->notify_mu);
  std::lock_guard<std::mutex> l((*m)->mu);
  (*m)->listeners.erase(token);
}

bool MissionManager::WaitUntilEnded(const std::string& id, int timeout_ms) const {
  absl::StatusOr<std::shared_ptr<Mission>> m = Find(id);
  if (!m.ok()) return false;
  std::unique_lock<std::mutex> l((*m)->mu);
  return (*m)->cv.wait_for(l, std::chrono::milliseconds(timeout_ms),
                           [&] { return (*m)->finished; });
}

}  // namespace helm
