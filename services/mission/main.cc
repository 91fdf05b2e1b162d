// helm-mission: the orchestrator over gRPC (default port 50051); it reaches the other services at
// the configured addresses.
#include "common/rpc/service_main.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_metrics.h"
#include "services/mission/mission_service.h"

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
                                    {"retry_ms", "1000"}},
                                   nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics& metrics) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<int> deadline = config.GetInt("deadline_ms", 10, 600000);
    if (!deadline.ok()) return deadline.status();
    absl::StatusOr<int> retry = config.GetInt("retry_ms", 10, 600000);
    if (!retry.ok()) return retry.status();
    auto channel = [&](const char* key) {
      return grpc::CreateChannel(config.Get(key), grpc::InsecureChannelCredentials());
    };
    std::shared_ptr<helm::SimulationPort> sim =
        helm::GrpcSimulation(channel("simulation_address"), *deadline);
    std::shared_ptr<helm::MappingPort> map =
        helm::GrpcMapping(channel("mapping_address"), *deadline);
    std::shared_ptr<helm::GraphPort> graph = helm::GrpcGraph(channel("graph_address"), *deadline);
    auto manager = std::make_shared<helm::MissionManager>(
        helm::MissionPorts{sim.get(), map.get(), graph.get()},
        helm::MissionManagerOptions{.retry_ms = *retry,
                                    .on_event = helm::MissionMetrics(metrics.registry())});
    auto service = std::make_shared<helm::MissionService>(manager.get());
    // Destruction runs in reverse: service, manager (joins missions), then the ports.
    return helm::rpc::ServiceBundle{{sim, map, graph, manager, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
