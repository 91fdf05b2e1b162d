// The server bootstrap every service uses: gRPC server on loopback (by default) with server
// reflection, the standard health service, Prometheus metrics (request counts, latencies and
// errors per method, plus the service's own figures) on an HTTP /metrics port, spdlog logging,
// and graceful shutdown on SIGTERM / SIGINT.
#ifndef HELM_COMMON_RPC_SERVER_H_
#define HELM_COMMON_RPC_SERVER_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "grpcpp/grpcpp.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace helm::rpc {

// Per-process metrics: a registry served over HTTP, with the per-RPC families filled by the
// server's interceptor. Thread-safe (prometheus-cpp metrics are).
class Metrics {
 public:
  explicit Metrics(const std::string& service);
  prometheus::Registry& registry() { return *registry_; }
  const std::shared_ptr<prometheus::Registry>& shared_registry() const { return registry_; }
  void RecordRpc(const std::string& method, int code, double seconds);
  const std::string& service() const { return service_; }

 private:
  struct MethodMetrics {
    prometheus::Histogram* latency = nullptr;
    prometheus::Counter* errors = nullptr;
    std::map<int, prometheus::Counter*> requests;  // by status code
  };
  std::string service_;
  std::mutex mu_;  // guards methods_ (the metric objects themselves are thread-safe)
  std::map<std::string, MethodMetrics> methods_;
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>* requests_;
  prometheus::Family<prometheus::Counter>* errors_;
  prometheus::Family<prometheus::Histogram>* latency_;
};

struct ServerOptions {
  std::string name;                // e.g. "simulation" (logs, metrics label)
  std::string host = "127.0.0.1";  // listen address; loopback by default
  int port = 0;                    // 0 = any free port (tests)
  int metrics_port = -1;           // -1 = no metrics HTTP endpoint, 0 = any free port
};

class RpcServer {
 public:
  // Builds and starts the server with `services` (not owned; must outlive the server).
  // UNAVAILABLE naming the address when the port cannot be bound.
  static absl::StatusOr<std::unique_ptr<RpcServer>> Start(
      const ServerOptions& options, const std::vector<grpc::Service*>& services,
      std::shared_ptr<Metrics> metrics);
  ~RpcServer();

  int port() const { return port_; }
  int metrics_port() const { return metrics_port_; }
  std::string address() const;
  // In-process channel (tests, helm-all).
  std::shared_ptr<grpc::Channel> InProcessChannel();
  // Stops accepting calls, lets in-flight calls finish for up to `grace_ms`, then cancels them.
  void Shutdown(int grace_ms = 5000);

 private:
  RpcServer() = default;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  std::shared_ptr<Metrics> metrics_;
  ServerOptions options_;
  int port_ = 0;
  int metrics_port_ = -1;
  bool shut_down_ = false;
};

// Blocks SIGTERM and SIGINT in this thread and the threads it starts later. Call first in main().
void BlockTerminationSignals();
// Waits for SIGTERM or SIGINT (blocked by BlockTerminationSignals) and returns its name.
std::string WaitForTerminationSignal();

// spdlog default logger named after the program; level "trace".."off" (INVALID_ARGUMENT else).
absl::Status InitLogging(const std::string& program, const std::string& level);

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_SERVER_H_
