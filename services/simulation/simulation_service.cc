#include "services/simulation/simulation_service.h"

#include <filesystem>

#include "common/rpc/convert.h"
#include "common/rpc/unary.h"

namespace helm {

absl::StatusOr<SimulationOptions> SimulationOptionsFrom(const Config& config) {
  SimulationOptions o;
  o.maps_dir = config.Get("maps_dir");
  absl::StatusOr<bool> only = config.GetBool("maps_only");
  if (!only.ok()) return only.status();
  o.maps_only = *only;
  if (o.maps_only) {
    std::error_code ec;
    if (o.maps_dir.empty()) {
      return absl::InvalidArgumentError(
          "setting 'maps_only' needs 'maps_dir': the folder map files are read from");
    }
    if (!std::filesystem::is_directory(o.maps_dir, ec)) {
      return absl::InvalidArgumentError(
          absl::StrCat("setting 'maps_dir' (", config.SourceOf("maps_dir"), "): '", o.maps_dir,
                       "' is not a folder (maps_only reads maps "
                       "from it only)"));
    }
  }
  return o;
}

using rpc::BlockingUnary;

namespace {

MotionMode FromProto(v1::MotionMode m) {
  return m == v1::MOTION_MODE_CONTINUOUS ? MotionMode::kContinuous : MotionMode::kGraphJump;
}

}  // namespace

grpc::ServerUnaryReactor* SimulationService::CreateWorld(grpc::CallbackServerContext* ctx,
                                                         const v1::CreateWorldRequest* req,
                                                         v1::WorldInfo* resp) {
  return BlockingUnary(ctx, "CreateWorld", &blocking_, [this, req, resp]() -> absl::Status {
    if (!v1::MotionMode_IsValid(req->motion())) {
      return absl::InvalidArgumentError("motion: unknown motion mode");
    }
    WorldSpec spec;
    switch (req->world().source_case()) {
      case v1::WorldSource::kMapPath:
        spec.map_path = req->world().map_path();
        if (spec.map_path.empty()) return absl::InvalidArgumentError("world.map_path: empty");
        break;
      case v1::WorldSource::kGeneratorSeed:
        spec.seed = req->world().generator_seed();
        break;
      default:
        return absl::InvalidArgumentError("world: set map_path or generator_seed");
    }
    absl::StatusOr<WorldSummary> w =
        core_->CreateWorld(req->session_id(), spec, FromProto(req->motion()));
    if (!w.ok()) return w.status();
    resp->set_session_id(req->session_id());
    resp->set_name(w->name);
    resp->set_width(w->width);
    resp->set_height(w->height);
    resp->set_origin_x(w->origin_x);
    resp->set_origin_y(w->origin_y);
    resp->set_cell_size_m(kCellSize);
    resp->set_free_cells(w->free_cells);
    *resp->mutable_start() = rpc::ToProto(w->start);
    resp->set_motion(w->motion == MotionMode::kContinuous ? v1::MOTION_MODE_CONTINUOUS
                                                          : v1::MOTION_MODE_GRAPH_JUMP);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SimulationService::Sense(grpc::CallbackServerContext* ctx,
                                                   const v1::SessionRequest* req,
                                                   v1::SenseReply* resp) {
  return BlockingUnary(ctx, "Sense", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<SenseResult> r = core_->Sense(req->session_id());
    if (!r.ok()) return r.status();
    rpc::ToProto(r->scan, r->grid_width, resp->mutable_scan());
    *resp->mutable_pose() = rpc::ToProto(r->pose);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SimulationService::Follow(grpc::CallbackServerContext* ctx,
                                                    const v1::FollowRequest* req,
                                                    v1::FollowReply* resp) {
  return BlockingUnary(ctx, "Follow", &blocking_, [this, req, resp]() -> absl::Status {
    std::vector<Point2> path;
    for (const v1::Point2& p : req->path()) path.push_back(rpc::FromProto(p));
    absl::StatusOr<FollowResult> r = core_->Follow(req->session_id(), path, req->sequence());
    if (!r.ok()) return r.status();
    *resp->mutable_pose() = rpc::ToProto(r->pose);
    resp->set_travel_distance_m(r->travel_distance);
    resp->set_mission_time_s(r->mission_time_s);
    for (const Scan& s : r->scans) {
      rpc::ToProto(s, r->grid_width, resp->add_scans(), /*rays=*/!req->omit_rays());
    }
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SimulationService::GetGroundTruth(grpc::CallbackServerContext* ctx,
                                                            const v1::SessionRequest* req,
                                                            v1::Grid* resp) {
  return BlockingUnary(ctx, "GetGroundTruth", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<Grid> gt = core_->GroundTruth(req->session_id());
    if (!gt.ok()) return gt.status();
    rpc::ToProto(*gt, resp);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SimulationService::GetCoverage(grpc::CallbackServerContext* ctx,
                                                         const v1::SessionRequest* req,
                                                         v1::CoverageReply* resp) {
  return BlockingUnary(ctx, "GetCoverage", &blocking_, [this, req, resp]() -> absl::Status {
    absl::StatusOr<Coverage> c = core_->GetCoverage(req->session_id());
    if (!c.ok()) return c.status();
    resp->set_free_cells_seen(c->free_cells_seen);
    resp->set_free_cells(c->free_cells);
    resp->set_explored_ratio(c->explored_ratio);
    resp->set_remaining_free_cells(c->free_cells - c->free_cells_seen);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SimulationService::DropWorld(grpc::CallbackServerContext* ctx,
                                                       const v1::SessionRequest* req,
                                                       v1::DropReply* resp) {
  return BlockingUnary(ctx, "DropWorld", &blocking_, [this, req, resp]() -> absl::Status {
    if (req->session_id().empty())
      return absl::InvalidArgumentError("session_id: must not be empty");
    resp->set_existed(core_->DropWorld(req->session_id()));
    return absl::OkStatus();
  });
}

}  // namespace helm
