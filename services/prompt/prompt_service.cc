#include "services/prompt/prompt_service.h"

#include "common/rpc/convert.h"
#include "common/rpc/unary.h"
#include "services/preference/preference_proto.h"
#include "services/prompt/prompt_proto.h"

namespace helm {

void ToProto(const PromptInput& in, v1::ComposeRequest* out) {
  *out->mutable_robot() = rpc::ToProto(in.robot);
  for (const PromptNode& n : in.nodes) ToProto(n, out->add_nodes());
  for (const PromptEdge& e : in.edges) {
    v1::GraphEdge* p = out->add_edges();
    p->set_a(e.a);
    p->set_b(e.b);
    p->set_length_m(e.length_m);
  }
  out->set_preference(in.preference);
  if (in.preference_regions) ToProto(*in.preference_regions, out->mutable_preference_regions());
  for (const Point2& p : in.path_history) *out->add_path_history() = rpc::ToProto(p);
  out->set_explored_ratio(in.explored_ratio);
  out->set_step(in.step);
  out->set_token_budget(in.token_budget);
}

absl::StatusOr<PromptInput> FromProto(const v1::ComposeRequest& req) {
  PromptInput in;
  if (absl::Status s = ReadRobotAndNodes(req.robot(), req.nodes(), &in.robot, &in.nodes); !s.ok()) {
    return s;
  }
  for (const v1::GraphEdge& e : req.edges()) in.edges.push_back({e.a(), e.b(), e.length_m()});
  in.preference = req.preference();
  if (absl::Status s = ReadPreferenceRegions(req.has_preference_regions(), req.preference_regions(),
                                             in.preference, &in.preference_regions);
      !s.ok()) {
    return s;
  }
  for (const v1::Point2& p : req.path_history()) in.path_history.push_back(rpc::FromProto(p));
  in.explored_ratio = req.explored_ratio();
  in.step = req.step();
  in.token_budget = req.token_budget();
  // What goes into the prompt must be what a mission can have: finite positions, a ratio.
  if (absl::Status s = rpc::CheckPoints(
          in.path_history, [](const Point2& p) { return p; }, "path_history");
      !s.ok()) {
    return s;
  }
  if (!(in.explored_ratio >= 0 && in.explored_ratio <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("explored_ratio: ", in.explored_ratio, " must be in 0..1"));
  }
  if (in.step < 0) {
    return absl::InvalidArgumentError(absl::StrCat("step: ", in.step, " must not be negative"));
  }
  return in;
}

void ToProto(const ComposedPrompt& p, v1::ComposeReply* out) {
  for (const ChatTurn& m : p.messages) ToProto(m, out->add_messages());
  for (const PromptCandidate& c : p.candidates) ToProto(c, out->add_candidates());
  out->set_token_estimate(p.token_estimate);
  out->set_trimmed(p.trimmed);
}

ComposedPrompt FromProto(const v1::ComposeReply& reply) {
  ComposedPrompt p;
  for (const v1::ChatMessage& m : reply.messages()) p.messages.push_back(FromProto(m));
  for (const v1::Candidate& c : reply.candidates()) p.candidates.push_back(FromProto(c));
  p.token_estimate = reply.token_estimate();
  p.trimmed = reply.trimmed();
  return p;
}

grpc::ServerUnaryReactor* PromptService::Compose(grpc::CallbackServerContext* ctx,
                                                 const v1::ComposeRequest* req,
                                                 v1::ComposeReply* resp) {
  return rpc::Unary(ctx, "Compose", [&]() -> absl::Status {
    if (!req->has_robot()) return absl::InvalidArgumentError("robot: required");
    absl::StatusOr<PromptInput> in = FromProto(*req);
    if (!in.ok()) return in.status();
    absl::StatusOr<ComposedPrompt> out = composer_->Compose(*in);
    if (!out.ok()) return out.status();
    ToProto(*out, resp);
    return absl::OkStatus();
  });
}

}  // namespace helm
