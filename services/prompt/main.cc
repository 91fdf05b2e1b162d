// helm-prompt: the paper's prompt templates over gRPC (default port 50055).
#include "common/rpc/service_main.h"
#include "services/prompt/prompt_service.h"

int main(int argc, char** argv) {
  helm::rpc::ServiceDefinition def{
      "prompt",
      50055,
      9105,
      {{"template_dir", "services/prompt/templates"}, {"token_budget", "3000"}},
      nullptr};
  def.build = [](const helm::Config& config,
                 helm::rpc::Metrics&) -> absl::StatusOr<helm::rpc::ServiceBundle> {
    absl::StatusOr<int> budget = config.GetInt("token_budget", 100, 1000000);
    if (!budget.ok()) return budget.status();
    absl::StatusOr<helm::PromptComposer> composer =
        helm::PromptComposer::FromDirectory(config.Get("template_dir"), *budget);
    if (!composer.ok()) return composer.status();
    auto core = std::make_shared<helm::PromptComposer>(std::move(*composer));
    auto service = std::make_shared<helm::PromptService>(core.get());
    return helm::rpc::ServiceBundle{{core, service}, {service.get()}};
  };
  return helm::rpc::RunServiceMain(def, argc, argv);
}
