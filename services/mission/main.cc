// helm-mission: the orchestrator over gRPC (default port 50051); it reaches the other services at
// the configured addresses. With state_dir set, missions are kept on disk (their progress while
// they run, the report when they end) and served again after a restart.
#include "common/rpc/service_main.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_archive.h"
#include "services/mission/mission_metrics.h"
#include "services/mission/mission_service.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"mission",
                                   50051,
                                   9101,
                                   {{"simulation_address", "127.0.0.1:50052"},
                                    {"mapping_address", "127.0.0.1:50053"},
                                    {"graph_address", "127.0.0.1:50054"},
                                    {"prompt_address", "127.0.0.1:50055"},
                                    {"llm_gateway_address", "127.0.0.1:50056"},
                                    {"deadline_ms", "10000"},
                                    {"llm_deadline_ms", "600000"},
                                    {"llm_compile_deadline_ms", "60000"},
                                    {"retry_ms", "1000"},
                                    {"state_dir", ""},
                                    {"max_running_missions", "64"},
                                    {"max_finished_kept", "200"},
                                    {"max_records", "1000"}},
                                   nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics& metrics) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<int> deadline = config.GetInt("deadline_ms", 10, 600000);
    if (!deadline.ok()) return deadline.status();
    absl::StatusOr<int> retry = config.GetInt("retry_ms", 10, 600000);
    if (!retry.ok()) return retry.status();
    absl::StatusOr<int> max_running = config.GetInt("max_running_missions", 1, 4096);
    if (!max_running.ok()) return max_running.status();
    absl::StatusOr<int> max_kept = config.GetInt("max_finished_kept", -1, 1000000);
    if (!max_kept.ok()) return max_kept.status();
    absl::StatusOr<int> max_records = config.GetInt("max_records", -1, 100000000);
    if (!max_records.ok()) return max_records.status();
    absl::StatusOr<helm::MissionRecords> records =
        helm::OpenMissionRecords(config.Get("state_dir"), *max_records);
    if (!records.ok()) return records.status();
    std::shared_ptr<helm::ReportRecorder> sink = records->recorder;
    std::vector<helm::v1::MissionReport> archived = std::move(records->archived);
    const int first = records->first_mission_number;
    auto channel = [&](const char* key) {
      return grpc::CreateChannel(config.Get(key), grpc::InsecureChannelCredentials());
    };
    std::shared_ptr<helm::SimulationPort> sim =
        helm::GrpcSimulation(channel("simulation_address"), *deadline);
    std::shared_ptr<helm::MappingPort> map =
        helm::GrpcMapping(channel("mapping_address"), *deadline);
    std::shared_ptr<helm::GraphPort> graph = helm::GrpcGraph(channel("graph_address"), *deadline);
    std::shared_ptr<helm::PromptPort> prompt =
        helm::GrpcPrompt(channel("prompt_address"), *deadline);
    // A Decide holds the gateway's own timeouts and retries: it gets a deadline of its own.
    absl::StatusOr<int> llm_deadline = config.GetInt("llm_deadline_ms", 10, 3600000);
    if (!llm_deadline.ok()) return llm_deadline.status();
    // A preference compile answers a person waiting on SetPreference / StartMission.
    absl::StatusOr<int> compile_deadline = config.GetInt("llm_compile_deadline_ms", 10, 3600000);
    if (!compile_deadline.ok()) return compile_deadline.status();
    std::shared_ptr<helm::LlmPort> llm =
        helm::GrpcLlm(channel("llm_gateway_address"), *llm_deadline, *compile_deadline);
    auto record = helm::MissionMetrics(metrics.registry());
    auto manager = std::make_shared<helm::MissionManager>(
        helm::MissionPorts{sim.get(), map.get(), graph.get(), prompt.get(), llm.get()},
        helm::MissionManagerOptions{
            .retry_ms = *retry,
            .on_event =
                [record, sink](const std::string& id, const helm::MissionEvent& e) {
                  record(id, e);
                  sink->OnEvent(id, e);
                },
            .first_mission_number = first,
            .max_running = *max_running,
            .max_finished_kept = *max_kept,
            .max_summaries = config.Get("state_dir").empty() ? *max_records : -1,
            .reserve_number = [sink](int number) { return sink->ReserveNumber(number); }});
    sink->set_manager(manager.get());
    auto service = std::make_shared<helm::MissionService>(manager.get(), std::move(archived),
                                                          config.Get("state_dir"));
    // Released in reverse: service, manager (joins missions), sink, then the ports.
    helm::rpc::ServiceBundle bundle{{sim, map, graph, prompt, llm, sink, manager, service},
                                    {service.get()}};
    bundle.before_shutdown = [m = manager.get()] {  // called while the bundle holds it
      const int n = m->StopAll("stopped: the mission service is shutting down", 10000);
      if (n > 0) spdlog::info("stopped {} running mission(s)", n);
    };
    return bundle;
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
