#include "services/mission/grpc_ports.h"

#include <chrono>
#include <map>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "common/rpc/convert.h"
#include "common/rpc/status.h"
#include "helm/v1/graph.grpc.pb.h"
#include "helm/v1/mapping.grpc.pb.h"
#include "helm/v1/simulation.grpc.pb.h"
#include "services/llm_gateway/llm_service.h"
#include "services/preference/preference_proto.h"
#include "services/prompt/prompt_service.h"

namespace helm {
namespace {

using rpc::FromGrpcStatus;

class Deadline {
 public:
  explicit Deadline(int ms) {
    ctx_.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(ms));
  }
  grpc::ClientContext* get() { return &ctx_; }

 private:
  grpc::ClientContext ctx_;
};

// Remembers each session's grid size (scans travel as cell indices).
class SizeBook {
 public:
  void Set(const std::string& s, int w, int h) {
    std::lock_guard<std::mutex> l(mu_);
    sizes_[s] = {w, h};
  }
  Cell Get(const std::string& s) const {
    std::lock_guard<std::mutex> l(mu_);
    auto it = sizes_.find(s);
    return it == sizes_.end() ? Cell{0, 0} : it->second;
  }
  void Erase(const std::string& s) {
    std::lock_guard<std::mutex> l(mu_);
    sizes_.erase(s);
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, Cell> sizes_;
};

absl::StatusOr<std::vector<Scan>> ScansFromProto(
    const google::protobuf::RepeatedPtrField<v1::Scan>& scans, Cell size) {
  std::vector<Scan> out;
  for (const v1::Scan& s : scans) {
    absl::StatusOr<Scan> scan = rpc::FromProto(s, size.c, size.r, "scans");
    if (!scan.ok()) return scan.status();
    out.push_back(std::move(*scan));
  }
  return out;
}

class RemoteSimulation final : public SimulationPort {
 public:
  RemoteSimulation(std::shared_ptr<grpc::Channel> ch, int deadline_ms)
      : stub_(v1::SimulationService::NewStub(ch)), deadline_ms_(deadline_ms) {}

  absl::StatusOr<WorldSummary> CreateWorld(const std::string& session, const WorldSpec& spec,
                                           MotionMode motion) override {
    v1::CreateWorldRequest req;
    req.set_session_id(session);
    if (spec.seed) {
      req.mutable_world()->set_generator_seed(*spec.seed);
    } else {
      req.mutable_world()->set_map_path(spec.map_path);
    }
    req.set_motion(motion == MotionMode::kContinuous ? v1::MOTION_MODE_CONTINUOUS
                                                     : v1::MOTION_MODE_GRAPH_JUMP);
    v1::WorldInfo info;
    Deadline d(deadline_ms_);
    grpc::Status s = stub_->CreateWorld(d.get(), req, &info);
    if (!s.ok()) return FromGrpcStatus(s, "simulation.CreateWorld");
    WorldSummary w;
    w.name = info.name();
    w.width = info.width();
    w.height = info.height();
    w.origin_x = info.origin_x();
    w.origin_y = info.origin_y();
    w.free_cells = info.free_cells();
    w.start = rpc::FromProto(info.start());
    w.motion = motion;
    sizes_.Set(session, w.width, w.height);
    return w;
  }

  absl::StatusOr<SenseResult> Sense(const std::string& session) override {
    v1::SessionRequest req;
    req.set_session_id(session);
    v1::SenseReply reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->Sense(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "simulation.Sense");
    }
    const Cell size = sizes_.Get(session);
    absl::StatusOr<Scan> scan = rpc::FromProto(reply.scan(), size.c, size.r, "scan");
    if (!scan.ok()) return scan.status();
    return SenseResult{std::move(*scan), rpc::FromProto(reply.pose()), size.c};
  }

  absl::StatusOr<FollowResult> Follow(const std::string& session, const std::vector<Point2>& path,
                                      bool rays, uint64_t sequence) override {
    v1::FollowRequest req;
    req.set_session_id(session);
    req.set_omit_rays(!rays);
    req.set_sequence(sequence);
    for (const Point2& p : path) *req.add_path() = rpc::ToProto(p);
    v1::FollowReply reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->Follow(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "simulation.Follow");
    }
    const Cell size = sizes_.Get(session);
    absl::StatusOr<std::vector<Scan>> scans = ScansFromProto(reply.scans(), size);
    if (!scans.ok()) return scans.status();
    FollowResult out;
    out.grid_width = size.c;
    out.pose = rpc::FromProto(reply.pose());
    out.travel_distance = reply.travel_distance_m();
    out.mission_time_s = reply.mission_time_s();
    out.scans = std::move(*scans);
    return out;
  }

  absl::StatusOr<Grid> GroundTruth(const std::string& session) override {
    v1::SessionRequest req;
    req.set_session_id(session);
    v1::Grid reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->GetGroundTruth(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "simulation.GetGroundTruth");
    }
    return rpc::FromProto(reply, "ground truth");
  }

  absl::Status DropWorld(const std::string& session) override {
    v1::SessionRequest req;
    req.set_session_id(session);
    v1::DropReply reply;
    Deadline d(deadline_ms_);
    sizes_.Erase(session);
    return FromGrpcStatus(stub_->DropWorld(d.get(), req, &reply), "simulation.DropWorld");
  }

 private:
  std::unique_ptr<v1::SimulationService::Stub> stub_;
  int deadline_ms_;
  SizeBook sizes_;
};

class RemoteMapping final : public MappingPort {
 public:
  RemoteMapping(std::shared_ptr<grpc::Channel> ch, int deadline_ms)
      : stub_(v1::MappingService::NewStub(ch)), deadline_ms_(deadline_ms) {}

  absl::Status CreateMap(const std::string& session, const std::string& backend, int width,
                         int height, double origin_x, double origin_y,
                         const Grid* initial) override {
    v1::CreateMapRequest req;
    req.set_session_id(session);
    req.set_backend(backend);
    req.set_width(width);
    req.set_height(height);
    req.set_origin_x(origin_x);
    req.set_origin_y(origin_y);
    if (initial) rpc::ToProto(*initial, req.mutable_initial());
    v1::MapInfo reply;
    Deadline d(deadline_ms_);
    grpc::Status s = stub_->CreateMap(d.get(), req, &reply);
    if (s.ok()) sizes_.Set(session, width, height);
    return FromGrpcStatus(s, "mapping.CreateMap");
  }

  absl::StatusOr<MapCounts> Integrate(const std::string& session, const std::vector<Scan>& scans,
                                      BeliefDelta* changes, uint64_t sequence) override {
    v1::IntegrateRequest req = IntegrateRequest(session, scans, changes != nullptr, sequence);
    v1::IntegrateReply reply;
    Deadline d(deadline_ms_);
    return IntegrateResult(stub_->Integrate(d.get(), req, &reply), reply, changes);
  }

  // The call goes out on gRPC's own threads; the reply completes the future there.
  std::future<absl::StatusOr<MapCounts>> StartIntegrate(const std::string& session,
                                                        const std::vector<Scan>& scans,
                                                        BeliefDelta* changes,
                                                        uint64_t sequence) override {
    struct Call {
      grpc::ClientContext ctx;
      v1::IntegrateRequest req;
      v1::IntegrateReply reply;
      std::promise<absl::StatusOr<MapCounts>> done;
    };
    auto call = std::make_shared<Call>();
    call->req = IntegrateRequest(session, scans, changes != nullptr, sequence);
    call->ctx.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::milliseconds(deadline_ms_));
    std::future<absl::StatusOr<MapCounts>> result = call->done.get_future();
    stub_->async()->Integrate(&call->ctx, &call->req, &call->reply,
                              [call, changes](grpc::Status s) {
                                call->done.set_value(IntegrateResult(s, call->reply, changes));
                              });
    return result;
  }

  v1::IntegrateRequest IntegrateRequest(const std::string& session, const std::vector<Scan>& scans,
                                        bool return_changes, uint64_t sequence) {
    v1::IntegrateRequest req;
    req.set_session_id(session);
    req.set_return_changes(return_changes);
    req.set_sequence(sequence);
    const Cell size = sizes_.Get(session);
    for (const Scan& s : scans) rpc::ToProto(s, size.c, req.add_scans(), !s.ray_aims.empty());
    return req;
  }

  static absl::StatusOr<MapCounts> IntegrateResult(const grpc::Status& s,
                                                   const v1::IntegrateReply& reply,
                                                   BeliefDelta* changes) {
    if (!s.ok()) return FromGrpcStatus(s, "mapping.Integrate");
    if (changes) {
      if (static_cast<int>(reply.changes().values().size()) != reply.changes().cell_index_size()) {
        return absl::InternalError("mapping.Integrate: malformed changes in the reply");
      }
      changes->index.insert(changes->index.end(), reply.changes().cell_index().begin(),
                            reply.changes().cell_index().end());
      changes->value.insert(changes->value.end(), reply.changes().values().begin(),
                            reply.changes().values().end());
    }
    return MapCounts{reply.changed_cells(), reply.free_cells(), reply.occupied_cells()};
  }

  absl::StatusOr<Grid> Belief(const std::string& session) override {
    v1::MapRequest req;
    req.set_session_id(session);
    v1::Grid reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->GetBelief(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "mapping.GetBelief");
    }
    return rpc::FromProto(reply, "belief");
  }

  absl::Status DropMap(const std::string& session) override {
    v1::MapRequest req;
    req.set_session_id(session);
    v1::DropReply reply;
    Deadline d(deadline_ms_);
    sizes_.Erase(session);
    return FromGrpcStatus(stub_->DropMap(d.get(), req, &reply), "mapping.DropMap");
  }

 private:
  std::unique_ptr<v1::MappingService::Stub> stub_;
  int deadline_ms_;
  SizeBook sizes_;
};

class RemoteGraph final : public GraphPort {
 public:
  RemoteGraph(std::shared_ptr<grpc::Channel> ch, int deadline_ms)
      : stub_(v1::GraphService::NewStub(ch)), deadline_ms_(deadline_ms) {}

  absl::Status CreateGraph(const std::string& session, const std::string& planner, uint64_t seed,
                           std::optional<Grid> ground_truth, const std::string& preference,
                           const StructuredPreference* structured) override {
    v1::CreateGraphRequest req;
    req.set_session_id(session);
    req.set_planner(planner);
    req.set_seed(seed);
    req.set_preference(preference);
    if (structured) ToProto(*structured, req.mutable_structured());
    if (ground_truth) rpc::ToProto(*ground_truth, req.mutable_ground_truth());
    v1::GraphInfo reply;
    Deadline d(deadline_ms_);
    return FromGrpcStatus(stub_->CreateGraph(d.get(), req, &reply), "graph.CreateGraph");
  }

  absl::StatusOr<std::string> SetPreference(const std::string& session, const std::string& text,
                                            const StructuredPreference* structured) override {
    v1::SetGraphPreferenceRequest req;
    req.set_session_id(session);
    req.set_text(text);
    if (structured) ToProto(*structured, req.mutable_structured());
    v1::GraphPreferenceReply reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->SetPreference(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "graph.SetPreference");
    }
    return reply.understood();
  }

  absl::StatusOr<GraphUpdate> Update(const std::string& session, const Grid& belief,
                                     const Point2& robot, bool plan, uint64_t sequence) override {
    v1::UpdateRequest req;
    req.set_session_id(session);
    req.set_sequence(sequence);
    rpc::ToProto(belief, req.mutable_belief());
    *req.mutable_robot() = rpc::ToProto(robot);
    req.set_plan(plan);
    return Send(req);
  }

  absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& session, const BeliefDelta& delta,
                                          const Point2& robot, bool plan,
                                          uint64_t sequence) override {
    v1::UpdateRequest req;
    req.set_session_id(session);
    req.set_sequence(sequence);
    req.mutable_delta()->mutable_cell_index()->Add(delta.index.begin(), delta.index.end());
    req.mutable_delta()->set_values(reinterpret_cast<const char*>(delta.value.data()),
                                    delta.value.size());
    *req.mutable_robot() = rpc::ToProto(robot);
    req.set_plan(plan);
    return Send(req);
  }

  absl::StatusOr<GraphUpdate> Send(const v1::UpdateRequest& req) {
    v1::UpdateReply r;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->Update(d.get(), req, &r); !s.ok()) {
      return FromGrpcStatus(s, "graph.Update");
    }
    GraphUpdate u;
    u.totals = {r.totals().nodes(), r.totals().edges(), r.totals().utility_sum(),
                r.totals().utility_nodes(), r.totals().max_utility()};
    u.robot_node = r.robot_node();
    u.window_x0 = r.window_x0();
    u.window_y0 = r.window_y0();
    u.window_width = r.window_width();
    u.window_height = r.window_height();
    u.window_frontiers = r.window_frontiers();
    u.global_frontiers = r.global_frontiers();
    u.utility_done = r.utility_done();
    if (r.has_plan()) u.plan = PlanFromProto(r.plan());
    return u;
  }

  absl::StatusOr<PlanResult> Plan(const std::string& session) override {
    v1::PlanRequest req;
    req.set_session_id(session);
    v1::PlanReply r;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->Plan(d.get(), req, &r); !s.ok()) {
      return FromGrpcStatus(s, "graph.Plan");
    }
    return PlanFromProto(r);
  }

  static PlanResult PlanFromProto(const v1::PlanReply& r) {
    PlanResult p;
    p.target = rpc::FromProto(r.target());
    for (const v1::Point2& q : r.path()) p.path.push_back(rpc::FromProto(q));
    p.reason = r.reason();
    p.decision_ms = r.decision_ms();
    return p;
  }

  absl::StatusOr<GraphView> Graph(const std::string& session, bool sparse) override {
    v1::GetGraphRequest req;
    req.set_session_id(session);
    req.set_sparse(sparse);
    v1::GraphReply r;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->GetGraph(d.get(), req, &r); !s.ok()) {
      return FromGrpcStatus(s, "graph.GetGraph");
    }
    GraphView v;
    v.robot_node = r.robot_node();
    for (const v1::GraphNode& n : r.nodes()) {
      v.nodes.push_back({n.id(), rpc::FromProto(n.position()), n.utility(), n.visited()});
    }
    for (const v1::GraphEdge& e : r.edges()) {
      EdgeView ev{e.a(), e.b(), e.length_m(), {e.via().begin(), e.via().end()}, {}};
      for (const v1::Point2& p : e.via_points()) ev.via_points.push_back(rpc::FromProto(p));
      v.edges.push_back(std::move(ev));
    }
    return v;
  }

  absl::Status DropGraph(const std::string& session) override {
    v1::GraphRequest req;
    req.set_session_id(session);
    v1::DropReply reply;
    Deadline d(deadline_ms_);
    return FromGrpcStatus(stub_->DropGraph(d.get(), req, &reply), "graph.DropGraph");
  }

 private:
  std::unique_ptr<v1::GraphService::Stub> stub_;
  int deadline_ms_;
};

class RemotePrompt final : public PromptPort {
 public:
  RemotePrompt(std::shared_ptr<grpc::Channel> ch, int deadline_ms)
      : stub_(v1::PromptService::NewStub(ch)), deadline_ms_(deadline_ms) {}
  absl::StatusOr<ComposedPrompt> Compose(const PromptInput& in) override {
    v1::ComposeRequest req;
    ToProto(in, &req);
    v1::ComposeReply reply;
    Deadline d(deadline_ms_);
    if (grpc::Status s = stub_->Compose(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "prompt.Compose");
    }
    return FromProto(reply);
  }

 private:
  std::unique_ptr<v1::PromptService::Stub> stub_;
  int deadline_ms_;
};

class RemoteLlm final : public LlmPort {
 public:
  RemoteLlm(std::shared_ptr<grpc::Channel> ch, int deadline_ms, int compile_deadline_ms)
      : stub_(v1::LlmGatewayService::NewStub(ch)),
        deadline_ms_(deadline_ms),
        compile_deadline_ms_(compile_deadline_ms) {}
  absl::StatusOr<DecideOutput> Decide(const DecideInput& in, CallCancel* cancel) override {
    v1::DecideRequest req;
    ToProto(in, &req);
    v1::DecideReply reply;
    Deadline d(deadline_ms_);
    grpc::ClientContext* ctx = d.get();
    if (cancel && !cancel->Arm([ctx] { ctx->TryCancel(); })) {
      return absl::CancelledError("llm_gateway.Decide: cancelled before it was sent");
    }
    const grpc::Status s = stub_->Decide(ctx, req, &reply);
    if (cancel) cancel->Disarm();
    if (!s.ok()) {
      // Our own cancel (the gateway abandons the model's request when it sees it).
      if (cancel && cancel->cancelled()) {
        return absl::CancelledError("llm_gateway.Decide: cancelled (the mission is stopping)");
      }
      return FromGrpcStatus(s, "llm_gateway.Decide");
    }
    return FromProto(reply);
  }
  absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string& text) override {
    v1::CompilePreferenceRequest req;
    req.set_text(text);
    v1::CompilePreferenceReply reply;
    Deadline d(compile_deadline_ms_);
    if (grpc::Status s = stub_->CompilePreference(d.get(), req, &reply); !s.ok()) {
      return FromGrpcStatus(s, "llm_gateway.CompilePreference");
    }
    absl::StatusOr<PreferenceCompileOutput> out = FromProto(reply);
    if (!out.ok()) {  // the gateway's fault, not the caller's words
      return absl::DataLossError(absl::StrCat("llm_gateway.CompilePreference: unreadable reply: ",
                                              out.status().message()));
    }
    return out;
  }

 private:
  std::unique_ptr<v1::LlmGatewayService::Stub> stub_;
  int deadline_ms_;
  int compile_deadline_ms_;
};

}  // namespace

std::unique_ptr<SimulationPort> GrpcSimulation(std::shared_ptr<grpc::Channel> channel,
                                               int deadline_ms) {
  return std::make_unique<RemoteSimulation>(std::move(channel), deadline_ms);
}
std::unique_ptr<MappingPort> GrpcMapping(std::shared_ptr<grpc::Channel> channel, int deadline_ms) {
  return std::make_unique<RemoteMapping>(std::move(channel), deadline_ms);
}
std::unique_ptr<GraphPort> GrpcGraph(std::shared_ptr<grpc::Channel> channel, int deadline_ms) {
  return std::make_unique<RemoteGraph>(std::move(channel), deadline_ms);
}

std::unique_ptr<PromptPort> GrpcPrompt(std::shared_ptr<grpc::Channel> channel, int deadline_ms) {
  return std::make_unique<RemotePrompt>(std::move(channel), deadline_ms);
}
std::unique_ptr<LlmPort> GrpcLlm(std::shared_ptr<grpc::Channel> channel, int deadline_ms,
                                 int compile_deadline_ms) {
  return std::make_unique<RemoteLlm>(std::move(channel), deadline_ms, compile_deadline_ms);
}

}  // namespace helm
