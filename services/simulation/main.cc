// helm-simulation: worlds, the robot model and the LiDAR over gRPC (default port 50052).
#include "common/rpc/service_main.h"
#include "common/session_map.h"
#include "services/simulation/simulation_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"simulation", 50052, 9102, helm::SessionLimitDefaults(),
                                   nullptr};
  def.defaults.insert({{"maps_dir", ""}, {"maps_only", "false"}});
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<helm::SimulationOptions> options = helm::SimulationOptionsFrom(config);
    if (!options.ok()) return options.status();
    absl::StatusOr<helm::SessionLimits> limits = helm::SessionLimitsFrom(config);
    if (!limits.ok()) return limits.status();
    auto core = std::make_shared<helm::SimulationCore>(*std::move(options));
    core->SetSessionLimits(*limits);
    auto service = std::make_shared<helm::SimulationService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
