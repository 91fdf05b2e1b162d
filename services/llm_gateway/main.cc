// helm-llm-gateway: decisions and completions over gRPC (default port 50056); the offline
// "local" reasoner is the default backend.
#include "common/rpc/service_main.h"
#include "services/llm_gateway/llm_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{
      "llm_gateway", 50056, 9106, {{"backend", "local"}, {"base_url", ""}, {"model", ""}}, nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<helm::LlmGateway> gateway = helm::LlmGateway::Create(config.Get("backend"));
    if (!gateway.ok()) return gateway.status();
    auto core = std::make_shared<helm::LlmGateway>(std::move(*gateway));
    auto service = std::make_shared<helm::LlmGatewayService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
