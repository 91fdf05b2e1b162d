#include "common/rpc/service_main.h"

#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "spdlog/spdlog.h"

namespace helm::rpc {

std::map<std::string, std::string> CommonDefaults(const ServiceDefinition& def) {
  std::map<std::string, std::string> d = def.defaults;
  d["host"] = "127.0.0.1";
  d["port"] = std::to_string(def.default_port);
  d["metrics_port"] = std::to_string(def.default_metrics_port);
  d["log_level"] = "info";
  return d;
}

int RunServiceMain(const ServiceDefinition& def, int argc, char** argv) {
  BlockTerminationSignals();
  // The binary's name: "helm-llm-gateway" for the service "llm_gateway".
  const std::string program = absl::StrCat("helm-", absl::StrReplaceAll(def.name, {{"_", "-"}}));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << "usage: " << program
                << " [--config FILE] [--key=value ...]\nkeys (env HELM_KEY):";
      for (const auto& [k, v] : CommonDefaults(def))
        std::cout << "\n  " << k << " (default '" << v << "')";
      std::cout << "\n";
      return 0;
    }
  }
  absl::StatusOr<Config> config = Config::Load(def.name, CommonDefaults(def), argc, argv);
  if (!config.ok()) {
    std::cerr << program << ": " << config.status().message() << "\n";
    return 2;
  }
  if (absl::Status s = InitLogging(program, config->Get("log_level")); !s.ok()) {
    std::cerr << program << ": " << s.message() << "\n";
    return 2;
  }
  absl::StatusOr<int> port = config->GetInt("port", 0, 65535);
  absl::StatusOr<int> metrics_port = config->GetInt("metrics_port", -1, 65535);
  if (!port.ok() || !metrics_port.ok()) {
    spdlog::critical("{}",
                     std::string((!port.ok() ? port.status() : metrics_port.status()).message()));
    return 2;
  }
  spdlog::info("configuration:\n{}", config->Dump());
  auto metrics = std::make_shared<Metrics>(def.name);
  absl::StatusOr<ServiceBundle> bundle = def.build(*config, *metrics);
  if (!bundle.ok()) {
    spdlog::critical("{}", std::string(bundle.status().message()));
    return 2;
  }
  ServerOptions options;
  options.name = def.name;
  options.host = config->Get("host");
  options.port = *port;
  options.metrics_port = *metrics_port;
  absl::StatusOr<std::unique_ptr<RpcServer>> server =
      RpcServer::Start(options, bundle->services, metrics);
  if (!server.ok()) {
    spdlog::critical("{}", std::string(server.status().message()));
    return 2;
  }
  const std::string sig = WaitForTerminationSignal();
  spdlog::info("{} received; draining in-flight calls", sig);
  if (bundle->before_shutdown) bundle->before_shutdown();
  (*server)->Shutdown(5000);
  server->reset();
  // Release the service objects last-created first (adapters before cores before ports).
  while (!bundle->keep_alive.empty()) bundle->keep_alive.pop_back();
  return 0;
}

}  // namespace helm::rpc
