#include "services/llm_gateway/llm_service.h"

#include "common/rpc/convert.h"
#include "common/rpc/unary.h"

namespace helm {
namespace {

std::vector<ChatTurn> FromProto(const google::protobuf::RepeatedPtrField<v1::ChatMessage>& ms) {
  std::vector<ChatTurn> out;
  for (const v1::ChatMessage& m : ms) out.push_back({m.role(), m.content()});
  return out;
}

}  // namespace

grpc::ServerUnaryReactor* LlmGatewayService::Complete(grpc::CallbackServerContext* ctx,
                                                      const v1::CompleteRequest* req,
                                                      v1::CompleteReply* resp) {
  return rpc::Unary(ctx, "Complete", [&]() -> absl::Status {
    absl::StatusOr<CompleteOutput> out = gateway_->Complete(FromProto(req->messages()));
    if (!out.ok()) return out.status();
    resp->set_text(out->text);
    resp->set_reasoning(out->reasoning);
    resp->set_prompt_tokens(out->prompt_tokens);
    resp->set_completion_tokens(out->completion_tokens);
    resp->set_latency_ms(out->latency_ms);
    resp->set_retries(out->retries);
    resp->set_backend(out->backend);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* LlmGatewayService::Decide(grpc::CallbackServerContext* ctx,
                                                    const v1::DecideRequest* req,
                                                    v1::DecideReply* resp) {
  return rpc::Unary(ctx, "Decide", [&]() -> absl::Status {
    DecideInput in;
    in.messages = FromProto(req->messages());
    for (const v1::Candidate& c : req->candidates()) {
      in.candidates.push_back(
          {rpc::FromProto(c.position()), c.utility(), c.distance_m(), c.visited()});
    }
    in.robot = rpc::FromProto(req->robot());
    in.preference = req->preference();
    absl::StatusOr<DecideOutput> out = gateway_->Decide(in);
    if (!out.ok()) return out.status();
    *resp->mutable_choice() = rpc::ToProto(out->choice);
    resp->set_reasoning(out->reasoning);
    resp->set_raw_answer(out->raw_answer);
    resp->set_fallback(out->fallback);
    resp->set_latency_ms(out->latency_ms);
    resp->set_prompt_tokens(out->prompt_tokens);
    resp->set_completion_tokens(out->completion_tokens);
    resp->set_retries(out->retries);
    resp->set_backend(out->backend);
    return absl::OkStatus();
  });
}

}  // namespace helm
