#include "common/rpc/server.h"

#include <chrono>
#include <csignal>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"
#include "grpcpp/impl/server_initializer.h"
#include "grpcpp/support/server_interceptor.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

namespace helm::rpc {
namespace {

// Records every RPC's method, status code and latency.
class MetricsInterceptor final : public grpc::experimental::Interceptor {
 public:
  MetricsInterceptor(std::string method, std::shared_ptr<Metrics> metrics)
      : method_(std::move(method)),
        metrics_(std::move(metrics)),
        start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      metrics_->RecordRpc(method_, status.error_code(), s);
    }
    methods->Proceed();
  }

 private:
  std::string method_;
  std::shared_ptr<Metrics> metrics_;
  std::chrono::steady_clock::time_point start_;
};

class MetricsInterceptorFactory final
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit MetricsInterceptorFactory(std::shared_ptr<Metrics> metrics)
      : metrics_(std::move(metrics)) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new MetricsInterceptor(info->method(), metrics_);
  }

 private:
  std::shared_ptr<Metrics> metrics_;
};

// Reads the names of the services the built server holds (the only public way to them), so the
// health service can answer for each by name — a probe naming its service (Kubernetes' grpc probe
// with `service:`, grpc_health_probe -service) gets SERVING rather than NOT_FOUND.
class ServiceNamesPlugin final : public grpc::ServerBuilderPlugin {
 public:
  explicit ServiceNamesPlugin(std::shared_ptr<std::vector<std::string>> names)
      : names_(std::move(names)) {}
  std::string name() override { return "helm_service_names"; }
  void InitServer(grpc::ServerInitializer*) override {}
  void Finish(grpc::ServerInitializer* si) override {
    if (const std::vector<std::string>* list = si->GetServiceList()) *names_ = *list;
  }
  void ChangeArguments(const std::string&, void*) override {}

 private:
  std::shared_ptr<std::vector<std::string>> names_;
};

class ServiceNamesOption final : public grpc::ServerBuilderOption {
 public:
  explicit ServiceNamesOption(std::shared_ptr<std::vector<std::string>> names)
      : names_(std::move(names)) {}
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->push_back(std::make_unique<ServiceNamesPlugin>(names_));
  }

 private:
  std::shared_ptr<std::vector<std::string>> names_;
};

}  // namespace

Metrics::Metrics(const std::string& service)
    : service_(service), registry_(std::make_shared<prometheus::Registry>()) {
  requests_ = &prometheus::BuildCounter()
                   .Name("helm_rpc_requests_total")
                   .Help("RPCs handled, by method and status code")
                   .Register(*registry_);
  errors_ = &prometheus::BuildCounter()
                 .Name("helm_rpc_errors_total")
                 .Help("RPCs that ended with a non-OK status, by method")
                 .Register(*registry_);
  latency_ = &prometheus::BuildHistogram()
                  .Name("helm_rpc_latency_seconds")
                  .Help("RPC handling time, seconds, by method")
                  .Register(*registry_);
}

void Metrics::RecordRpc(const std::string& method, int code, double seconds) {
  static const prometheus::Histogram::BucketBoundaries kBuckets = {
      0.0001, 0.0005, 0.001, 0.005, 0.01, 0.05, 0.1, 0.5, 1, 5};
  prometheus::Histogram* latency;
  prometheus::Counter* requests;
  prometheus::Counter* errors = nullptr;
  {
    // Family::Add hashes the labels on every call; the per-method metrics are looked up once.
    std::lock_guard<std::mutex> lock(mu_);
    MethodMetrics& m = methods_[method];
    if (m.latency == nullptr) {
      m.latency = &latency_->Add({{"service", service_}, {"method", method}}, kBuckets);
      m.errors = &errors_->Add({{"service", service_}, {"method", method}});
    }
    prometheus::Counter*& r = m.requests[code];
    if (r == nullptr) {
      r = &requests_->Add(
          {{"service", service_}, {"method", method}, {"code", std::to_string(code)}});
    }
    latency = m.latency;
    requests = r;
    if (code != 0) errors = m.errors;
  }
  requests->Increment();
  if (errors) errors->Increment();
  latency->Observe(seconds);
}

absl::StatusOr<std::unique_ptr<RpcServer>> RpcServer::Start(
    const ServerOptions& options, const std::vector<grpc::Service*>& services,
    std::shared_ptr<Metrics> metrics) {
  std::unique_ptr<RpcServer> s(new RpcServer());
  s->options_ = options;
  s->metrics_ = metrics;
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  const std::string address = absl::StrCat(options.host, ":", options.port);
  builder.AddListeningPort(address, grpc::InsecureServerCredentials(), &s->port_);
  // gRPC binds with SO_REUSEPORT by default: a second server on a port in use would start and
  // share the connections (two mission services handing out the same ids). One owner per port.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  for (grpc::Service* service : services) builder.RegisterService(service);
  auto names = std::make_shared<std::vector<std::string>>();
  builder.SetOption(std::make_unique<ServiceNamesOption>(names));
  if (metrics) {
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> f;
    f.push_back(std::make_unique<MetricsInterceptorFactory>(metrics));
    builder.experimental().SetInterceptorCreators(std::move(f));
  }
  s->server_ = builder.BuildAndStart();
  if (!s->server_ || s->port_ == 0) {
    return absl::UnavailableError(absl::StrCat(options.name, ": cannot listen on ", address,
                                               " (in use, or not an address of this machine)"));
  }
  if (metrics && options.metrics_port >= 0) {
    const std::string metrics_address = absl::StrCat(options.host, ":", options.metrics_port);
    try {
      s->exposer_ = std::make_unique<prometheus::Exposer>(metrics_address);
    } catch (const std::exception& e) {
      s->server_->Shutdown();
      return absl::UnavailableError(absl::StrCat(options.name, ": cannot serve metrics on ",
                                                 metrics_address, ": ", e.what()));
    }
    s->exposer_->RegisterCollectable(metrics->shared_registry());
    const std::vector<int> ports = s->exposer_->GetListeningPorts();
    s->metrics_port_ = ports.empty() ? options.metrics_port : ports.front();
  }
  // "" (the whole server) and each service by its full name, e.g. helm.mission.v1.MissionService.
  grpc::HealthCheckServiceInterface* health = s->server_->GetHealthCheckService();
  for (const std::string& name : *names) health->SetServingStatus(name, true);
  health->SetServingStatus(true);
  spdlog::info("{} listening on {}:{} (metrics: {})", options.name, options.host, s->port_,
               s->metrics_port_ >= 0
                   ? absl::StrCat("http://", options.host, ":", s->metrics_port_, "/metrics")
                   : std::string("off"));
  return s;
}

RpcServer::~RpcServer() { Shutdown(0); }

std::string RpcServer::address() const { return absl::StrCat(options_.host, ":", port_); }

std::shared_ptr<grpc::Channel> RpcServer::InProcessChannel() {
  return server_->InProcessChannel(grpc::ChannelArguments());
}

void RpcServer::Shutdown(int grace_ms) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  server_->GetHealthCheckService()->SetServingStatus(false);
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(grace_ms));
  server_->Wait();
  exposer_.reset();
  spdlog::info("{} stopped", options_.name);
}

void BlockTerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

std::string WaitForTerminationSignal() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  int sig = 0;
  sigwait(&set, &sig);
  return sig == SIGTERM ? "SIGTERM" : "SIGINT";
}

absl::Status InitLogging(const std::string& program, const std::string& level) {
  const spdlog::level::level_enum lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    return absl::InvalidArgumentError(absl::StrCat(
        "log_level must be one of trace, debug, info, warn, error, critical, off; got '", level,
        "'"));
  }
  auto logger = spdlog::stderr_color_mt(program);
  spdlog::set_default_logger(logger);
  spdlog::set_level(lvl);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%n] %v");
  return absl::OkStatus();
}

}  // namespace helm::rpc
