// helm-mapping: belief maps per session over gRPC (default port 50053).
#include "common/rpc/service_main.h"
#include "common/session_map.h"
#include "services/mapping/mapping_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"mapping", 50053, 9103, helm::SessionLimitDefaults(), nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<helm::SessionLimits> limits = helm::SessionLimitsFrom(config);
    if (!limits.ok()) return limits.status();
    auto core = std::make_shared<helm::MappingCore>();
    core->SetSessionLimits(*limits);
    auto service = std::make_shared<helm::MappingService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
