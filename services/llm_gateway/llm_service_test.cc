// The gateway's proto edge: the preference regions and the graph nodes of a decision survive the
// conversion both ways (and the prompt's request carries the regions too); malformed regions are
// INVALID_ARGUMENT naming the field; over gRPC the local reasoner acts on them.
#include "services/llm_gateway/llm_service.h"

#include <chrono>
#include <future>
#include <limits>
#include <vector>

#include "common/rpc/server.h"
#include "gtest/gtest.h"
#include "services/llm_gateway/testing/fake_openai_server.h"
#include "services/prompt/prompt_service.h"

namespace helm {
namespace {

// "Bottom-left corner" as a box in metres, an avoided disc, avoid_revisit and an unused word.
StructuredPreference WorldRegions() {
  StructuredPreference p;
  PreferenceRegion corner;
  corner.name = "bottom-left corner";
  corner.frame = PreferenceRegion::Frame::kWorld;
  corner.x0 = -40;
  corner.y0 = -30;
  corner.x1 = -2;
  corner.y1 = 20;
  p.stages.push_back({{corner}});
  PreferenceRegion disc;
  disc.name = "within 5 m of (30, 30)";
  disc.frame = PreferenceRegion::Frame::kWorld;
  disc.shape = PreferenceRegion::Shape::kDisc;
  disc.cx = 30;
  disc.cy = 30;
  disc.radius = 5;
  p.avoid.push_back(disc);
  p.avoid_revisit = true;
  p.unused = {"kitchen"};
  return p;
}

void ExpectSameRegion(const PreferenceRegion& a, const PreferenceRegion& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.frame, PreferenceRegion::Frame::kWorld);
  EXPECT_EQ(a.shape, b.shape);
  if (a.shape == PreferenceRegion::Shape::kBox) {
    EXPECT_EQ(a.x0, b.x0);
    EXPECT_EQ(a.y0, b.y0);
    EXPECT_EQ(a.x1, b.x1);
    EXPECT_EQ(a.y1, b.y1);
  } else {
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.radius, b.radius);
  }
  EXPECT_EQ(a.weight, b.weight);
}

void ExpectSamePreference(const StructuredPreference& a, const StructuredPreference& b) {
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (size_t i = 0; i < a.stages.size(); ++i) {
    ASSERT_EQ(a.stages[i].regions.size(), b.stages[i].regions.size());
    for (size_t k = 0; k < a.stages[i].regions.size(); ++k) {
      ExpectSameRegion(a.stages[i].regions[k], b.stages[i].regions[k]);
    }
  }
  ASSERT_EQ(a.avoid.size(), b.avoid.size());
  for (size_t k = 0; k < a.avoid.size(); ++k) ExpectSameRegion(a.avoid[k], b.avoid[k]);
  EXPECT_EQ(a.avoid_revisit, b.avoid_revisit);
  EXPECT_EQ(a.prioritize_unknown, b.prioritize_unknown);
  EXPECT_EQ(a.unused, b.unused);
  EXPECT_EQ(a.Summary(), b.Summary());
}

// Robot at (0, 0); A (4, 0) is a little better by utility per metre, B (-4, 0) lies in the corner.
DecideInput Decision() {
  DecideInput in;
  in.messages = {{"user", "pick"}};
  in.robot = {0, 0};
  in.candidates = {{{4, 0}, 10, 4.0, false}, {{-4, 0}, 8, 4.0, false}};
  in.preference = "explore the bottom-left corner first";
  in.nodes = {{0, {0, 0}, 0, true}, {3, {4, 0}, 10, false}, {7, {-4, 0}, 8, false}};
  return in;
}

TEST(LlmServiceConvertTest, DecideRequestCarriesTheRegionsAndTheGraph) {
  DecideInput in = Decision();
  in.preference_regions = WorldRegions();
  v1::DecideRequest req;
  ToProto(in, &req);
  ASSERT_TRUE(req.has_preference_regions());
  EXPECT_EQ(req.preference_regions().stages(0).regions(0).x1(), -2);
  EXPECT_EQ(req.preference_regions().stages(0).regions(0).frame(),
            v1::PreferenceRegion::FRAME_WORLD);
  EXPECT_EQ(req.preference_regions().avoid(0).radius(), 5);
  absl::StatusOr<DecideInput> back = FromProto(req);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->preference, in.preference);
  ASSERT_TRUE(back->preference_regions.has_value());
  EXPECT_EQ(back->preference_regions->text, in.preference);
  ExpectSamePreference(*back->preference_regions, *in.preference_regions);
  ASSERT_EQ(back->nodes.size(), in.nodes.size());
  for (size_t i = 0; i < in.nodes.size(); ++i) {
    EXPECT_EQ(back->nodes[i].id, in.nodes[i].id);
    EXPECT_EQ(back->nodes[i].position, in.nodes[i].position);
    EXPECT_EQ(back->nodes[i].utility, in.nodes[i].utility);
    EXPECT_EQ(back->nodes[i].visited, in.nodes[i].visited);
  }
  EXPECT_EQ(back->candidates.size(), 2u);

  // Without a preference nothing extra travels, and nothing comes back.
  DecideInput plain = Decision();
  plain.preference.clear();
  plain.nodes.clear();
  v1::DecideRequest plain_req;
  ToProto(plain, &plain_req);
  EXPECT_FALSE(plain_req.has_preference_regions());
  EXPECT_EQ(plain_req.nodes_size(), 0);
  EXPECT_FALSE(FromProto(plain_req)->preference_regions.has_value());
}

TEST(LlmServiceConvertTest, MalformedRegionsAreInvalidArgumentNamingTheField) {
  DecideInput in = Decision();
  in.preference_regions = WorldRegions();
  v1::DecideRequest req;
  ToProto(in, &req);
  v1::DecideRequest bad = req;
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_x0(5);  // x0 > x1
  absl::StatusOr<DecideInput> r = FromProto(bad);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("preference_regions.stages[0].regions[0]"), std::string::npos)
      << r.status();
  bad = req;
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_frame(
      v1::PreferenceRegion::FRAME_EXTENT);
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_x0(0.1);
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_x1(0.5);
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_y0(0.1);
  bad.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_y1(0.5);
  r = FromProto(bad);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("preference_regions.stages[0].regions[0]: regions here are "
                                      "resolved to world metres"),
            std::string::npos)
      << r.status();
  bad = req;
  bad.mutable_preference_regions()->mutable_avoid(0)->set_radius(0);
  EXPECT_EQ(FromProto(bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = req;
  bad.mutable_preference_regions()->add_stages();
  r = FromProto(bad);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("stages[1]"), std::string::npos) << r.status();
}

TEST(LlmServiceConvertTest, ComposeRequestCarriesTheRegions) {
  PromptInput in;
  in.robot = {0, 0};
  in.nodes = {{0, {0, 0}, 0, true}, {1, {4, 0}, 3, false}};
  in.edges = {{0, 1, 4.0}};
  in.preference = "explore the bottom-left corner first";
  in.preference_regions = WorldRegions();
  v1::ComposeRequest req;
  ToProto(in, &req);
  absl::StatusOr<PromptInput> back = FromProto(req);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_TRUE(back->preference_regions.has_value());
  EXPECT_EQ(back->preference_regions->text, in.preference);
  ExpectSamePreference(*back->preference_regions, *in.preference_regions);
  in.preference_regions.reset();
  v1::ComposeRequest plain;
  ToProto(in, &plain);
  EXPECT_FALSE(plain.has_preference_regions());
  req.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_x0(5);  // > x1
  EXPECT_EQ(FromProto(req).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LlmServiceConvertTest, PositionsAndFiguresNoMissionCanHaveAreInvalidArgument) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  v1::DecideRequest decide;
  ToProto(Decision(), &decide);
  ASSERT_TRUE(FromProto(decide).ok());
  decide.mutable_robot()->set_x(nan);
  absl::StatusOr<DecideInput> d = FromProto(decide);
  ASSERT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("robot"), std::string::npos) << d.status();
  decide.mutable_robot()->set_x(0);
  decide.mutable_nodes(1)->mutable_position()->set_y(1e300);
  d = FromProto(decide);
  ASSERT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("nodes[1]"), std::string::npos) << d.status();

  PromptInput in;
  in.robot = {0, 0};
  in.nodes = {{0, {0, 0}, 0, true}};
  in.explored_ratio = 0.5;
  v1::ComposeRequest compose;
  ToProto(in, &compose);
  ASSERT_TRUE(FromProto(compose).ok());
  for (double bad : {7.0, -0.1, nan}) {
    compose.set_explored_ratio(bad);
    absl::StatusOr<PromptInput> c = FromProto(compose);
    ASSERT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(c.status().message().find("explored_ratio"), std::string::npos) << c.status();
  }
  compose.set_explored_ratio(0.5);
  compose.set_step(-3);
  EXPECT_EQ(FromProto(compose).status().code(), absl::StatusCode::kInvalidArgument);
}

// `gateway` served over gRPC on loopback, and a stub for it.
struct Served {
  explicit Served(const LlmGateway& gateway) : service(&gateway) {
    absl::StatusOr<std::unique_ptr<rpc::RpcServer>> started = rpc::RpcServer::Start(
        {.name = "llm_gateway", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {&service},
        std::make_shared<rpc::Metrics>("llm_gateway"));
    EXPECT_TRUE(started.ok()) << started.status();
    if (!started.ok()) return;
    server = std::move(*started);
    stub = v1::LlmGatewayService::NewStub(
        grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  }
  LlmGatewayService service;
  std::unique_ptr<rpc::RpcServer> server;
  std::unique_ptr<v1::LlmGatewayService::Stub> stub;
};

TEST(LlmGatewayServiceTest, TheLocalReasonerFollowsTheRegionsSentOverGrpc) {
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create("local");
  ASSERT_TRUE(gateway.ok());
  Served served(*gateway);
  ASSERT_TRUE(served.stub);
  auto& stub = served.stub;
  auto decide = [&](const DecideInput& in, v1::DecideReply* reply) {
    v1::DecideRequest req;
    ToProto(in, &req);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return stub->Decide(&ctx, req, reply);
  };
  DecideInput in = Decision();
  v1::DecideReply reply;
  ASSERT_TRUE(decide(in, &reply).ok());
  EXPECT_EQ(reply.choice().x(), 4);  // the words alone: utility per metre
  in.preference_regions = WorldRegions();
  ASSERT_TRUE(decide(in, &reply).ok());
  EXPECT_EQ(reply.choice().x(), -4);  // the regions: the corner's candidate
  EXPECT_NE(reply.reasoning().find("Serving stage 1 of 1 (bottom-left corner)"), std::string::npos)
      << reply.reasoning();
  // A malformed region is the caller's error.
  v1::DecideRequest req;
  ToProto(in, &req);
  req.mutable_preference_regions()->mutable_stages(0)->mutable_regions(0)->set_x0(5);  // > x1
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  EXPECT_EQ(stub->Decide(&ctx, req, &reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST(LlmGatewayServiceTest, AModelSlowerThanTheCallsDeadlineGivesTheFallbackNotATimeout) {
  // The endpoint takes 8 s per reply and the gateway would wait 4 × 6 s; the caller gives the
  // call 2.5 s and gets the local reasoner's answer, marked as a fallback (the model's attempts
  // stop 1 s before the caller's deadline: slack for a loaded machine).
  test_support::FakeReply slow = test_support::Completion("[4, 8]");
  slow.delay_ms = 8000;
  test_support::FakeOpenAiServer endpoint({slow});
  OpenAiOptions o;
  o.base_url = endpoint.base_url();
  o.model = "fake-model";
  o.timeout_ms = 6000;
  o.retries = 3;
  o.backoff_ms = 10;
  absl::StatusOr<LlmGateway> gateway =
      LlmGateway::Create({.backend = "openai", .openai = o, .deadline_reserve_ms = 1000});
  ASSERT_TRUE(gateway.ok()) << gateway.status();
  Served served(*gateway);
  ASSERT_TRUE(served.stub);
  DecideInput in = Decision();
  v1::DecideRequest req;
  ToProto(in, &req);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(2500));
  v1::DecideReply reply;
  const grpc::Status st = served.stub->Decide(&ctx, req, &reply);
  ASSERT_TRUE(st.ok()) << st.error_code() << ": " << st.error_message();
  EXPECT_TRUE(reply.fallback());
  EXPECT_NE(reply.fallback_reason().find("deadline"), std::string::npos) << reply.fallback_reason();
}

TEST(LlmGatewayServiceTest, CallsWaitingForAModelDoNotHoldUpTheOthers) {
  // Eight calls wait for a model that takes 20 s (more than gRPC has callback threads on a small
  // machine); a call that needs no model, made meanwhile, is answered at once.
  test_support::FakeReply slow = test_support::Completion("never mind");
  slow.delay_ms = 20000;
  test_support::FakeOpenAiServer endpoint({slow});
  OpenAiOptions o;
  o.base_url = endpoint.base_url();
  o.model = "fake-model";
  o.timeout_ms = 20000;
  o.retries = 0;
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create({.backend = "openai", .openai = o});
  ASSERT_TRUE(gateway.ok()) << gateway.status();
  Served served(*gateway);
  ASSERT_TRUE(served.stub);
  std::vector<std::future<grpc::StatusCode>> waiting;
  for (int i = 0; i < 8; ++i) {
    waiting.push_back(std::async(std::launch::async, [&] {
      v1::CompleteRequest req;
      v1::ChatMessage* m = req.add_messages();
      m->set_role("user");
      m->set_content("hello");
      v1::CompleteReply reply;
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(4));
      return served.stub->Complete(&ctx, req, &reply).error_code();
    }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // all eight are in
  v1::DecideRequest bad;  // no candidates: the gateway answers INVALID_ARGUMENT, no model asked
  v1::DecideReply reply;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  EXPECT_EQ(served.stub->Decide(&ctx, bad, &reply).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // Each of the eight ran out of the caller's deadline (the client's timer or the gateway's
  // answer saying so, whichever comes first).
  for (auto& w : waiting) EXPECT_EQ(w.get(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

}  // namespace
}  // namespace helm
