// In-process ports: direct calls into the service cores.
#include <chrono>

#include "services/mission/ports.h"

namespace helm {
namespace {

class LocalSimulation final : public SimulationPort {
 public:
  explicit LocalSimulation(SimulationCore* core) : core_(core) {}
  absl::StatusOr<WorldSummary> CreateWorld(const std::string& session, const WorldSpec& spec,
                                           MotionMode motion) override {
    return core_->CreateWorld(session, spec, motion);
  }
  absl::StatusOr<SenseResult> Sense(const std::string& session) override {
    return core_->Sense(session);
  }
  absl::StatusOr<FollowResult> Follow(const std::string& session, const std::vector<Point2>& path,
                                      bool rays, uint64_t sequence) override {
    absl::StatusOr<FollowResult> r = core_->Follow(session, path, sequence);
    if (r.ok() && !rays) {
      for (Scan& s : r->scans) {
        s.ray_aims.clear();
        s.ray_lengths.clear();
        s.ray_hit.clear();
      }
    }
    return r;
  }
  absl::StatusOr<Grid> GroundTruth(const std::string& session) override {
    return core_->GroundTruth(session);
  }
  absl::Status DropWorld(const std::string& session) override {
    core_->DropWorld(session);
    return absl::OkStatus();
  }

 private:
  SimulationCore* core_;
};

class LocalMapping final : public MappingPort {
 public:
  explicit LocalMapping(MappingCore* core) : core_(core) {}
  absl::Status CreateMap(const std::string& session, const std::string& backend, int width,
                         int height, double origin_x, double origin_y,
                         const Grid* initial) override {
    return core_->CreateMap(session, backend, width, height, origin_x, origin_y, initial);
  }
  absl::StatusOr<MapCounts> Integrate(const std::string& session, const std::vector<Scan>& scans,
                                      BeliefDelta* changes, uint64_t sequence) override {
    return core_->Integrate(session, scans, changes, sequence);
  }
  absl::StatusOr<Grid> Belief(const std::string& session) override {
    return core_->Belief(session);
  }
  absl::Status DropMap(const std::string& session) override {
    core_->DropMap(session);
    return absl::OkStatus();
  }

 private:
  MappingCore* core_;
};

class LocalGraph final : public GraphPort {
 public:
  explicit LocalGraph(GraphCore* core) : core_(core) {}
  absl::StatusOr<std::string> SetPreference(const std::string& session, const std::string& text,
                                            const StructuredPreference* structured) override {
    absl::StatusOr<StructuredPreference> p = core_->SetPreference(session, text, structured);
    if (!p.ok()) return p.status();
    return p->Understood();
  }
  absl::Status CreateGraph(const std::string& session, const std::string& planner, uint64_t seed,
                           std::optional<Grid> ground_truth, const std::string& preference,
                           const StructuredPreference* structured) override {
    return core_->CreateGraph(session, planner, seed, std::move(ground_truth), preference,
                              structured);
  }
  absl::StatusOr<GraphUpdate> Update(const std::string& session, const Grid& belief,
                                     const Point2& robot, bool plan, uint64_t sequence) override {
    return core_->Update(session, belief, robot, plan, false, sequence);
  }
  absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& session, const BeliefDelta& delta,
                                          const Point2& robot, bool plan,
                                          uint64_t sequence) override {
    return core_->UpdateDelta(session, delta, robot, plan, false, sequence);
  }
  absl::StatusOr<PlanResult> Plan(const std::string& session) override {
    return core_->Plan(session);
  }
  absl::StatusOr<GraphView> Graph(const std::string& session, bool sparse) override {
    return core_->Graph(session, sparse);
  }
  absl::Status DropGraph(const std::string& session) override {
    core_->DropGraph(session);
    return absl::OkStatus();
  }

 private:
  GraphCore* core_;
};

class LocalPrompt final : public PromptPort {
 public:
  explicit LocalPrompt(const PromptComposer* c) : c_(c) {}
  absl::StatusOr<ComposedPrompt> Compose(const PromptInput& in) override { return c_->Compose(in); }

 private:
  const PromptComposer* c_;
};

class LocalLlm final : public LlmPort {
 public:
  LocalLlm(const LlmGateway* g, int compile_deadline_ms)
      : g_(g), compile_deadline_ms_(compile_deadline_ms) {}
  absl::StatusOr<DecideOutput> Decide(const DecideInput& in, CallCancel* cancel) override {
    if (cancel == nullptr) return g_->Decide(in);
    return g_->Decide(in, kNoDeadline, [cancel] { return cancel->cancelled(); });
  }
  absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string& text) override {
    // As over gRPC: a person waits on the answer (StartMission, SetPreference), so a hung endpoint
    // holds it for compile_deadline_ms at most, not for every attempt's timeout.
    if (compile_deadline_ms_ <= 0) return g_->CompilePreference(text);
    return g_->CompilePreference(
        text, std::chrono::steady_clock::now() + std::chrono::milliseconds(compile_deadline_ms_));
  }

 private:
  const LlmGateway* g_;
  int compile_deadline_ms_;
};

}  // namespace

std::unique_ptr<SimulationPort> InProcessSimulation(SimulationCore* core) {
  return std::make_unique<LocalSimulation>(core);
}
std::unique_ptr<MappingPort> InProcessMapping(MappingCore* core) {
  return std::make_unique<LocalMapping>(core);
}
std::unique_ptr<GraphPort> InProcessGraph(GraphCore* core) {
  return std::make_unique<LocalGraph>(core);
}

std::unique_ptr<PromptPort> InProcessPrompt(const PromptComposer* composer) {
  return std::make_unique<LocalPrompt>(composer);
}
std::unique_ptr<LlmPort> InProcessLlm(const LlmGateway* gateway, int compile_deadline_ms) {
  return std::make_unique<LocalLlm>(gateway, compile_deadline_ms);
}

}  // namespace helm
