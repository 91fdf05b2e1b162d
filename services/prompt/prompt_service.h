// gRPC adapter of the prompt composer (helm.v1.PromptService), and the conversions a client of
// it (the mission's gRPC port) shares with it.
#ifndef HELM_SERVICES_PROMPT_PROMPT_SERVICE_H_
#define HELM_SERVICES_PROMPT_PROMPT_SERVICE_H_

#include "helm/v1/prompt.grpc.pb.h"
#include "services/prompt/prompt_core.h"

namespace helm {

class PromptService final : public v1::PromptService::CallbackService {
 public:
  explicit PromptService(const PromptComposer* composer) : composer_(composer) {}  // not owned

  grpc::ServerUnaryReactor* Compose(grpc::CallbackServerContext* ctx, const v1::ComposeRequest* req,
                                    v1::ComposeReply* resp) override;

 private:
  const PromptComposer* composer_;
};

void ToProto(const PromptInput& in, v1::ComposeRequest* out);
// INVALID_ARGUMENT naming the field for malformed preference regions.
absl::StatusOr<PromptInput> FromProto(const v1::ComposeRequest& req);
void ToProto(const ComposedPrompt& p, v1::ComposeReply* out);
ComposedPrompt FromProto(const v1::ComposeReply& reply);

}  // namespace helm

#endif  // HELM_SERVICES_PROMPT_PROMPT_SERVICE_H_
