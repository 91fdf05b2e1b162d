// The mission loop's view of the other services ("ports"). Each has two implementations: an
// in-process one calling the service's core directly (benchmarks, tests, helm-all) and a gRPC
// client (production; every call carries a deadline). Errors are absl::Status with the codes of
// the services; UNAVAILABLE and DEADLINE_EXCEEDED mean "retry later".
#ifndef HELM_SERVICES_MISSION_PORTS_H_
#define HELM_SERVICES_MISSION_PORTS_H_

#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/graph/graph_core.h"
#include "services/llm_gateway/llm_core.h"
#include "services/mapping/mapping_core.h"
#include "services/prompt/prompt_core.h"
#include "services/simulation/simulation_core.h"

namespace helm {

// Cancels a port call in flight from another thread: a mission's Stop while a model decides
// (which may take minutes). Sticky: once cancelled, calls made with it are cancelled too.
class CallCancel {
 public:
  void Cancel() {
    std::lock_guard<std::mutex> l(mu_);
    cancelled_ = true;
    if (on_cancel_) on_cancel_();  // under the lock: Disarm waits for it
  }
  bool cancelled() const {
    std::lock_guard<std::mutex> l(mu_);
    return cancelled_;
  }
  // For ports, around a call: how to cancel it (must not block). False if already cancelled.
  bool Arm(std::function<void()> on_cancel) {
    std::lock_guard<std::mutex> l(mu_);
    if (cancelled_) return false;
    on_cancel_ = std::move(on_cancel);
    return true;
  }
  void Disarm() {
    std::lock_guard<std::mutex> l(mu_);
    on_cancel_ = nullptr;
  }

 private:
  mutable std::mutex mu_;
  bool cancelled_ = false;
  std::function<void()> on_cancel_;
};

class SimulationPort {
 public:
  virtual ~SimulationPort() = default;
  virtual absl::StatusOr<WorldSummary> CreateWorld(const std::string& session,
                                                   const WorldSpec& spec, MotionMode motion) = 0;
  virtual absl::StatusOr<SenseResult> Sense(const std::string& session) = 0;
  // With `rays` false, the scans come without their per-ray fields (see Scan). `sequence`
  // numbers the session's moves for safe retries (common/sequenced.h; 0: not numbered).
  virtual absl::StatusOr<FollowResult> Follow(const std::string& session,
                                              const std::vector<Point2>& path, bool rays,
                                              uint64_t sequence) = 0;
  virtual absl::StatusOr<Grid> GroundTruth(const std::string& session) = 0;
  virtual absl::Status DropWorld(const std::string& session) = 0;
};

class MappingPort {
 public:
  virtual ~MappingPort() = default;
  // With `initial`, the map starts from that belief (session recovery).
  virtual absl::Status CreateMap(const std::string& session, const std::string& backend, int width,
                                 int height, double origin_x, double origin_y,
                                 const Grid* initial) = 0;
  // With `changes`, the cells of the belief that changed are appended to it. `sequence` numbers
  // the session's integrations for safe retries (common/sequenced.h; 0: not numbered).
  virtual absl::StatusOr<MapCounts> Integrate(const std::string& session,
                                              const std::vector<Scan>& scans, BeliefDelta* changes,
                                              uint64_t sequence) = 0;
  // Integrate without waiting: the caller may do other work and then get() the result. `changes`
  // (if given) must stay alive until then. By default the call runs before this returns.
  virtual std::future<absl::StatusOr<MapCounts>> StartIntegrate(const std::string& session,
                                                                const std::vector<Scan>& scans,
                                                                BeliefDelta* changes,
                                                                uint64_t sequence) {
    std::promise<absl::StatusOr<MapCounts>> done;
    done.set_value(Integrate(session, scans, changes, sequence));
    return done.get_future();
  }
  virtual absl::StatusOr<Grid> Belief(const std::string& session) = 0;
  virtual absl::Status DropMap(const std::string& session) = 0;
};

class GraphPort {
 public:
  virtual ~GraphPort() = default;
  // `preference`: the person's words, for the compiled planner, which follows `structured` (not
  // owned; may be null: the graph compiles the words with the rule-based compiler).
  virtual absl::Status CreateGraph(const std::string& session, const std::string& planner,
                                   uint64_t seed, std::optional<Grid> ground_truth,
                                   const std::string& preference,
                                   const StructuredPreference* structured) = 0;
  // The compiled planner's new preference (`structured` as in CreateGraph); what was understood,
  // in words.
  virtual absl::StatusOr<std::string> SetPreference(const std::string& session,
                                                    const std::string& text,
                                                    const StructuredPreference* structured) = 0;
  // `sequence` numbers the session's updates (both kinds together) for safe retries
  // (common/sequenced.h; 0: not numbered).
  virtual absl::StatusOr<GraphUpdate> Update(const std::string& session, const Grid& belief,
                                             const Point2& robot, bool plan, uint64_t sequence) = 0;
  virtual absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& session,
                                                  const BeliefDelta& delta, const Point2& robot,
                                                  bool plan, uint64_t sequence) = 0;
  virtual absl::StatusOr<PlanResult> Plan(const std::string& session) = 0;
  virtual absl::StatusOr<GraphView> Graph(const std::string& session, bool sparse) = 0;
  virtual absl::Status DropGraph(const std::string& session) = 0;
};

class PromptPort {
 public:
  virtual ~PromptPort() = default;
  virtual absl::StatusOr<ComposedPrompt> Compose(const PromptInput& input) = 0;
};

class LlmPort {
 public:
  virtual ~LlmPort() = default;
  // With `cancel` (may be null): CANCELLED soon after it is cancelled, the model's request
  // abandoned.
  virtual absl::StatusOr<DecideOutput> Decide(const DecideInput& input, CallCancel* cancel) = 0;
  // The preference as structure (LlmGateway::CompilePreference): INVALID_ARGUMENT when nothing
  // could use the words; other errors mean the gateway could not answer.
  virtual absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string& text) = 0;
};

// The ports a mission manager uses (not owned). Prompt and llm are needed by the llm planner
// only; a mission asking for it without them is refused. Without llm, the compiled planner's
// preferences are compiled by the rule compiler in the mission.
struct MissionPorts {
  SimulationPort* simulation = nullptr;
  MappingPort* mapping = nullptr;
  GraphPort* graph = nullptr;
  PromptPort* prompt = nullptr;
  LlmPort* llm = nullptr;
};

// In-process ports over the cores (not owned; they must outlive the ports).
std::unique_ptr<SimulationPort> InProcessSimulation(SimulationCore* core);
std::unique_ptr<MappingPort> InProcessMapping(MappingCore* core);
std::unique_ptr<GraphPort> InProcessGraph(GraphCore* core);
std::unique_ptr<PromptPort> InProcessPrompt(const PromptComposer* composer);
// `compile_deadline_ms` bounds a CompilePreference (0: the gateway's own timeouts only).
std::unique_ptr<LlmPort> InProcessLlm(const LlmGateway* gateway, int compile_deadline_ms = 0);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_PORTS_H_
