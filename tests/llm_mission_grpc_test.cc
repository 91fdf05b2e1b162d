// A whole llm mission over gRPC: simulation, mapping, graph, prompt and llm_gateway servers on
// loopback, the gateway's openai backend pointed at a scripted OpenAI-compatible server that reads
// the prompt and names a candidate. Also: the API key never shows in logs, errors, events or
// reports, even when the endpoint echoes it back.
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "absl/strings/str_format.h"
#include "common/rpc/server.h"
#include "gtest/gtest.h"
#include "helm/v1/mission.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "services/graph/graph_service.h"
#include "services/llm_gateway/llm_service.h"
#include "services/llm_gateway/testing/fake_openai_server.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_service.h"
#include "services/prompt/prompt_service.h"
#include "services/simulation/simulation_service.h"
#include "spdlog/sinks/ostream_sink.h"
#include "spdlog/spdlog.h"

namespace helm {
namespace {

using test_support::FakeOpenAiServer;
using test_support::FakeReply;

constexpr char kKey[] = "sk-live-DO-NOT-LEAK-7f3a9c";

// A model stand-in: answers the best listed candidate (utility per metre), DeepSeek-style.
FakeReply Model(const FakeOpenAiServer::Request& r) {
  const nlohmann::json body = nlohmann::json::parse(r.body, nullptr, false);
  if (body.is_discarded() || !body.contains("messages")) return {400, R"({"error":"bad"})"};
  const std::string prompt = body["messages"][1]["content"].get<std::string>();
  std::istringstream lines(prompt);
  std::string line, best;
  double best_value = -1;
  while (std::getline(lines, line)) {
    double x, y, dist;
    int utility;
    if (std::sscanf(line.c_str(), "- (%lf, %lf): utility %d, %lf m away", &x, &y, &utility,
                    &dist) == 4) {
      const double value = utility / std::max(dist, 4.0);
      if (value > best_value) {
        best_value = value;
        best = absl::StrFormat("[%.1f, %.1f]", x, y);
      }
    }
  }
  return test_support::Completion(absl::StrCat("{\"next\": ", best, "}"),
                                  "The best frontier per metre is " + best + ".", 900, 40);
}

std::unique_ptr<rpc::RpcServer> Serve(const std::string& name, grpc::Service* service) {
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> s =
      rpc::RpcServer::Start({.name = name, .host = "127.0.0.1", .port = 0, .metrics_port = -1},
                            {service}, std::make_shared<rpc::Metrics>(name));
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? std::move(*s) : nullptr;
}

// The five services an llm mission uses, each on its own gRPC server, and a mission manager
// reaching them through gRPC ports (Decide gets `decide_deadline_ms`).
struct GrpcLlmStack {
  GrpcLlmStack(const PromptComposer* composer, const LlmGateway* gateway, int decide_deadline_ms)
      : ps(composer), ls(gateway), llm(GrpcLlm(Channel(*s5), decide_deadline_ms, 10000)) {}
  static std::shared_ptr<grpc::Channel> Channel(const rpc::RpcServer& s) {
    return grpc::CreateChannel(s.address(), grpc::InsecureChannelCredentials());
  }
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  SimulationService ss{&sc};
  MappingService ms{&mc};
  GraphService gs{&gc};
  PromptService ps;
  LlmGatewayService ls;
  std::unique_ptr<rpc::RpcServer> s1 = Serve("simulation", &ss), s2 = Serve("mapping", &ms),
                                  s3 = Serve("graph", &gs), s4 = Serve("prompt", &ps),
                                  s5 = Serve("llm_gateway", &ls);
  std::unique_ptr<SimulationPort> sim = GrpcSimulation(Channel(*s1), 5000);
  std::unique_ptr<MappingPort> map = GrpcMapping(Channel(*s2), 5000);
  std::unique_ptr<GraphPort> graph = GrpcGraph(Channel(*s3), 5000);
  std::unique_ptr<PromptPort> prompt = GrpcPrompt(Channel(*s4), 5000);
  std::unique_ptr<LlmPort> llm;
  MissionManager manager{{sim.get(), map.get(), graph.get(), prompt.get(), llm.get()}};
};

class LlmMissionGrpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    logger_ = std::make_shared<spdlog::logger>(
        "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(logs_));
    previous_ = spdlog::default_logger();
    spdlog::set_default_logger(logger_);
    spdlog::set_level(spdlog::level::trace);
  }
  void TearDown() override {
    spdlog::set_default_logger(previous_);
    spdlog::set_level(spdlog::level::warn);
  }

  // Runs an llm mission on dungeon `seed` against `endpoint`; returns its report over gRPC.
  v1::MissionReport RunMission(const std::string& endpoint, uint64_t seed,
                               std::vector<MissionEvent>* events) {
    absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
    EXPECT_TRUE(composer.ok()) << composer.status();
    LlmGatewayOptions o{.backend = "openai"};
    o.openai.base_url = endpoint;
    o.openai.model = "fake-model";
    o.openai.api_key = kKey;
    o.openai.retries = 1;
    o.openai.backoff_ms = 1;
    absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(o);
    EXPECT_TRUE(gateway.ok()) << gateway.status();
    GrpcLlmStack stack(&*composer, &*gateway, 60000);
    MissionManager& manager = stack.manager;
    MissionService mission(&manager);
    auto s6 = Serve("mission", &mission);
    auto stub = v1::MissionService::NewStub(GrpcLlmStack::Channel(*s6));

    v1::StartMissionRequest req;
    req.mutable_world()->set_generator_seed(seed);
    req.set_planner("llm");
    req.set_preference("the west wing first");
    v1::StartMissionReply started;
    grpc::ClientContext c1;
    c1.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    EXPECT_TRUE(stub->StartMission(&c1, req, &started).ok());
    EXPECT_TRUE(manager.WaitUntilEnded(started.mission_id(), 180000));
    bool ended = false;
    *events = *manager.Events(started.mission_id(), 0, &ended);
    v1::MissionRef ref;
    ref.set_mission_id(started.mission_id());
    v1::MissionReport report;
    grpc::ClientContext c2;
    c2.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    EXPECT_TRUE(stub->GetReport(&c2, ref, &report).ok());
    return report;
  }

  void ExpectNoKeyAnywhere(const v1::MissionReport& report,
                           const std::vector<MissionEvent>& events) {
    EXPECT_NE(logs_.str().find("listening on"), std::string::npos) << "the logs were not captured";
    EXPECT_EQ(logs_.str().find(kKey), std::string::npos) << "the key is in the logs";
    EXPECT_EQ(report.DebugString().find(kKey), std::string::npos) << "the key is in the report";
    for (const MissionEvent& e : events) {
      EXPECT_EQ(e.message.find(kKey), std::string::npos);
      EXPECT_EQ(e.decision.reasoning.find(kKey), std::string::npos);
      if (e.decision.llm) {
        EXPECT_EQ(e.decision.llm->decision.raw_answer.find(kKey), std::string::npos);
        EXPECT_EQ(e.decision.llm->decision.fallback_reason.find(kKey), std::string::npos);
      }
    }
  }

  std::ostringstream logs_;
  std::shared_ptr<spdlog::logger> logger_, previous_;
};

TEST_F(LlmMissionGrpcTest, AWholeMissionCompletesAgainstAnOpenAiCompatibleEndpoint) {
  FakeOpenAiServer endpoint(Model);
  std::vector<MissionEvent> events;
  const v1::MissionReport report = RunMission(endpoint.base_url(), 5, &events);
  EXPECT_EQ(report.status().state(), v1::MISSION_STATE_SUCCEEDED) << report.status().message();
  ASSERT_GT(report.llm_steps_size(), 0);
  EXPECT_EQ(report.llm_fallbacks(), 0);
  EXPECT_EQ(report.llm_calls(), static_cast<int>(endpoint.requests().size()));
  for (const v1::LlmStepRecord& s : report.llm_steps()) {
    const v1::LlmExchange& x = s.exchange();
    EXPECT_EQ(x.backend(), "openai");
    EXPECT_EQ(x.prompt_tokens(), 900);  // from the endpoint's usage
    EXPECT_EQ(x.completion_tokens(), 40);
    EXPECT_NE(x.reasoning().find("best frontier per metre"), std::string::npos);
    EXPECT_NE(x.raw_answer().find("\"next\""), std::string::npos);
    ASSERT_EQ(x.prompt_size(), 2);
    EXPECT_NE(x.prompt(1).content().find("the west wing first"), std::string::npos);
    // The regions the compiler understood crossed the prompt service's edge, in metres.
    EXPECT_NE(x.prompt(1).content().find(
                  "Understood as (x to the right, y up, metres): stage 1 [left half: x "),
              std::string::npos);
  }
  int with_llm = 0;
  for (const MissionEvent& e : events)
    with_llm += e.decision.llm != nullptr && e.kind == MissionEvent::Kind::kStep;
  EXPECT_EQ(with_llm, report.llm_steps_size());
  for (const auto& r : endpoint.requests()) {
    EXPECT_NE(r.head.find(std::string("Bearer ") + kKey), std::string::npos);
  }
  ExpectNoKeyAnywhere(report, events);
}

TEST_F(LlmMissionGrpcTest, AnEndpointThatRefusesAndEchoesTheKeyFallsBackWithoutLeakingIt) {
  FakeOpenAiServer endpoint(std::vector<FakeReply>{
      {401, absl::StrCat(R"({"error":{"message":"invalid key Bearer )", kKey, R"("}})")}});
  std::vector<MissionEvent> events;
  const v1::MissionReport report = RunMission(endpoint.base_url(), 5, &events);
  EXPECT_EQ(report.status().state(), v1::MISSION_STATE_SUCCEEDED) << report.status().message();
  ASSERT_GT(report.llm_steps_size(), 0);
  EXPECT_EQ(report.llm_fallbacks(), report.llm_steps_size());
  const v1::LlmExchange& x = report.llm_steps(0).exchange();
  EXPECT_TRUE(x.fallback());
  // The local reasoner got the regions through the gateway's edge and served them.
  EXPECT_NE(x.reasoning().find("Serving stage 1 of 1 (left half)"), std::string::npos)
      << x.reasoning();
  EXPECT_NE(x.fallback_reason().find("HTTP 401"), std::string::npos) << x.fallback_reason();
  EXPECT_NE(x.fallback_reason().find("[redacted]"), std::string::npos) << x.fallback_reason();
  // The gateway logged each fallback with the endpoint's (redacted) words.
  EXPECT_NE(logs_.str().find("local reasoner decides this step"), std::string::npos);
  EXPECT_NE(logs_.str().find("invalid key Bearer [redacted]"), std::string::npos);
  ExpectNoKeyAnywhere(report, events);
}

// Counter or histogram-count total of a family, over the metrics whose labels include `labels`.
double Total(prometheus::Registry& registry, const std::string& name,
             const std::map<std::string, std::string>& labels) {
  double sum = 0;
  for (const prometheus::MetricFamily& f : registry.Collect()) {
    if (f.name != name) continue;
    for (const prometheus::ClientMetric& m : f.metric) {
      size_t matched = 0;
      for (const prometheus::ClientMetric::Label& l : m.label) {
        auto it = labels.find(l.name);
        matched += it != labels.end() && it->second == l.value;
      }
      if (matched != labels.size()) continue;
      sum += f.type == prometheus::MetricType::Histogram
                 ? static_cast<double>(m.histogram.sample_count)
                 : m.counter.value;
    }
  }
  return sum;
}

TEST_F(LlmMissionGrpcTest, StopWhileTheModelDecidesEndsTheMissionWithoutWaitingForIt) {
  // The model takes 60 s per answer and the gateway would wait 60 s per attempt: a Stop cancels
  // the decision in flight (the gateway abandons the model's request), and the mission stops at
  // once, without another move.
  test_support::FakeReply slow = test_support::Completion("[0, 0]");
  slow.delay_ms = 60000;
  test_support::FakeOpenAiServer endpoint({slow});
  absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
  ASSERT_TRUE(composer.ok()) << composer.status();
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = endpoint.base_url();
  o.openai.model = "fake-model";
  o.openai.timeout_ms = 60000;
  o.openai.retries = 0;
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(o);
  ASSERT_TRUE(gateway.ok()) << gateway.status();
  GrpcLlmStack stack(&*composer, &*gateway, 600000);
  MissionManager& manager = stack.manager;
  MissionSpec spec;
  spec.world.seed = 5;
  spec.planner = "llm";
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok()) << id.status();
  // Wait until the model has the request (the endpoint saw it).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (endpoint.requests().empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(endpoint.requests().empty());
  const int step = manager.Get(*id)->step;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(manager.Stop(*id).ok());
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 20000)) << "the Stop waited for the model";
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MissionSnapshot done = *manager.Get(*id);
  EXPECT_EQ(done.state, MissionState::kStopped) << done.message;
  EXPECT_EQ(done.step, step);  // no move after the Stop
  EXPECT_LT(waited_s, 20.0);
  EXPECT_EQ(endpoint.requests().size(), 1u);  // and no request after it
}

TEST(LlmGatewayMetricsTest, DecisionsAreCountedInPrometheus) {
  FakeOpenAiServer endpoint(std::vector<FakeReply>{
      test_support::Completion("Go [8, 4]", "", 500, 20), test_support::Completion("nowhere"),
      test_support::Completion("still nowhere")});
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = endpoint.base_url();
  o.openai.model = "m";
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(o);
  ASSERT_TRUE(gateway.ok());
  prometheus::Registry registry;
  LlmMetrics metrics(registry);
  LlmGatewayService service(&*gateway, &metrics);
  auto server = Serve("llm_gateway", &service);
  auto stub = v1::LlmGatewayService::NewStub(
      grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  v1::DecideRequest req;
  *req.add_messages() = [] {
    v1::ChatMessage m;
    m.set_role("user");
    m.set_content("pick");
    return m;
  }();
  v1::Candidate* c = req.add_candidates();
  c->mutable_position()->set_x(8);
  c->mutable_position()->set_y(4);
  c->set_utility(3);
  for (int i = 0; i < 2; ++i) {  // the first answer is good; the second needs a fallback
    v1::DecideReply reply;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    ASSERT_TRUE(stub->Decide(&ctx, req, &reply).ok());
    EXPECT_EQ(reply.fallback(), i == 1);
    EXPECT_EQ(reply.llm_calls(), i == 0 ? 1 : 2);
  }
  EXPECT_EQ(Total(registry, "helm_llm_calls_total", {}), 3);
  EXPECT_EQ(Total(registry, "helm_llm_fallbacks_total", {}), 1);
  EXPECT_EQ(Total(registry, "helm_llm_tokens_total", {{"kind", "prompt"}}), 500 + 120 * 2);
  EXPECT_EQ(Total(registry, "helm_llm_latency_seconds", {}), 2);
}

constexpr char kBottomRightAnswer[] =
    R"({"stages": [{"regions": [{"name": "bottom-right corner", "shape": "box",
        "frame": "extent", "x0": 0.5, "y0": 0, "x1": 1, "y1": 0.5}]}], "avoid": [],
        "avoid_revisit": false, "prioritize_unknown": false, "unused": []})";

grpc::Status CompileOverGrpc(v1::LlmGatewayService::Stub& stub, const std::string& text,
                             v1::CompilePreferenceReply* reply) {
  v1::CompilePreferenceRequest req;
  req.set_text(text);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return stub.CompilePreference(&ctx, req, reply);
}

TEST(LlmGatewayCompilePreferenceTest, TheRpcAnswersTheStructuredFormItsSourceAndIsCounted) {
  FakeOpenAiServer endpoint(
      std::vector<FakeReply>{test_support::Completion(kBottomRightAnswer, "", 400, 60),
                             test_support::Completion("{\"stages\": \"the corner\"}")});
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = endpoint.base_url();
  o.openai.model = "m";
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(o);
  ASSERT_TRUE(gateway.ok()) << gateway.status();
  prometheus::Registry registry;
  LlmMetrics metrics(registry);
  LlmGatewayService service(&*gateway, &metrics);
  auto server = Serve("llm_gateway", &service);
  auto stub = v1::LlmGatewayService::NewStub(
      grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));

  v1::CompilePreferenceReply reply;
  ASSERT_TRUE(CompileOverGrpc(*stub, "the south-east first", &reply).ok());
  EXPECT_EQ(reply.source(), "llm");
  EXPECT_FALSE(reply.fallback());
  EXPECT_EQ(reply.understood(), "first the bottom-right corner");
  EXPECT_EQ(reply.backend(), "openai");
  EXPECT_EQ(reply.llm_calls(), 1);
  EXPECT_EQ(reply.prompt_tokens(), 400);
  EXPECT_EQ(reply.structured().text(), "the south-east first");
  ASSERT_EQ(reply.structured().stages_size(), 1);
  const v1::PreferenceRegion& r = reply.structured().stages(0).regions(0);
  EXPECT_EQ(r.name(), "bottom-right corner");
  EXPECT_EQ(r.frame(), v1::PreferenceRegion::FRAME_EXTENT);
  EXPECT_EQ(r.shape(), v1::PreferenceRegion::SHAPE_BOX);
  EXPECT_EQ(r.x0(), 0.5);
  EXPECT_EQ(r.y1(), 0.5);

  // An answer off the schema: the rule compiler's form, and why.
  reply.Clear();
  ASSERT_TRUE(CompileOverGrpc(*stub, "the bottom-left corner first, then the rest", &reply).ok());
  EXPECT_EQ(reply.source(), "rules");
  EXPECT_TRUE(reply.fallback());
  EXPECT_EQ(reply.fallback_reason(),
            "the answer does not fit the schema: answer: \"avoid\" is missing");
  EXPECT_EQ(reply.understood(),
            "first the bottom-left corner; then the right half and the top-left corner");
  EXPECT_EQ(reply.structured().stages(0).regions(0).name(), "bottom-left corner");

  // Words nothing can use: INVALID_ARGUMENT with what is accepted.
  const grpc::Status s = CompileOverGrpc(*stub, "the kitchen", &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("could not use: kitchen"), std::string::npos)
      << s.error_message();
  EXPECT_NE(s.error_message().find("bottom-left corner first"), std::string::npos);

  const std::map<std::string, std::string> rpc = {{"rpc", "CompilePreference"}};
  EXPECT_EQ(Total(registry, "helm_llm_calls_total", rpc), 2);
  EXPECT_EQ(Total(registry, "helm_llm_fallbacks_total", rpc), 1);
  EXPECT_EQ(Total(registry, "helm_llm_latency_seconds", rpc), 2);
  EXPECT_EQ(
      Total(registry, "helm_llm_tokens_total", {{"rpc", "CompilePreference"}, {"kind", "prompt"}}),
      400 + 120);
}

TEST(LlmGatewayCompilePreferenceTest, TheLocalBackendIsTheRuleCompilerOverGrpcToo) {
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create("local");
  ASSERT_TRUE(gateway.ok());
  LlmGatewayService service(&*gateway);
  auto server = Serve("llm_gateway", &service);
  auto stub = v1::LlmGatewayService::NewStub(
      grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  v1::CompilePreferenceReply reply;
  ASSERT_TRUE(CompileOverGrpc(*stub, "within 15 m of (20, -10); don't revisit", &reply).ok());
  EXPECT_EQ(reply.source(), "rules");
  EXPECT_FALSE(reply.fallback());
  EXPECT_EQ(reply.llm_calls(), 0);
  const v1::PreferenceRegion& d = reply.structured().stages(0).regions(0);
  EXPECT_EQ(d.shape(), v1::PreferenceRegion::SHAPE_DISC);
  EXPECT_EQ(d.frame(), v1::PreferenceRegion::FRAME_WORLD);
  EXPECT_EQ(d.radius(), 15);
  EXPECT_TRUE(reply.structured().avoid_revisit());
  const grpc::Status s = CompileOverGrpc(*stub, "", &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("empty"), std::string::npos) << s.error_message();
}

// A compiled mission over gRPC: the mission asks the gateway (openai, against the scripted
// endpoint) to compile, sends the structured form to the graph service, and the reply and the
// watched events say the model compiled it.
TEST_F(LlmMissionGrpcTest, ACompiledMissionGetsItsPreferenceFromTheModelOverGrpc) {
  FakeOpenAiServer endpoint(std::vector<FakeReply>{test_support::Completion(kBottomRightAnswer)});
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = endpoint.base_url();
  o.openai.model = "fake-model";
  o.openai.api_key = kKey;
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(o);
  ASSERT_TRUE(gateway.ok()) << gateway.status();
  SimulationCore sc;
  MappingCore mc;
  GraphCore gc;
  SimulationService ss(&sc);
  MappingService ms(&mc);
  GraphService gs(&gc);
  LlmGatewayService ls(&*gateway);
  auto s1 = Serve("simulation", &ss), s2 = Serve("mapping", &ms), s3 = Serve("graph", &gs),
       s5 = Serve("llm_gateway", &ls);
  auto ch = [](const rpc::RpcServer& s) {
    return grpc::CreateChannel(s.address(), grpc::InsecureChannelCredentials());
  };
  auto sim = GrpcSimulation(ch(*s1), 5000);
  auto map = GrpcMapping(ch(*s2), 5000);
  auto graph = GrpcGraph(ch(*s3), 5000);
  auto llm = GrpcLlm(ch(*s5), 10000, 10000);
  MissionManager manager({sim.get(), map.get(), graph.get(), nullptr, llm.get()});
  MissionService mission(&manager);
  auto s6 = Serve("mission", &mission);
  auto stub = v1::MissionService::NewStub(ch(*s6));

  v1::StartMissionRequest req;
  req.mutable_world()->set_generator_seed(3);
  req.set_planner("compiled");
  req.set_preference("the kitchen first");  // the rule compiler could not use these words
  req.mutable_limits()->set_step_interval_ms(5);
  v1::StartMissionReply started;
  grpc::ClientContext c1;
  c1.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  ASSERT_TRUE(stub->StartMission(&c1, req, &started).ok());
  v1::SetPreferenceRequest sp;
  sp.set_mission_id(started.mission_id());
  sp.set_text("the pantry next");
  v1::SetPreferenceReply ack;
  grpc::ClientContext c2;
  c2.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  ASSERT_TRUE(stub->SetPreference(&c2, sp, &ack).ok());
  EXPECT_EQ(ack.source(), "llm");
  EXPECT_FALSE(ack.fallback());
  EXPECT_EQ(ack.understood(), "first the bottom-right corner");
  EXPECT_EQ(ack.structured().text(), "the pantry next");
  EXPECT_EQ(ack.structured().stages(0).regions(0).name(), "bottom-right corner");
  EXPECT_GE(ack.applies_from_step(), 1);
  ASSERT_TRUE(manager.WaitUntilEnded(started.mission_id(), 120000));

  v1::MissionRef ref;
  ref.set_mission_id(started.mission_id());
  grpc::ClientContext c3;
  c3.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto reader = stub->WatchMission(&c3, ref);
  v1::MissionEvent e;
  std::vector<v1::MissionEvent> events;
  while (reader->Read(&e)) events.push_back(e);
  ASSERT_TRUE(reader->Finish().ok());
  int with_preference = 0, in_corner = 0;
  for (const v1::MissionEvent& ev : events) {
    if (ev.kind() == v1::MissionEvent::KIND_STARTED ||
        ev.kind() == v1::MissionEvent::KIND_PREFERENCE_CHANGED) {
      ++with_preference;
      EXPECT_EQ(ev.preference().source(), "llm") << ev.DebugString();
      EXPECT_EQ(ev.preference().understood(), "first the bottom-right corner");
      EXPECT_EQ(ev.preference().structured().stages(0).regions(0).x0(), 0.5);
    }
    if (ev.kind() == v1::MissionEvent::KIND_PREFERENCE_CHANGED) {
      EXPECT_EQ(ev.preference().text(), "the pantry next");
      EXPECT_EQ(ev.preference().applies_from_step(), ack.applies_from_step());
    }
    in_corner += ev.decision().reasoning().find("(bottom-right corner)") != std::string::npos;
  }
  EXPECT_EQ(with_preference, 2);
  EXPECT_GT(in_corner, 0);  // the graph service's planner followed the model's region
  EXPECT_EQ(endpoint.requests().size(), 2u);
  EXPECT_EQ(logs_.str().find(kKey), std::string::npos);
}

}  // namespace
}  // namespace helm
