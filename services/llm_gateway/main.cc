// helm-llm-gateway: decisions and completions over gRPC (default port 50056); the offline
// "local" reasoner is the default backend, "openai" reaches any OpenAI-compatible endpoint.
#include "common/rpc/service_main.h"
#include "services/llm_gateway/llm_service.h"
#include "spdlog/spdlog.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{"llm_gateway", 50056, 9106, helm::GatewayConfigDefaults(""),
                                   nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics& metrics) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<helm::LlmGatewayOptions> options = helm::GatewayOptionsFromConfig(config, "");
    if (!options.ok()) return options.status();
    absl::StatusOr<helm::LlmGateway> gateway = helm::LlmGateway::Create(*options);
    if (!gateway.ok()) return gateway.status();
    if (gateway->backend() == "openai") {
      spdlog::info("backend openai: {} model {} (API key {})", options->openai.base_url,
                   options->openai.model, options->openai.api_key.empty() ? "not set" : "set");
    }
    auto core = std::make_shared<helm::LlmGateway>(std::move(*gateway));
    auto figures = std::make_shared<helm::LlmMetrics>(metrics.registry());
    auto service = std::make_shared<helm::LlmGatewayService>(core.get(), figures.get());
    return helm::rpc::ServiceBundle{{core, figures, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
