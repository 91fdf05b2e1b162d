// helm-mapping: belief maps per session over gRPC (default port 50053).
#include "common/rpc/service_main.h"
#include "services/mapping/mapping_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"mapping", 50053, 9103, {}, nullptr};
  def.build = [](const helm::Config&,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    auto core = std::make_shared<helm::MappingCore>();
    auto service = std::make_shared<helm::MappingService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
