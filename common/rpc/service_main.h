// The whole lifecycle of a service process, so each main.cc is a few lines: configuration
// (defaults < YAML < HELM_* env < flags), logging, the server (reflection, health, metrics),
// then wait for SIGTERM / SIGINT and shut down gracefully. Startup errors are fatal with a clear
// message and exit status 2.
#ifndef HELM_COMMON_RPC_SERVICE_MAIN_H_
#define HELM_COMMON_RPC_SERVICE_MAIN_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/config.h"
#include "common/rpc/server.h"

namespace helm::rpc {

// A service's objects: the core(s) and adapters, kept alive while the server runs and released
// in reverse order after it stopped (list dependencies before their users).
struct ServiceBundle {
  std::vector<std::shared_ptr<void>> keep_alive;
  std::vector<grpc::Service*> services;
  // Called on SIGTERM/SIGINT before the server stops taking calls (may be empty): e.g. the
  // mission service stops its missions, so that their watchers see them end.
  std::function<void()> before_shutdown;
};

struct ServiceDefinition {
  std::string name;      // "simulation"
  int default_port = 0;  // 50052
  int default_metrics_port = -1;
  std::map<std::string, std::string> defaults;  // the service's own keys
  std::function<absl::StatusOr<ServiceBundle>(const Config&, Metrics&)> build;
};

// The keys every service has: host, port, metrics_port, log_level.
std::map<std::string, std::string> CommonDefaults(const ServiceDefinition& def);

int RunServiceMain(const ServiceDefinition& def, int argc, char** argv);

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_SERVICE_MAIN_H_
