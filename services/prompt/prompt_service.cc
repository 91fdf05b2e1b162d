#include "services/prompt/prompt_service.h"

#include "common/rpc/convert.h"
#include "common/rpc/unary.h"

namespace helm {

grpc::ServerUnaryReactor* PromptService::Compose(grpc::CallbackServerContext* ctx,
                                                 const v1::ComposeRequest* req,
                                                 v1::ComposeReply* resp) {
  return rpc::Unary(ctx, "Compose", [&]() -> absl::Status {
    if (!req->has_robot()) return absl::InvalidArgumentError("robot: required");
    PromptInput in;
    in.robot = rpc::FromProto(req->robot());
    for (const v1::GraphNode& n : req->nodes()) {
      in.nodes.push_back({n.id(), rpc::FromProto(n.position()), n.utility(), n.visited()});
    }
    for (const v1::GraphEdge& e : req->edges()) in.edges.push_back({e.a(), e.b(), e.length_m()});
    in.preference = req->preference();
    for (const v1::Point2& p : req->path_history()) in.path_history.push_back(rpc::FromProto(p));
    in.explored_ratio = req->explored_ratio();
    in.step = req->step();
    in.token_budget = req->token_budget();
    absl::StatusOr<ComposedPrompt> out = composer_->Compose(in);
    if (!out.ok()) return out.status();
    for (const ChatTurn& m : out->messages) {
      v1::ChatMessage* msg = resp->add_messages();
      msg->set_role(m.role);
      msg->set_content(m.content);
    }
    for (const PromptCandidate& c : out->candidates) {
      v1::Candidate* cand = resp->add_candidates();
      *cand->mutable_position() = rpc::ToProto(c.position);
      cand->set_utility(c.utility);
      cand->set_distance_m(c.distance_m);
      cand->set_visited(c.visited);
    }
    resp->set_token_estimate(out->token_estimate);
    resp->set_trimmed(out->trimmed);
    return absl::OkStatus();
  });
}

}  // namespace helm
