// gRPC adapter of the LLM gateway (helm.v1.LlmGatewayService), and the conversions a client of it
// (the mission's gRPC port) shares with it.
#ifndef HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_
#define HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_

#include <map>
#include <string>

#include "common/config.h"
#include "common/rpc/blocking_pool.h"
#include "helm/v1/llm_gateway.grpc.pb.h"
#include "prometheus/counter.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"
#include "services/llm_gateway/llm_core.h"

namespace helm {

// Prometheus figures of the gateway's decisions and completions.
class LlmMetrics {
 public:
  explicit LlmMetrics(prometheus::Registry& registry);
  void Record(const char* rpc, const std::string& backend, int calls, int retries, bool fallback,
              int prompt_tokens, int completion_tokens, double latency_ms);

 private:
  prometheus::Family<prometheus::Counter>& calls_;
  prometheus::Family<prometheus::Counter>& retries_;
  prometheus::Family<prometheus::Counter>& fallbacks_;
  prometheus::Family<prometheus::Counter>& tokens_;
  prometheus::Family<prometheus::Histogram>& latency_;
};

class LlmGatewayService final : public v1::LlmGatewayService::CallbackService {
 public:
  // Not owned; `metrics` may be null.
  explicit LlmGatewayService(const LlmGateway* gateway, LlmMetrics* metrics = nullptr)
      : gateway_(gateway), metrics_(metrics) {}

  grpc::ServerUnaryReactor* Complete(grpc::CallbackServerContext* ctx,
                                     const v1::CompleteRequest* req,
                                     v1::CompleteReply* resp) override;
  grpc::ServerUnaryReactor* Decide(grpc::CallbackServerContext* ctx, const v1::DecideRequest* req,
                                   v1::DecideReply* resp) override;
  grpc::ServerUnaryReactor* CompilePreference(grpc::CallbackServerContext* ctx,
                                              const v1::CompilePreferenceRequest* req,
                                              v1::CompilePreferenceReply* resp) override;

 private:
  const LlmGateway* gateway_;
  LlmMetrics* metrics_;
  // Every call may wait for a model (up to its timeouts and retries): they run here, so that slow
  // models never hold gRPC's callback threads (health checks, and the other calls, answer at once).
  rpc::BlockingPool blocking_{"llm_gateway", 16, 256};
};

// The gateway's configuration keys, each `prefix` + name: backend, base_url, model, temperature,
// max_tokens, timeout_ms, retries, backoff_ms, response_format; and, whatever the prefix,
// llm_api_key (so its environment variable is HELM_LLM_API_KEY) and llm_api_key_file (a file
// holding the key). Both key values are redacted in configuration dumps and never logged.
std::map<std::string, std::string> GatewayConfigDefaults(const std::string& prefix);
// INVALID_ARGUMENT naming the key for a bad value or an unreadable key file.
absl::StatusOr<LlmGatewayOptions> GatewayOptionsFromConfig(const Config& config,
                                                           const std::string& prefix);

void ToProto(const DecideInput& in, v1::DecideRequest* out);
// INVALID_ARGUMENT naming the field for malformed preference regions.
absl::StatusOr<DecideInput> FromProto(const v1::DecideRequest& req);
void ToProto(const DecideOutput& d, v1::DecideReply* out);
DecideOutput FromProto(const v1::DecideReply& reply);
void ToProto(const PreferenceCompileOutput& c, v1::CompilePreferenceReply* out);
// INVALID_ARGUMENT if the structured form cannot be read (see FromProto of StructuredPreference).
absl::StatusOr<PreferenceCompileOutput> FromProto(const v1::CompilePreferenceReply& reply);

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_
