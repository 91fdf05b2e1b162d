// The simulation, mapping and graph services over real gRPC (loopback, port 0): input
// validation with the right status codes, and a short exploration driven through the three
// services that matches the in-process environment step for step.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <limits>
#include <memory>

#include "common/rpc/convert.h"
#include "common/rpc/server.h"
#include "grpcpp/generic/generic_stub.h"
#include "gtest/gtest.h"
#include "helm/v1/graph.grpc.pb.h"
#include "helm/v1/mapping.grpc.pb.h"
#include "helm/v1/simulation.grpc.pb.h"
#include "services/graph/graph_service.h"
#include "services/graph/planner/planner.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/environment.h"
#include "services/simulation/simulation_service.h"

namespace helm {
namespace {

using grpc::StatusCode;

class ServicesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rpc::ServerOptions options{.name = "test", .host = "127.0.0.1", .port = 0, .metrics_port = -1};
    absl::StatusOr<std::unique_ptr<rpc::RpcServer>> s =
        rpc::RpcServer::Start(options, {&sim_service_, &map_service_, &graph_service_},
                              std::make_shared<rpc::Metrics>("test"));
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(*s);
    auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    sim_ = v1::SimulationService::NewStub(channel);
    map_ = v1::MappingService::NewStub(channel);
    graph_ = v1::GraphService::NewStub(channel);
  }

  static std::unique_ptr<grpc::ClientContext> Ctx() {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return c;
  }

  grpc::Status CreateWorld(const std::string& id, uint64_t seed, v1::WorldInfo* info) {
    v1::CreateWorldRequest req;
    req.set_session_id(id);
    req.mutable_world()->set_generator_seed(seed);
    return sim_->CreateWorld(Ctx().get(), req, info);
  }

  // A map of the world's size and frame for session `id`.
  grpc::Status CreateMapFor(const std::string& id, const v1::WorldInfo& info,
                            const std::string& backend = "") {
    v1::CreateMapRequest cm;
    cm.set_session_id(id);
    cm.set_backend(backend);
    cm.set_width(info.width());
    cm.set_height(info.height());
    cm.set_origin_x(info.origin_x());
    cm.set_origin_y(info.origin_y());
    v1::MapInfo mi;
    return map_->CreateMap(Ctx().get(), cm, &mi);
  }

  SimulationCore sim_core_;
  MappingCore map_core_;
  GraphCore graph_core_;
  SimulationService sim_service_{&sim_core_};
  MappingService map_service_{&map_core_};
  GraphService graph_service_{&graph_core_};
  std::unique_ptr<rpc::RpcServer> server_;
  std::unique_ptr<v1::SimulationService::Stub> sim_;
  std::unique_ptr<v1::MappingService::Stub> map_;
  std::unique_ptr<v1::GraphService::Stub> graph_;
  int counted_ = 0;
};

TEST_F(ServicesTest, SimulationValidatesItsInput) {
  v1::WorldInfo info;
  v1::CreateWorldRequest req;
  req.set_session_id("a");
  grpc::Status s = sim_->CreateWorld(Ctx().get(), req, &info);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("world"), std::string::npos) << s.error_message();

  req.mutable_world()->set_map_path("/nonexistent/x.png");
  s = sim_->CreateWorld(Ctx().get(), req, &info);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("x.png"), std::string::npos) << s.error_message();

  ASSERT_TRUE(CreateWorld("a", 3, &info).ok());
  EXPECT_EQ(info.width(), 250);
  EXPECT_EQ(info.start().x(), 0.0);
  EXPECT_EQ(CreateWorld("a", 3, &info).error_code(), StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(CreateWorld("", 3, &info).error_code(), StatusCode::INVALID_ARGUMENT);

  v1::SessionRequest unknown;
  unknown.set_session_id("nope");
  v1::SenseReply sense;
  s = sim_->Sense(Ctx().get(), unknown, &sense);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("nope"), std::string::npos);

  v1::FollowRequest follow;
  follow.set_session_id("a");
  v1::FollowReply reply;
  EXPECT_EQ(sim_->Follow(Ctx().get(), follow, &reply).error_code(), StatusCode::INVALID_ARGUMENT);
  v1::Point2* far = follow.add_path();
  far->set_x(1000);
  far->set_y(0);
  s = sim_->Follow(Ctx().get(), follow, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("path[0]"), std::string::npos) << s.error_message();
}

TEST_F(ServicesTest, FollowCanOmitTheRays) {
  // Two worlds from the same seed, the same move; one reply without the per-ray fields.
  v1::FollowReply with, without;
  for (const char* session : {"rays", "norays"}) {
    v1::CreateWorldRequest cw;
    cw.set_session_id(session);
    cw.mutable_world()->set_generator_seed(3);
    v1::WorldInfo info;
    ASSERT_TRUE(sim_->CreateWorld(Ctx().get(), cw, &info).ok());
    v1::FollowRequest fr;
    fr.set_session_id(session);
    *fr.add_path() = info.start();
    fr.set_omit_rays(std::string(session) == "norays");
    ASSERT_TRUE(sim_->Follow(Ctx().get(), fr, fr.omit_rays() ? &without : &with).ok());
  }
  ASSERT_EQ(with.scans_size(), 1);
  ASSERT_EQ(without.scans_size(), 1);
  EXPECT_GT(with.scans(0).ray_length_size(), 0);
  EXPECT_EQ(without.scans(0).ray_length_size(), 0);
  EXPECT_EQ(without.scans(0).ray_aim_col_size(), 0);
  EXPECT_TRUE(without.scans(0).ray_hit().empty());
  EXPECT_EQ(
      std::vector<uint32_t>(without.scans(0).cell_index().begin(),
                            without.scans(0).cell_index().end()),
      std::vector<uint32_t>(with.scans(0).cell_index().begin(), with.scans(0).cell_index().end()));
  EXPECT_EQ(without.scans(0).values(), with.scans(0).values());
  EXPECT_LT(without.ByteSizeLong(), with.ByteSizeLong() * 3 / 4);
}

TEST_F(ServicesTest, MappingAndGraphValidateTheirInput) {
  v1::CreateMapRequest cm;
  cm.set_session_id("m");
  cm.set_backend("paper");
  cm.set_width(10);
  cm.set_height(10);
  v1::MapInfo mi;
  grpc::Status s = map_->CreateMap(Ctx().get(), cm, &mi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("grid"), std::string::npos) << s.error_message();
  cm.set_backend("grid");
  ASSERT_TRUE(map_->CreateMap(Ctx().get(), cm, &mi).ok());
  v1::IntegrateRequest in;
  in.set_session_id("m");
  v1::Scan* scan = in.add_scans();
  scan->add_cell_index(100);  // outside a 10x10 map
  scan->set_values(std::string(1, '\xff'));
  v1::IntegrateReply ir;
  s = map_->Integrate(Ctx().get(), in, &ir);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("scans[0]"), std::string::npos) << s.error_message();

  v1::CreateGraphRequest cg;
  cg.set_session_id("g");
  cg.set_planner("dijkstra-ish");
  v1::GraphInfo gi;
  s = graph_->CreateGraph(Ctx().get(), cg, &gi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("nearest"), std::string::npos) << s.error_message();
  cg.set_planner("optimal");
  EXPECT_EQ(graph_->CreateGraph(Ctx().get(), cg, &gi).error_code(), StatusCode::INVALID_ARGUMENT);
  cg.set_planner("compiled");
  cg.set_preference("the kitchen, please");
  s = graph_->CreateGraph(Ctx().get(), cg, &gi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("could not use: kitchen"), std::string::npos)
      << s.error_message();
  cg.set_preference("");
  cg.set_planner("nearest");
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi).ok());
  v1::SetGraphPreferenceRequest sp;
  sp.set_session_id("g");
  sp.set_text("the left half first");
  v1::GraphPreferenceReply spr;
  s = graph_->SetPreference(Ctx().get(), sp, &spr);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);  // a nearest session
  EXPECT_NE(s.error_message().find("compiled"), std::string::npos) << s.error_message();
  v1::CreateGraphRequest none = cg;
  none.set_session_id("g-none");
  none.set_planner("none");  // the client decides (the mission's llm planner)
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), none, &gi).ok());
  sp.set_session_id("g-none");
  s = graph_->SetPreference(Ctx().get(), sp, &spr);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("planner is none"), std::string::npos) << s.error_message();
  sp.set_session_id("nope");
  EXPECT_EQ(graph_->SetPreference(Ctx().get(), sp, &spr).error_code(), StatusCode::NOT_FOUND);
  v1::PlanRequest pr;
  pr.set_session_id("g");
  v1::PlanReply plan;
  EXPECT_EQ(graph_->Plan(Ctx().get(), pr, &plan).error_code(), StatusCode::FAILED_PRECONDITION);
  v1::UpdateRequest up;
  up.set_session_id("g");
  v1::UpdateReply ur;
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("robot"), std::string::npos);
  up.mutable_robot()->set_x(0);
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("belief, delta"), std::string::npos) << s.error_message();
  up.mutable_delta()->add_cell_index(0);
  up.mutable_delta()->set_values(std::string(1, '\xff'));
  s = graph_->Update(Ctx().get(), up, &ur);  // a delta before any full belief
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
}

// Requests of a few hundred kilobytes that would take minutes, or megabytes of reply, are refused
// whole, naming the limit; quoted names stay short; a failed graph update changes nothing.
TEST_F(ServicesTest, HeavyOrHostileRequestsAreRefusedWholeAndSaySo) {
  v1::WorldInfo info;
  ASSERT_TRUE(CreateWorld("h", 3, &info).ok());
  ASSERT_TRUE(CreateMapFor("h", info, "octomap").ok());
  // 60,000 rays of 100 cells each: 6 M cells to walk, a 420 KB request.
  v1::IntegrateRequest in;
  in.set_session_id("h");
  v1::Scan* scan = in.add_scans();
  scan->mutable_origin()->set_col(10);
  scan->mutable_origin()->set_row(10);
  constexpr int kRays = 60000;
  for (int k = 0; k < kRays; ++k) {
    scan->add_ray_aim_col(info.width() - 1);
    scan->add_ray_aim_row(info.height() - 1);
    scan->add_ray_length(100);
  }
  scan->set_ray_hit(std::string(kRays, '\1'));
  v1::IntegrateReply ir;
  grpc::Status s = map_->Integrate(Ctx().get(), in, &ir);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("send the scans in parts"), std::string::npos)
      << s.error_message();
  // One ray with a hit flag of 7, then an origin outside the map.
  v1::IntegrateRequest one;
  one.set_session_id("h");
  v1::Scan* ray = one.add_scans();
  ray->mutable_origin()->set_col(10);
  ray->mutable_origin()->set_row(10);
  ray->add_ray_aim_col(20);
  ray->add_ray_aim_row(10);
  ray->add_ray_length(5);
  ray->set_ray_hit(std::string(1, '\7'));
  s = map_->Integrate(Ctx().get(), one, &ir);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("scans[0].ray_hit[0]: 7"), std::string::npos)
      << s.error_message();
  ray->set_ray_hit(std::string(1, '\1'));
  ray->mutable_origin()->set_col(-100000);
  s = map_->Integrate(Ctx().get(), one, &ir);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("scans[0].origin"), std::string::npos) << s.error_message();
  v1::MapRequest mr;
  mr.set_session_id("h");
  v1::Grid belief;
  ASSERT_TRUE(map_->GetBelief(Ctx().get(), mr, &belief).ok());
  EXPECT_EQ(belief.cells(), std::string(belief.cells().size(), '\x7f')) << "nothing integrated";
  // A restored belief in another frame.
  v1::CreateMapRequest cm;
  cm.set_session_id("h2");
  cm.set_width(belief.width());
  cm.set_height(belief.height());
  cm.set_origin_x(belief.origin_x());
  cm.set_origin_y(belief.origin_y());
  *cm.mutable_initial() = belief;
  cm.mutable_initial()->set_origin_x(belief.origin_x() + 5);
  v1::MapInfo mi;
  s = map_->CreateMap(Ctx().get(), cm, &mi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("initial: its origin"), std::string::npos) << s.error_message();

  // Continuous driving: a scan every metre; 20 km in one call would be a 220 MB reply.
  v1::CreateWorldRequest cw;
  cw.set_session_id("drive");
  cw.mutable_world()->set_generator_seed(3);
  cw.set_motion(v1::MOTION_MODE_CONTINUOUS);
  ASSERT_TRUE(sim_->CreateWorld(Ctx().get(), cw, &info).ok());
  v1::FollowRequest follow;
  follow.set_session_id("drive");
  for (int k = 0; k < 400; ++k) follow.add_path()->set_x(0.4 * (k % 2));
  v1::FollowReply fr;
  s = sim_->Follow(Ctx().get(), follow, &fr);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("at most 128 a call"), std::string::npos) << s.error_message();
  follow.clear_path();
  for (int k = 0; k < 5000; ++k) follow.add_path()->set_x(0);
  s = sim_->Follow(Ctx().get(), follow, &fr);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("5000 waypoints; at most 4096"), std::string::npos)
      << s.error_message();
  follow.clear_path();
  follow.add_path()->set_x(0.4);
  ASSERT_TRUE(sim_->Follow(Ctx().get(), follow, &fr).ok()) << "a short drive still works";

  // Map paths: a NUL byte is refused (the file system would read "1.png"); a long path is quoted
  // short.
  cw.set_session_id("paths");
  cw.set_motion(v1::MOTION_MODE_UNSPECIFIED);
  cw.mutable_world()->set_map_path(std::string("1.png\0zz", 8));
  s = sim_->CreateWorld(Ctx().get(), cw, &info);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("a NUL byte at byte 5"), std::string::npos) << s.error_message();
  cw.mutable_world()->set_map_path(std::string(9000, 'a'));
  s = sim_->CreateWorld(Ctx().get(), cw, &info);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("9000 bytes; at most 4096"), std::string::npos)
      << s.error_message();
  cw.mutable_world()->set_map_path(std::string(4000, 'a'));
  s = sim_->CreateWorld(Ctx().get(), cw, &info);
  EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
  EXPECT_LT(s.error_message().size(), 500u) << "the path quoted short";
  v1::CreateGraphRequest cg;
  cg.set_session_id("named");
  cg.set_planner(std::string(9000, 'p'));
  v1::GraphInfo gi;
  s = graph_->CreateGraph(Ctx().get(), cg, &gi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_LT(s.error_message().size(), 200u) << s.error_message();

  // A graph update that asks a planner-less session to plan changes nothing: its retry, with the
  // same number, is the first update.
  cg.set_session_id("none");
  cg.set_planner("none");
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi).ok());
  v1::UpdateRequest up;
  up.set_session_id("none");
  up.mutable_robot()->set_x(0);
  *up.mutable_belief() = belief;
  up.set_plan(true);
  up.set_sequence(1);
  v1::UpdateReply ur;
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
  v1::GetGraphRequest gg;
  gg.set_session_id("none");
  v1::GraphReply graph;
  ASSERT_TRUE(graph_->GetGraph(Ctx().get(), gg, &graph).ok());
  EXPECT_EQ(graph.nodes_size(), 0) << "no graph yet";
  up.set_plan(false);
  ASSERT_TRUE(graph_->Update(Ctx().get(), up, &ur).ok());
  v1::GraphInfo gi2;
  cg.set_session_id("none2");
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi2).ok());
  up.set_session_id("none2");
  v1::UpdateReply fresh;
  ASSERT_TRUE(graph_->Update(Ctx().get(), up, &fresh).ok());
  EXPECT_EQ(ur.totals().SerializeAsString(), fresh.totals().SerializeAsString())
      << "the retry is a first update";
}

TEST_F(ServicesTest, NumbersAndCellsANavigatorCannotHaveAreInvalidArgument) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  v1::CreateMapRequest cm;
  cm.set_session_id("big");
  cm.set_backend("grid");
  cm.set_width(100000);
  cm.set_height(100000);
  v1::MapInfo mi;
  grpc::Status s = map_->CreateMap(Ctx().get(), cm, &mi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("1..4096"), std::string::npos) << s.error_message();
  cm.set_width(10);
  cm.set_height(10);
  cm.set_origin_x(nan);
  s = map_->CreateMap(Ctx().get(), cm, &mi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("origin"), std::string::npos) << s.error_message();
  cm.set_origin_x(0);
  ASSERT_TRUE(map_->CreateMap(Ctx().get(), cm, &mi).ok());
  v1::IntegrateRequest in;
  in.set_session_id("big");
  v1::Scan* scan = in.add_scans();
  scan->add_cell_index(3);
  scan->set_values(std::string(1, '\x09'));
  v1::IntegrateReply ir;
  s = map_->Integrate(Ctx().get(), in, &ir);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("not a cell value"), std::string::npos) << s.error_message();

  v1::CreateGraphRequest cg;
  cg.set_session_id("g");
  cg.set_planner("nearest");
  v1::GraphInfo gi;
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi).ok());
  v1::UpdateRequest up;
  up.set_session_id("g");
  up.mutable_robot()->set_x(nan);
  v1::Grid* belief = up.mutable_belief();
  belief->set_width(4);
  belief->set_height(4);
  belief->set_cells(std::string(16, '\x7f'));
  v1::UpdateReply ur;
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("robot"), std::string::npos) << s.error_message();
  up.mutable_robot()->set_x(0);
  belief->set_cells(std::string(15, '\x7f') + "\x05");
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("belief.cells[15]"), std::string::npos) << s.error_message();
  belief->set_cells(std::string(16, '\x7f'));
  belief->set_cell_size_m(nan);
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("cell_size_m"), std::string::npos) << s.error_message();
  belief->set_cell_size_m(0);
  belief->set_width(2147483647);
  s = graph_->Update(Ctx().get(), up, &ur);
  EXPECT_NE(s.error_message().find("1..4096"), std::string::npos) << s.error_message();
  v1::ShortestPathRequest sp;
  sp.set_session_id("g");
  sp.mutable_from()->set_x(nan);
  sp.mutable_to()->set_x(1);
  v1::ShortestPathReply spr;
  s = graph_->ShortestPath(Ctx().get(), sp, &spr);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("from"), std::string::npos) << s.error_message();
}

// The compiled planner takes an already compiled preference (e.g. a model's) in CreateGraph and
// SetPreference, checks it, and prefers it to the words.
TEST_F(ServicesTest, TheGraphFollowsAStructuredPreferenceAndChecksIt) {
  v1::CreateGraphRequest cg;
  cg.set_session_id("s");
  cg.set_planner("compiled");
  cg.set_preference("where the kitchen is");  // the rule compiler cannot use these words
  v1::PreferenceRegion* r = cg.mutable_structured()->add_stages()->add_regions();
  r->set_name("bottom-right corner");
  r->set_frame(v1::PreferenceRegion::FRAME_EXTENT);
  r->set_x0(0.5);
  r->set_x1(1.5);  // out of range
  r->set_y1(0.5);
  v1::GraphInfo gi;
  grpc::Status s = graph_->CreateGraph(Ctx().get(), cg, &gi);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(),
            "structured: stages[0].regions[0] \"bottom-right corner\": x1 1.5 is outside 0..1 "
            "(extent boxes are fractions of the map's extent)");
  r->set_x1(1);
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi).ok());

  v1::SetGraphPreferenceRequest sp;
  sp.set_session_id("s");
  sp.set_text("the sunny side");
  v1::PreferenceRegion* d = sp.mutable_structured()->add_avoid();
  d->set_name("within 5 m of (2, 3)");
  d->set_shape(v1::PreferenceRegion::SHAPE_DISC);
  d->set_frame(v1::PreferenceRegion::FRAME_WORLD);
  d->set_cx(2);
  d->set_cy(3);
  d->set_radius(5);
  sp.mutable_structured()->set_avoid_revisit(true);
  v1::GraphPreferenceReply spr;
  ASSERT_TRUE(graph_->SetPreference(Ctx().get(), sp, &spr).ok());
  EXPECT_EQ(spr.understood(),
            "stay out of the area within 5 m of (2, 3); do not revisit explored places");
  EXPECT_EQ(spr.summary(), "avoid: [within 5 m of (2, 3)]; avoid_revisit");
  d->set_frame(v1::PreferenceRegion::FRAME_EXTENT);
  s = graph_->SetPreference(Ctx().get(), sp, &spr);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("structured: avoid[0]"), std::string::npos) << s.error_message();
  d->set_shape(static_cast<v1::PreferenceRegion::Shape>(9));
  s = graph_->SetPreference(Ctx().get(), sp, &spr);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("structured.avoid[0].shape: unknown value 9"), std::string::npos)
      << s.error_message();
}

// A numbered Integrate whose reply was lost is answered again, not integrated twice (the octomap
// backend would count the same rays twice).
TEST_F(ServicesTest, ANumberedIntegrateRepeatedIsAnsweredNotAppliedAgain) {
  v1::WorldInfo info;
  ASSERT_TRUE(CreateWorld("q", 3, &info).ok());
  ASSERT_TRUE(CreateMapFor("q", info, "octomap").ok());
  v1::SessionRequest sr;
  sr.set_session_id("q");
  v1::SenseReply sense;
  ASSERT_TRUE(sim_->Sense(Ctx().get(), sr, &sense).ok());
  v1::MapRequest mr;
  mr.set_session_id("q");
  auto belief = [&] {
    v1::Grid g;
    EXPECT_TRUE(map_->GetBelief(Ctx().get(), mr, &g).ok());
    return g.cells();
  };
  v1::IntegrateRequest in;
  in.set_session_id("q");
  *in.add_scans() = sense.scan();
  in.set_return_changes(true);
  in.set_sequence(1);
  v1::IntegrateReply first, again;
  ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &first).ok());
  ASSERT_GT(first.changed_cells(), 0);
  const std::string after_first = belief();
  ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &again).ok());
  EXPECT_EQ(again.SerializeAsString(), first.SerializeAsString()) << "the first try's reply";
  EXPECT_EQ(belief(), after_first);
  // Without asking for the changes the first time, a retry that asks still gets them.
  in.set_sequence(2);
  in.set_return_changes(false);
  v1::IntegrateReply second;
  ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &second).ok());
  EXPECT_EQ(second.changed_cells(), 0);  // applied: the same scan shows nothing new
  in.set_return_changes(true);
  ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &again).ok());
  EXPECT_EQ(again.changed_cells(), 0);
  EXPECT_EQ(again.changes().cell_index_size(), 0);
  // An older number is a stale retry.
  in.set_sequence(1);
  grpc::Status s = map_->Integrate(Ctx().get(), in, &again);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("sequence 1 is older than the last call applied (2)"),
            std::string::npos)
      << s.error_message();
  // Unnumbered calls are applied every time.
  in.set_sequence(0);
  ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &again).ok());
  EXPECT_EQ(again.changed_cells(), 0);
}

// Drives `moves` decisions of `planner` through the three services and returns the poses.
TEST_F(ServicesTest, ExplorationOverGrpcMatchesInProcess) {
  const uint64_t seed = 11;
  v1::WorldInfo info;
  ASSERT_TRUE(CreateWorld("e", seed, &info).ok());
  ASSERT_TRUE(CreateMapFor("e", info).ok());
  v1::CreateGraphRequest cg;
  cg.set_session_id("e");
  cg.set_planner("tare_local");
  cg.set_seed(5);
  v1::GraphInfo gi;
  ASSERT_TRUE(graph_->CreateGraph(Ctx().get(), cg, &gi).ok());

  auto integrate_and_update = [&](const std::vector<v1::Scan>& scans, const v1::Point2& pose) {
    v1::IntegrateRequest in;
    in.set_session_id("e");
    for (const v1::Scan& s : scans) *in.add_scans() = s;
    v1::IntegrateReply ir;
    ASSERT_TRUE(map_->Integrate(Ctx().get(), in, &ir).ok());
    v1::MapRequest mr;
    mr.set_session_id("e");
    v1::UpdateRequest up;
    up.set_session_id("e");
    ASSERT_TRUE(map_->GetBelief(Ctx().get(), mr, up.mutable_belief()).ok());
    *up.mutable_robot() = pose;
    v1::UpdateReply ur;
    up.set_count_global_frontiers(counted_ == 0);  // asked for once, then the cheap path
    ASSERT_TRUE(graph_->Update(Ctx().get(), up, &ur).ok());
    if (counted_++ == 0) {
      EXPECT_GE(ur.global_frontiers(), ur.window_frontiers());
    } else {
      EXPECT_EQ(ur.global_frontiers(), -1);
    }
  };
  v1::SessionRequest sr;
  sr.set_session_id("e");
  v1::SenseReply sense;
  ASSERT_TRUE(sim_->Sense(Ctx().get(), sr, &sense).ok());
  integrate_and_update({sense.scan(), sense.scan()}, sense.pose());

  absl::StatusOr<World> world = GenerateWorld(seed);
  ASSERT_TRUE(world.ok());
  ExplorationEnv env(*world);
  auto planner = CreatePlanner("tare_local", {.seed = 5});
  ASSERT_TRUE(planner.ok());
  ASSERT_TRUE((*planner)
                  ->Reset({&world->ground_truth, env.belief().grid(), env.graph(), env.robot(), 0})
                  .ok());
  for (int step = 0; step < 25; ++step) {
    v1::PlanRequest pr;
    pr.set_session_id("e");
    v1::PlanReply plan;
    ASSERT_TRUE(graph_->Plan(Ctx().get(), pr, &plan).ok());
    v1::FollowRequest fr;
    fr.set_session_id("e");
    *fr.mutable_path() = plan.path();
    v1::FollowReply follow;
    ASSERT_TRUE(sim_->Follow(Ctx().get(), fr, &follow).ok());
    ASSERT_GT(follow.scans_size(), 0);
    EXPECT_EQ(follow.scans(0).ray_aim_col_size(), follow.scans(0).ray_length_size());
    EXPECT_GT(follow.scans(0).ray_length_size(), 0) << "rays are sent unless omitted";
    integrate_and_update({follow.scans().begin(), follow.scans().end()}, follow.pose());

    absl::StatusOr<Decision> d = (*planner)->Decide(
        {&world->ground_truth, env.belief().grid(), env.graph(), env.robot(), env.step()});
    ASSERT_TRUE(d.ok());
    ASSERT_TRUE(env.MoveTo(d->target).ok());
    ASSERT_EQ(follow.pose().x(), env.robot().x) << "step " << step;
    ASSERT_EQ(follow.pose().y(), env.robot().y) << "step " << step;
    ASSERT_DOUBLE_EQ(follow.travel_distance_m(), env.travel_distance());
  }
}

// GET http://127.0.0.1:port/path with a plain socket; returns the whole response.
std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    const std::string req =
        "GET " + path + " HTTP/1.0\r\nHost: localhost\r\nConnection: close\r\n\r\n";
    if (write(fd, req.data(), req.size()) == static_cast<ssize_t>(req.size())) {
      char buf[4096];
      for (ssize_t n; (n = read(fd, buf, sizeof(buf))) > 0;) out.append(buf, n);
    }
  }
  close(fd);
  return out;
}

TEST(ServerMetricsTest, MetricsEndpointCountsRequestsAndErrorsPerMethod) {
  SimulationCore core;
  SimulationService service(&core);
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> server = rpc::RpcServer::Start(
      {.name = "simulation", .host = "127.0.0.1", .port = 0, .metrics_port = 0}, {&service},
      std::make_shared<rpc::Metrics>("simulation"));
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_GT((*server)->metrics_port(), 0);
  auto stub = v1::SimulationService::NewStub(
      grpc::CreateChannel((*server)->address(), grpc::InsecureChannelCredentials()));
  v1::SessionRequest req;
  req.set_session_id("nobody");
  v1::SenseReply reply;
  for (int i = 0; i < 3; ++i) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    EXPECT_EQ(stub->Sense(&ctx, req, &reply).error_code(), StatusCode::NOT_FOUND);
  }
  const std::string page = HttpGet((*server)->metrics_port(), "/metrics");
  EXPECT_NE(page.find("200 OK"), std::string::npos) << page.substr(0, 200);
  EXPECT_NE(page.find("helm_rpc_requests_total{code=\"5\",method=\"/helm.v1.SimulationService/"
                      "Sense\",service=\"simulation\"} 3"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("helm_rpc_errors_total{method=\"/helm.v1.SimulationService/"
                      "Sense\",service=\"simulation\"} 3"),
            std::string::npos);
  EXPECT_NE(page.find("helm_rpc_latency_seconds_count{method=\"/helm.v1.SimulationService/"
                      "Sense\",service=\"simulation\"} 3"),
            std::string::npos);
}

TEST(ServerTest, APortInUseIsUnavailableNotShared) {
  SimulationCore core;
  SimulationService a(&core), b(&core);
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> first = rpc::RpcServer::Start(
      {.name = "simulation", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {&a}, nullptr);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> second = rpc::RpcServer::Start(
      {.name = "simulation", .host = "127.0.0.1", .port = (*first)->port(), .metrics_port = -1},
      {&b}, nullptr);
  ASSERT_FALSE(second.ok()) << "a second server on the same port would share its connections";
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find("in use"), std::string::npos) << second.status();
}

// grpc.health.v1.Health/Check for `service`, by hand (no health stubs in Debian's packages): the
// status, and the reply's serving status (1 SERVING, 2 NOT_SERVING) when OK.
std::pair<grpc::Status, int> HealthCheck(const std::string& address, const std::string& service) {
  std::string request;
  if (!service.empty()) request = std::string("\x0a") + static_cast<char>(service.size()) + service;
  grpc::Slice slice(request);
  grpc::ByteBuffer req(&slice, 1), resp;
  grpc::GenericStub stub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &req, &resp,
                 [&done](grpc::Status s) { done.set_value(std::move(s)); });
  grpc::Status status = done.get_future().get();
  int serving = 0;
  std::vector<grpc::Slice> slices;
  if (status.ok() && resp.Dump(&slices).ok()) {
    std::string bytes;
    for (const grpc::Slice& s : slices)
      bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
    if (bytes.size() == 2 && bytes[0] == 0x08) serving = bytes[1];
  }
  return {status, serving};
}

TEST(ServerTest, HealthAnswersForTheServerAndEachServiceByName) {
  SimulationCore sim_core;
  MappingCore map_core;
  SimulationService sim(&sim_core);
  MappingService map(&map_core);
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> server = rpc::RpcServer::Start(
      {.name = "two", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {&sim, &map}, nullptr);
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();
  for (const std::string name : {"", "helm.v1.SimulationService", "helm.v1.MappingService"}) {
    auto [status, serving] = HealthCheck(address, name);
    EXPECT_TRUE(status.ok()) << "'" << name << "': " << status.error_message();
    EXPECT_EQ(serving, 1) << "'" << name << "' is not SERVING";
  }
  // A service this server does not hold is NOT_FOUND (the health protocol's answer).
  EXPECT_EQ(HealthCheck(address, "helm.v1.GraphService").first.error_code(), StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace helm
