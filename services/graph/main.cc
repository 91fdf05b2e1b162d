// helm-graph: viewpoint graphs, planners, shortest paths and sparse graphs over gRPC
// (default port 50054).
#include "common/rpc/service_main.h"
#include "common/session_map.h"
#include "services/graph/graph_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"graph", 50054, 9104, helm::SessionLimitDefaults(), nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<helm::SessionLimits> limits = helm::SessionLimitsFrom(config);
    if (!limits.ok()) return limits.status();
    auto core = std::make_shared<helm::GraphCore>();
    core->SetSessionLimits(*limits);
    auto service = std::make_shared<helm::GraphService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
