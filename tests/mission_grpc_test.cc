// The mission service end to end over real gRPC: simulation, mapping and graph servers on
// loopback (port 0), a mission service reaching them through the gRPC ports. Covers input
// validation and state codes, the event stream, equality with the in-process loop, and a service
// that goes away mid-mission and comes back.
#include <memory>
#include <thread>

#include "common/rpc/server.h"
#include "gtest/gtest.h"
#include "helm/v1/mission.grpc.pb.h"
#include "services/graph/graph_service.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_service.h"
#include "services/mission/testing/local_stack.h"
#include "services/simulation/simulation_service.h"

namespace helm {
namespace {

using grpc::StatusCode;

std::unique_ptr<rpc::RpcServer> Serve(const std::string& name, grpc::Service* service,
                                      int port = 0) {
  rpc::ServerOptions o{.name = name, .host = "127.0.0.1", .port = port, .metrics_port = -1};
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> s =
      rpc::RpcServer::Start(o, {service}, std::make_shared<rpc::Metrics>(name));
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? std::move(*s) : nullptr;
}

// The trajectory of a finished mission, from its report.
std::vector<Point2> Trajectory(const v1::MissionReport& report) {
  std::vector<Point2> out;
  for (const v1::Point2& p : report.trajectory()) out.push_back({p.x(), p.y()});
  return out;
}

std::shared_ptr<grpc::Channel> Channel(const rpc::RpcServer& s) {
  return grpc::CreateChannel(s.address(), grpc::InsecureChannelCredentials());
}

class MissionGrpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_server_ = Serve("simulation", &sim_service_);
    map_server_ = Serve("mapping", &map_service_);
    graph_server_ = Serve("graph", &graph_service_);
    graph_port_ = graph_server_->port();
    map_port_ = map_server_->port();
    sim_ = GrpcSimulation(Channel(*sim_server_), 5000);
    map_ = GrpcMapping(Channel(*map_server_), 5000);
    // Deadlines far above a call's time even on a loaded machine: a call that timed out on the
    // client but completed on the server would be applied twice by the retry.
    graph_ = GrpcGraph(Channel(*graph_server_), 10000);
    manager_ = std::make_unique<MissionManager>(MissionPorts{sim_.get(), map_.get(), graph_.get()},
                                                MissionManagerOptions{.retry_ms = 50});
    mission_service_ = std::make_unique<MissionService>(manager_.get());
    mission_server_ = Serve("mission", mission_service_.get());
    stub_ = v1::MissionService::NewStub(Channel(*mission_server_));
  }
  void TearDown() override {
    mission_server_.reset();
    manager_.reset();
  }

  static std::unique_ptr<grpc::ClientContext> Ctx(int seconds = 10) {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
    return c;
  }
  std::string Start(uint64_t seed, const std::string& planner, int max_moves = 0,
                    int step_interval_ms = 0, const std::string& backend = "") {
    v1::StartMissionRequest req;
    req.set_mapping_backend(backend);
    req.mutable_world()->set_generator_seed(seed);
    req.set_planner(planner);
    req.set_seed(7);
    req.mutable_limits()->set_max_moves(max_moves);
    req.mutable_limits()->set_step_interval_ms(step_interval_ms);
    v1::StartMissionReply reply;
    grpc::Status s = stub_->StartMission(Ctx().get(), req, &reply);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return reply.mission_id();
  }
  v1::MissionStatus Get(const std::string& id) {
    v1::MissionRef ref;
    ref.set_mission_id(id);
    v1::MissionStatus st;
    EXPECT_TRUE(stub_->GetMission(Ctx().get(), ref, &st).ok());
    return st;
  }
  // Whether `done` holds within `timeout_s` (polled every 10 ms).
  template <typename F>
  static bool Eventually(F&& done, int timeout_s = 30) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }
  bool WaitForStep(const std::string& id, int step) {
    return Eventually([&] { return Get(id).step() >= step; });
  }
  // True once the mission is DEGRADED (within 30 s), its message naming `reason`.
  bool WaitDegraded(const std::string& id, const std::string& reason) {
    v1::MissionStatus st;
    if (!Eventually([&] { return (st = Get(id)).state() == v1::MISSION_STATE_DEGRADED; })) {
      return false;
    }
    EXPECT_NE(st.message().find(reason), std::string::npos) << st.message();
    return true;
  }
  bool WaitFinal(const std::string& id, int timeout_s) {
    return Eventually(
        [&] {
          const v1::MissionState s = Get(id).state();
          return s == v1::MISSION_STATE_SUCCEEDED || s == v1::MISSION_STATE_FAILED ||
                 s == v1::MISSION_STATE_STOPPED;
        },
        timeout_s);
  }

  SimulationCore sim_core_;
  MappingCore map_core_;
  GraphCore graph_core_;
  SimulationService sim_service_{&sim_core_};
  MappingService map_service_{&map_core_};
  GraphService graph_service_{&graph_core_};
  std::unique_ptr<rpc::RpcServer> sim_server_, map_server_, graph_server_, mission_server_;
  int graph_port_ = 0;
  int map_port_ = 0;
  std::unique_ptr<SimulationPort> sim_;
  std::unique_ptr<MappingPort> map_;
  std::unique_ptr<GraphPort> graph_;
  std::unique_ptr<MissionManager> manager_;
  std::unique_ptr<MissionService> mission_service_;
  std::unique_ptr<v1::MissionService::Stub> stub_;
};

TEST_F(MissionGrpcTest, ValidatesRequestsAndStates) {
  v1::StartMissionRequest req;
  v1::StartMissionReply reply;
  grpc::Status s = stub_->StartMission(Ctx().get(), req, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("world"), std::string::npos) << s.error_message();
  req.mutable_world()->set_generator_seed(1);
  req.set_planner("wander");
  s = stub_->StartMission(Ctx().get(), req, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("planner"), std::string::npos) << s.error_message();
  req.set_planner("nearest");
  req.mutable_limits()->set_max_moves(-3);
  s = stub_->StartMission(Ctx().get(), req, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("limits.max_moves"), std::string::npos);
  req.mutable_limits()->set_max_moves(0);
  req.set_mapping_backend("sonar");
  s = stub_->StartMission(Ctx().get(), req, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("mapping_backend"), std::string::npos);

  v1::MissionRef ref;
  ref.set_mission_id("m-4242");
  v1::MissionStatus st;
  s = stub_->GetMission(Ctx().get(), ref, &st);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("m-4242"), std::string::npos);
  ref.set_mission_id("");
  EXPECT_EQ(stub_->GetMission(Ctx().get(), ref, &st).error_code(), StatusCode::INVALID_ARGUMENT);

  const std::string id = Start(2, "nearest");
  ref.set_mission_id(id);
  s = stub_->Resume(Ctx().get(), ref, &st);  // running (or already done): not resumable
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
  ASSERT_TRUE(WaitFinal(id, 60));
  EXPECT_EQ(stub_->Stop(Ctx().get(), ref, &st).error_code(), StatusCode::FAILED_PRECONDITION);
  v1::SetPreferenceRequest pref;
  pref.set_mission_id(id);
  pref.set_text("bottom-left first");
  v1::SetPreferenceReply pr;
  EXPECT_EQ(stub_->SetPreference(Ctx().get(), pref, &pr).error_code(),
            StatusCode::FAILED_PRECONDITION);

  // Watching an unknown mission is NOT_FOUND.
  ref.set_mission_id("m-9999");
  auto ctx = Ctx();
  auto reader = stub_->WatchMission(ctx.get(), ref);
  v1::MissionEvent ev;
  EXPECT_FALSE(reader->Read(&ev));
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::NOT_FOUND);
}

TEST_F(MissionGrpcTest, ListMissionsComesInPagesOfSummaries) {
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(Start(2 + i, "nearest", 3));
  for (const std::string& id : ids) ASSERT_TRUE(WaitFinal(id, 60));
  v1::ListMissionsRequest req;
  req.set_page_size(2);
  std::vector<std::string> listed;
  for (int page = 0; page < 10; ++page) {
    v1::ListMissionsReply reply;
    ASSERT_TRUE(stub_->ListMissions(Ctx().get(), req, &reply).ok());
    EXPECT_LE(reply.missions_size(), 2);
    for (const v1::MissionStatus& m : reply.missions()) {
      listed.push_back(m.mission_id());
      EXPECT_FALSE(m.last_decision().has_llm());
    }
    if (reply.next_page_token().empty()) break;
    req.set_page_token(reply.next_page_token());
  }
  EXPECT_EQ(listed, ids);  // every mission once, in the order of their ids
  v1::ListMissionsReply all;
  ASSERT_TRUE(stub_->ListMissions(Ctx().get(), {}, &all).ok());  // page_size 0: up to 500
  EXPECT_EQ(all.missions_size(), 5);
  EXPECT_TRUE(all.next_page_token().empty());
  req.set_page_size(1001);
  EXPECT_EQ(stub_->ListMissions(Ctx().get(), req, &all).error_code(), StatusCode::INVALID_ARGUMENT);
  req.set_page_size(2);
  for (const char* token : {"garbage", "m-2", "m-+0002", "m- 0002"}) {  // as given, or nothing
    req.set_page_token(token);
    grpc::Status s = stub_->ListMissions(Ctx().get(), req, &all);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << token;
    EXPECT_NE(s.error_message().find("page_token"), std::string::npos) << s.error_message();
  }
}

TEST_F(MissionGrpcTest, WatchStreamsEveryStepAndTrajectoryMatchesInProcess) {
  const std::string id = Start(9, "tare_local");
  v1::MissionRef ref;
  ref.set_mission_id(id);
  auto ctx = Ctx(120);
  auto reader = stub_->WatchMission(ctx.get(), ref);
  v1::MissionEvent ev;
  int steps = 0;
  v1::MissionEvent last;
  while (reader->Read(&ev)) {
    if (ev.kind() == v1::MissionEvent::KIND_STEP) {
      ++steps;
      EXPECT_EQ(ev.step(), steps);
      EXPECT_FALSE(ev.decision().reasoning().empty());
    }
    last = ev;
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(last.kind(), v1::MissionEvent::KIND_FINISHED);
  EXPECT_EQ(last.state(), v1::MISSION_STATE_SUCCEEDED);

  v1::MissionReport report;
  ASSERT_TRUE(stub_->GetReport(Ctx().get(), ref, &report).ok());
  EXPECT_EQ(report.trajectory_size(), steps + 1);
  EXPECT_EQ(report.png().substr(1, 3), "PNG");

  // The same mission through in-process ports.
  MissionSpec spec;
  spec.world.seed = 9;
  spec.planner = "tare_local";
  spec.seed = 7;
  const test_support::LocalRun local = test_support::RunLocalMission(spec);
  const MissionReport* lr = &local.report;
  ASSERT_EQ(static_cast<int>(lr->trajectory.size()), report.trajectory_size());
  for (int i = 0; i < report.trajectory_size(); ++i) {
    ASSERT_EQ(lr->trajectory[i].x, report.trajectory(i).x()) << "step " << i;
    ASSERT_EQ(lr->trajectory[i].y, report.trajectory(i).y()) << "step " << i;
  }
}

TEST_F(MissionGrpcTest, ServiceOutageDegradesThenTheMissionContinues) {
  // Paced at 10 ms a step so that the outage surely falls in the middle of the mission.
  const std::string id = Start(12, "nearest", 0, 10);
  // Let it run a few steps, then take the graph endpoint away.
  ASSERT_TRUE(WaitForStep(id, 5));
  graph_server_->Shutdown(0);
  graph_server_.reset();
  ASSERT_TRUE(WaitDegraded(id, "graph unreachable")) << "state " << Get(id).state();
  const int step_while_down = Get(id).step();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(Get(id).step(), step_while_down);  // no spinning through steps
  // The endpoint comes back on the same port (same core: the service's state survived).
  graph_server_ = Serve("graph", &graph_service_, graph_port_);
  ASSERT_NE(graph_server_, nullptr);
  ASSERT_TRUE(WaitFinal(id, 120));
  EXPECT_EQ(Get(id).state(), v1::MISSION_STATE_SUCCEEDED) << Get(id).message();
}

TEST_F(MissionGrpcTest, MappingOutageDuringTheOverlappedIntegrateIsRecovered) {
  // With the grid backend the graph is updated while mapping integrates the same scans; when
  // mapping is away, the step waits for it (degraded), and the trajectory does not change.
  const std::string id = Start(12, "nearest", 0, 10);
  ASSERT_TRUE(WaitForStep(id, 5));
  map_server_->Shutdown(0);
  map_server_.reset();
  ASSERT_TRUE(WaitDegraded(id, "mapping unreachable")) << "state " << Get(id).state();
  map_server_ = Serve("mapping", &map_service_, map_port_);
  ASSERT_NE(map_server_, nullptr);
  ASSERT_TRUE(WaitFinal(id, 120));
  EXPECT_EQ(Get(id).state(), v1::MISSION_STATE_SUCCEEDED) << Get(id).message();

  v1::MissionRef ref;
  ref.set_mission_id(id);
  v1::MissionReport report;
  ASSERT_TRUE(stub_->GetReport(Ctx().get(), ref, &report).ok());
  MissionSpec spec;
  spec.world.seed = 12;
  spec.planner = "nearest";
  spec.seed = 7;
  EXPECT_EQ(Trajectory(report), test_support::RunLocalMission(spec).report.trajectory);
}

TEST_F(MissionGrpcTest, OctomapMissionGetsRaysAndMatchesInProcess) {
  // The octomap backend reads the scans' rays (the grid backend's scans travel without them):
  // the mission explores over gRPC exactly as in-process.
  const std::string id = Start(4, "nearest", 0, 0, "octomap");
  ASSERT_TRUE(WaitFinal(id, 120));
  EXPECT_EQ(Get(id).state(), v1::MISSION_STATE_SUCCEEDED) << Get(id).message();
  v1::MissionRef ref;
  ref.set_mission_id(id);
  v1::MissionReport report;
  ASSERT_TRUE(stub_->GetReport(Ctx().get(), ref, &report).ok());
  MissionSpec spec;
  spec.world.seed = 4;
  spec.planner = "nearest";
  spec.seed = 7;
  spec.mapping_backend = "octomap";
  const test_support::LocalRun local = test_support::RunLocalMission(spec);
  EXPECT_EQ(local.status.state, MissionState::kSucceeded) << local.status.message;
  EXPECT_EQ(Trajectory(report), local.report.trajectory);
}

}  // namespace
}  // namespace helm
