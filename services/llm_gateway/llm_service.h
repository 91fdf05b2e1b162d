// gRPC adapter of the LLM gateway (helm.v1.LlmGatewayService).
#ifndef HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_
#define HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_

#include "helm/v1/llm_gateway.grpc.pb.h"
#include "services/llm_gateway/llm_core.h"

namespace helm {

class LlmGatewayService final : public v1::LlmGatewayService::CallbackService {
 public:
  explicit LlmGatewayService(const LlmGateway* gateway) : gateway_(gateway) {}  // not owned
  grpc::ServerUnaryReactor* Complete(grpc::CallbackServerContext* ctx,
                                     const v1::CompleteRequest* req,
                                     v1::CompleteReply* resp) override;
  grpc::ServerUnaryReactor* Decide(grpc::CallbackServerContext* ctx, const v1::DecideRequest* req,
                                   v1::DecideReply* resp) override;

 private:
  const LlmGateway* gateway_;
};

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_LLM_SERVICE_H_
