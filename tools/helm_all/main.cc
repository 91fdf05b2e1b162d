// helm-all: every service in one process, each on its own port (defaults as the separate
// binaries); the mission calls the other cores in-process. For development, demos and tests.
#include <iostream>

#include "absl/strings/str_cat.h"
#include "common/config.h"
#include "common/rpc/server.h"
#include "services/graph/graph_service.h"
#include "services/llm_gateway/llm_service.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/mission_archive.h"
#include "services/mission/mission_metrics.h"
#include "services/mission/mission_service.h"
#include "services/prompt/prompt_service.h"
#include "services/simulation/simulation_service.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  using namespace helm;
  rpc::BlockTerminationSignals();
  std::map<std::string, std::string> defaults = {{"host", "127.0.0.1"},
                                                 {"mission_port", "50051"},
                                                 {"simulation_port", "50052"},
                                                 {"mapping_port", "50053"},
                                                 {"graph_port", "50054"},
                                                 {"prompt_port", "50055"},
                                                 {"llm_gateway_port", "50056"},
                                                 {"metrics_port", "9100"},
                                                 {"log_level", "info"},
                                                 {"maps_dir", ""},
                                                 {"maps_only", "false"},
                                                 {"retry_ms", "1000"},
                                                 {"template_dir", "services/prompt/templates"},
                                                 {"state_dir", ""},
                                                 {"max_running_missions", "64"},
                                                 {"max_finished_kept", "200"},
                                                 {"max_records", "1000"},
                                                 {"llm_compile_deadline_ms", "60000"}};
  defaults.merge(GatewayConfigDefaults("llm_"));
  defaults.merge(SessionLimitDefaults());  // for the simulation, mapping and graph sessions each //
                                           // llm_backend, llm_base_url, llm_model, ...
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << "usage: helm-all [--config FILE] [--key=value ...]\nkeys (env HELM_KEY):";
      for (const auto& [k, v] : defaults) std::cout << "\n  " << k << " (default '" << v << "')";
      std::cout << "\n";
      return 0;
    }
  }
  absl::StatusOr<Config> config = Config::Load("all", defaults, argc, argv);
  if (!config.ok()) {
    std::cerr << "helm-all: " << config.status().message() << "\n";
    return 2;
  }
  if (absl::Status s = rpc::InitLogging("helm-all", config->Get("log_level")); !s.ok()) {
    std::cerr << "helm-all: " << s.message() << "\n";
    return 2;
  }
  std::map<std::string, int> ports;
  for (const char* key :
       {"mission_port", "simulation_port", "mapping_port", "graph_port", "prompt_port",
        "llm_gateway_port", "metrics_port", "retry_ms", "max_running_missions", "max_finished_kept",
        "max_records", "llm_compile_deadline_ms"}) {
    const std::string k = key;
    const int lo = k == "metrics_port" || k == "max_finished_kept" || k == "max_records" ? -1
                   : k == "max_running_missions"                                         ? 1
                   : k == "llm_compile_deadline_ms"                                      ? 10
                                                                                         : 0;
    const int hi = k == "retry_ms"                  ? 600000
                   : k == "llm_compile_deadline_ms" ? 3600000
                   : k == "max_running_missions"    ? 4096
                   : k == "max_finished_kept"       ? 1000000
                   : k == "max_records"             ? 100000000
                                                    : 65535;
    absl::StatusOr<int> v = config->GetInt(key, lo, hi);
    if (!v.ok()) {
      spdlog::critical("{}", std::string(v.status().message()));
      return 2;
    }
    ports[key] = *v;
  }
  absl::StatusOr<SimulationOptions> sim_options = SimulationOptionsFrom(*config);
  if (!sim_options.ok()) {
    spdlog::critical("{}", std::string(sim_options.status().message()));
    return 2;
  }
  absl::StatusOr<SessionLimits> limits = SessionLimitsFrom(*config);
  if (!limits.ok()) {
    spdlog::critical("{}", std::string(limits.status().message()));
    return 2;
  }
  SimulationCore sim_core(*std::move(sim_options));
  MappingCore map_core;
  GraphCore graph_core;
  sim_core.SetSessionLimits(*limits);
  map_core.SetSessionLimits(*limits);
  graph_core.SetSessionLimits(*limits);
  std::unique_ptr<SimulationPort> sim = InProcessSimulation(&sim_core);
  std::unique_ptr<MappingPort> map = InProcessMapping(&map_core);
  std::unique_ptr<GraphPort> graph = InProcessGraph(&graph_core);
  absl::StatusOr<PromptComposer> composer =
      PromptComposer::FromDirectory(config->Get("template_dir"));
  if (!composer.ok()) {
    spdlog::critical("{}", std::string(composer.status().message()));
    return 2;
  }
  absl::StatusOr<LlmGatewayOptions> gateway_options = GatewayOptionsFromConfig(*config, "llm_");
  if (!gateway_options.ok()) {
    spdlog::critical("{}", std::string(gateway_options.status().message()));
    return 2;
  }
  absl::StatusOr<LlmGateway> gateway = LlmGateway::Create(*gateway_options);
  if (!gateway.ok()) {
    spdlog::critical("{}", std::string(gateway.status().message()));
    return 2;
  }
  std::unique_ptr<PromptPort> prompt = InProcessPrompt(&*composer);
  std::unique_ptr<LlmPort> llm = InProcessLlm(&*gateway, ports["llm_compile_deadline_ms"]);
  auto metrics = std::make_shared<rpc::Metrics>("all");
  absl::StatusOr<MissionRecords> records =
      OpenMissionRecords(config->Get("state_dir"), ports["max_records"]);
  if (!records.ok()) {
    spdlog::critical("{}", std::string(records.status().message()));
    return 2;
  }
  std::shared_ptr<ReportRecorder> recorder = records->recorder;
  auto record_metrics = MissionMetrics(metrics->registry());
  auto manager = std::make_unique<MissionManager>(
      MissionPorts{sim.get(), map.get(), graph.get(), prompt.get(), llm.get()},
      MissionManagerOptions{
          .retry_ms = ports["retry_ms"],
          .on_event =
              [record_metrics, recorder](const std::string& id, const MissionEvent& e) {
                record_metrics(id, e);
                recorder->OnEvent(id, e);
              },
          .first_mission_number = records->first_mission_number,
          .max_running = ports["max_running_missions"],
          .max_finished_kept = ports["max_finished_kept"],
          .max_summaries = config->Get("state_dir").empty() ? ports["max_records"] : -1,
          .reserve_number = [recorder](int number) { return recorder->ReserveNumber(number); }});
  recorder->set_manager(manager.get());
  PromptService prompt_service(&*composer);
  LlmMetrics llm_metrics(metrics->registry());
  LlmGatewayService llm_service(&*gateway, &llm_metrics);
  SimulationService sim_service(&sim_core);
  MappingService map_service(&map_core);
  GraphService graph_service(&graph_core);
  MissionService mission_service(manager.get(), std::move(records->archived),
                                 config->Get("state_dir"));

  std::vector<std::unique_ptr<rpc::RpcServer>> servers;
  const std::string host = config->Get("host");
  const std::vector<std::tuple<std::string, int, grpc::Service*>> plan = {
      {"mission", ports["mission_port"], &mission_service},
      {"simulation", ports["simulation_port"], &sim_service},
      {"mapping", ports["mapping_port"], &map_service},
      {"graph", ports["graph_port"], &graph_service},
      {"prompt", ports["prompt_port"], &prompt_service},
      {"llm_gateway", ports["llm_gateway_port"], &llm_service}};
  for (const auto& [name, port, service] : plan) {
    rpc::ServerOptions options{.name = name,
                               .host = host,
                               .port = port,
                               .metrics_port = servers.empty() ? ports["metrics_port"] : -1};
    absl::StatusOr<std::unique_ptr<rpc::RpcServer>> s =
        rpc::RpcServer::Start(options, {service}, metrics);
    if (!s.ok()) {
      spdlog::critical("{}", std::string(s.status().message()));
      return 2;
    }
    servers.push_back(std::move(*s));
  }
  spdlog::info("helm-all ready: mission {}:{}", host, servers.front()->port());
  const std::string sig = rpc::WaitForTerminationSignal();
  spdlog::info("{} received; shutting down", sig);
  // The missions first, while every service still answers (their reports are kept whole, and
  // their watchers see them end); then the servers.
  if (const int n = manager->StopAll("stopped: the mission service is shutting down", 10000)) {
    spdlog::info("stopped {} running mission(s)", n);
  }
  for (auto& s : servers) s->Shutdown(5000);
  servers.clear();
  manager.reset();  // stops and joins the missions before the cores go
  return 0;
}
