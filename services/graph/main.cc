// helm-graph: viewpoint graphs, planners, shortest paths and sparse graphs over gRPC
// (default port 50054).
#include "common/rpc/service_main.h"
#include "services/graph/graph_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"graph", 50054, 9104, {}, nullptr};
  def.build = [](const helm::Config&,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    auto core = std::make_shared<helm::GraphCore>();
    auto service = std::make_shared<helm::GraphService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
