// gRPC adapter of the mapping core (helm.v1.MappingService).
#ifndef HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_
#define HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_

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
};

}  // namespace helm

#endif  // HELM_SERVICES_MAPPING_MAPPING_SERVICE_H_
