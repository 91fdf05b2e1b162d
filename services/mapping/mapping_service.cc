#include "services/mapping/mapping_service.h"

#include <optional>

#include "absl/strings/str_cat.h"
#include "common/rpc/convert.h"
#include "common/rpc/unary.h"

namespace helm {

using rpc::BlockingUnary;

grpc::ServerUnaryReactor* MappingService::CreateMap(grpc::CallbackServerContext* ctx,
                                                    const v1::CreateMapRequest* req,
                                                    v1::MapInfo* resp) {
  return BlockingUnary(ctx, "CreateMap", &blocking_, [this, req, resp]() -> absl::Status {
    const std::string backend = req->backend().empty() ? "grid" : req->backend();
    std::optional<Grid> initial;
    if (req->has_initial()) {
      absl::StatusOr<Grid> g = rpc::FromProto(req->initial(), "initial");
      if (!g.ok()) return g.status();
      initial = std::move(*g);
    }
    if (absl::Status s =
            core_->CreateMap(req->session_id(), backend, req->width(), req->height(),
                             req->origin_x(), req->origin_y(), initial ? &*initial : nullptr);
        !s.ok()) {
      return s;
    }
    resp->set_session_id(req->session_id());
    resp->set_backend(backend);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* MappingService::Integrate(grpc::CallbackServerContext* ctx,
                                                    const v1::IntegrateRequest* req,
                                                    v1::IntegrateReply* resp) {
  return BlockingUnary(ctx, "Integrate", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<Cell> size = core_->Size(req->session_id());
    if (!size.ok()) return size.status();
    std::vector<Scan> scans;
    for (int i = 0; i < req->scans_size(); ++i) {
      const std::string field = absl::StrCat("scans[", i, "]");
      absl::StatusOr<Scan> s = rpc::FromProto(req->scans(i), size->c, size->r, field.c_str());
      if (!s.ok()) return s.status();
      scans.push_back(std::move(*s));
    }
    BeliefDelta changes;
    absl::StatusOr<MapCounts> c = core_->Integrate(
        req->session_id(), scans, req->return_changes() ? &changes : nullptr, req->sequence());
    if (!c.ok()) return c.status();
    if (req->return_changes()) {
      v1::BeliefDelta* d = resp->mutable_changes();
      d->mutable_cell_index()->Add(changes.index.begin(), changes.index.end());
      d->set_values(reinterpret_cast<const char*>(changes.value.data()), changes.value.size());
    }
    resp->set_changed_cells(c->changed_cells);
    resp->set_free_cells(c->free_cells);
    resp->set_occupied_cells(c->occupied_cells);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* MappingService::GetBelief(grpc::CallbackServerContext* ctx,
                                                    const v1::MapRequest* req, v1::Grid* resp) {
  return BlockingUnary(ctx, "GetBelief", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<Grid> g = core_->Belief(req->session_id());
    if (!g.ok()) return g.status();
    rpc::ToProto(*g, resp);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* MappingService::DropMap(grpc::CallbackServerContext* ctx,
                                                  const v1::MapRequest* req, v1::DropReply* resp) {
  return BlockingUnary(ctx, "DropMap", &blocking_, [this, req, resp]() -> absl::Status {
    if (req->session_id().empty())
      return absl::InvalidArgumentError("session_id: must not be empty");
    resp->set_existed(core_->DropMap(req->session_id()));
    return absl::OkStatus();
  });
}

}  // namespace helm
