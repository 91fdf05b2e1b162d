// gRPC adapter of the mapping core (helm.v1.MappingService).
#ifndef HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_
#define HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_

#include "common/rpc/blocking_pool.h"
#include "helm/v1/mapping.grpc.pb.h"
#include "services/mapping/mapping_core.h"

namespace helm {

class MappingService final : public v1::MappingService::CallbackService {
 public:
  explicit MappingService(MappingCore* core) : core_(core) {}  // not owned

  grpc::ServerUnaryReactor* CreateMap(grpc::CallbackServerContext* ctx,
                                      const v1::CreateMapRequest* req, v1::MapInfo* resp) override;
  grpc::ServerUnaryReactor* Integrate(grpc::CallbackServerContext* ctx,
                                      const v1::IntegrateRequest* req,
                                      v1::IntegrateReply* resp) override;
  grpc::ServerUnaryReactor* GetBelief(grpc::CallbackServerContext* ctx, const v1::MapRequest* req,
                                      v1::Grid* resp) override;
  grpc::ServerUnaryReactor* DropMap(grpc::CallbackServerContext* ctx, const v1::MapRequest* req,
                                    v1::DropReply* resp) override;

 private:
  MappingCore* core_;
  // Every handler runs here, not on gRPC's callback threads: a call waiting for its session's
  // lock (behind a long call on the same session) would hold a callback thread, and with the few
  // there are held, every service of the process stops answering, health checks included.
  rpc::BlockingPool blocking_{"mapping", rpc::ServiceThreads(), 4096};
};

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_
