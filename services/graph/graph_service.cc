#include "services/graph/graph_service.h"

#include <optional>

#include "common/rpc/convert.h"
#include "common/rpc/unary.h"
#include "services/preference/preference_proto.h"

namespace helm {

using rpc::BlockingUnary;

grpc::ServerUnaryReactor* GraphService::CreateGraph(grpc::CallbackServerContext* ctx,
                                                    const v1::CreateGraphRequest* req,
                                                    v1::GraphInfo* resp) {
  return BlockingUnary(ctx, "CreateGraph", &blocking_, [this, req, resp]() -> absl::Status {
    std::optional<Grid> gt;
    if (req->has_ground_truth()) {
      absl::StatusOr<Grid> g = rpc::FromProto(req->ground_truth(), "ground_truth");
      if (!g.ok()) return g.status();
      gt = std::move(*g);
    }
    const std::string planner = req->planner().empty() ? "tare_local" : req->planner();
    std::optional<StructuredPreference> structured;
    if (absl::Status s = ReadOptionalPreference(req->has_structured(), req->structured(),
                                                "structured", &structured);
        !s.ok()) {
      return s;
    }
    if (absl::Status s = core_->CreateGraph(req->session_id(), planner, req->seed(), std::move(gt),
                                            req->preference(), structured ? &*structured : nullptr);
        !s.ok()) {
      return s;
    }
    resp->set_session_id(req->session_id());
    resp->set_planner(planner);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::Update(grpc::CallbackServerContext* ctx,
                                               const v1::UpdateRequest* req,
                                               v1::UpdateReply* resp) {
  return BlockingUnary(ctx, "Update", &blocking_, [this, req, resp]() -> absl::Status {
    if (!req->has_robot()) return absl::InvalidArgumentError("robot: required");
    if (absl::Status s = rpc::CheckPoint(rpc::FromProto(req->robot()), "robot"); !s.ok()) return s;
    if (req->has_belief() == req->has_delta()) {
      return absl::InvalidArgumentError("belief, delta: give exactly one of them");
    }
    absl::StatusOr<GraphUpdate> u;
    if (req->has_belief()) {
      absl::StatusOr<Grid> belief = rpc::FromProto(req->belief(), "belief");
      if (!belief.ok()) return belief.status();
      u = core_->Update(req->session_id(), std::move(*belief), rpc::FromProto(req->robot()),
                        req->plan(), req->count_global_frontiers(), req->sequence());
    } else {
      BeliefDelta delta;
      delta.index.assign(req->delta().cell_index().begin(), req->delta().cell_index().end());
      delta.value.assign(req->delta().values().begin(), req->delta().values().end());
      if (absl::Status s = CheckCellValues(delta.value.data(), delta.value.size(), "delta.values");
          !s.ok()) {
        return s;
      }
      u = core_->UpdateDelta(req->session_id(), delta, rpc::FromProto(req->robot()), req->plan(),
                             req->count_global_frontiers(), req->sequence());
    }
    if (!u.ok()) return u.status();
    v1::GraphTotals* t = resp->mutable_totals();
    t->set_nodes(u->totals.nodes);
    t->set_edges(u->totals.edges);
    t->set_utility_sum(u->totals.utility_sum);
    t->set_utility_nodes(u->totals.utility_nodes);
    t->set_max_utility(u->totals.max_utility);
    resp->set_robot_node(u->robot_node);
    resp->set_window_x0(u->window_x0);
    resp->set_window_y0(u->window_y0);
    resp->set_window_width(u->window_width);
    resp->set_window_height(u->window_height);
    resp->set_window_frontiers(u->window_frontiers);
    resp->set_global_frontiers(u->global_frontiers);
    resp->set_utility_done(u->utility_done);
    if (u->plan) {
      v1::PlanReply* p = resp->mutable_plan();
      *p->mutable_target() = rpc::ToProto(u->plan->target);
      for (const Point2& q : u->plan->path) *p->add_path() = rpc::ToProto(q);
      p->set_reason(u->plan->reason);
      p->set_decision_ms(u->plan->decision_ms);
    }
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::Plan(grpc::CallbackServerContext* ctx,
                                             const v1::PlanRequest* req, v1::PlanReply* resp) {
  return BlockingUnary(ctx, "Plan", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<PlanResult> p = core_->Plan(req->session_id());
    if (!p.ok()) return p.status();
    *resp->mutable_target() = rpc::ToProto(p->target);
    for (const Point2& q : p->path) *resp->add_path() = rpc::ToProto(q);
    resp->set_reason(p->reason);
    resp->set_decision_ms(p->decision_ms);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::GetGraph(grpc::CallbackServerContext* ctx,
                                                 const v1::GetGraphRequest* req,
                                                 v1::GraphReply* resp) {
  return BlockingUnary(ctx, "GetGraph", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<GraphView> g = core_->Graph(req->session_id(), req->sparse());
    if (!g.ok()) return g.status();
    for (const NodeView& n : g->nodes) {
      v1::GraphNode* out = resp->add_nodes();
      out->set_id(n.id);
      *out->mutable_position() = rpc::ToProto(n.position);
      out->set_utility(n.utility);
      out->set_visited(n.visited);
    }
    for (const EdgeView& e : g->edges) {
      v1::GraphEdge* out = resp->add_edges();
      out->set_a(e.a);
      out->set_b(e.b);
      out->set_length_m(e.length_m);
      for (int v : e.via) out->add_via(v);
      for (const Point2& p : e.via_points) *out->add_via_points() = rpc::ToProto(p);
    }
    resp->set_robot_node(g->robot_node);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::ShortestPath(grpc::CallbackServerContext* ctx,
                                                     const v1::ShortestPathRequest* req,
                                                     v1::ShortestPathReply* resp) {
  return BlockingUnary(ctx, "ShortestPath", &blocking_, [this, req, resp]() -> absl::Status {
    if (!req->has_from() || !req->has_to()) {
      return absl::InvalidArgumentError(req->has_from() ? "to: required" : "from: required");
    }
    for (const auto& [p, name] : {std::pair{&req->from(), "from"}, std::pair{&req->to(), "to"}}) {
      if (absl::Status s = rpc::CheckPoint(rpc::FromProto(*p), name); !s.ok()) return s;
    }
    auto r = core_->ShortestPath(req->session_id(), rpc::FromProto(req->from()),
                                 rpc::FromProto(req->to()));
    if (!r.ok()) return r.status();
    for (const Point2& p : r->first) *resp->add_path() = rpc::ToProto(p);
    resp->set_length_m(r->second);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::DropGraph(grpc::CallbackServerContext* ctx,
                                                  const v1::GraphRequest* req,
                                                  v1::DropReply* resp) {
  return BlockingUnary(ctx, "DropGraph", &blocking_, [this, req, resp]() -> absl::Status {
    if (req->session_id().empty())
      return absl::InvalidArgumentError("session_id: must not be empty");
    resp->set_existed(core_->DropGraph(req->session_id()));
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* GraphService::SetPreference(grpc::CallbackServerContext* ctx,
                                                      const v1::SetGraphPreferenceRequest* req,
                                                      v1::GraphPreferenceReply* resp) {
  return BlockingUnary(ctx, "SetPreference", &blocking_, [this, req, resp]() -> absl::Status {
    std::optional<StructuredPreference> structured;
    if (absl::Status s = ReadOptionalPreference(req->has_structured(), req->structured(),
                                                "structured", &structured);
        !s.ok()) {
      return s;
    }
    absl::StatusOr<StructuredPreference> p =
        core_->SetPreference(req->session_id(), req->text(), structured ? &*structured : nullptr);
    if (!p.ok()) return p.status();
    resp->set_understood(p->Understood());
    resp->set_summary(p->Summary());
    for (const std::string& w : p->unused) resp->add_unused(w);
    return absl::OkStatus();
  });
}

}  // namespace helm
