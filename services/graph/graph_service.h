// gRPC adapter of the graph core (helm.v1.GraphService).
#ifndef HELM_SERVICES_GRAPH_GRAPH_SERVICE_H_
#define HELM_SERVICES_GRAPH_GRAPH_SERVICE_H_

#include "common/rpc/blocking_pool.h"
#include "helm/v1/graph.grpc.pb.h"
#include "services/graph/graph_core.h"

namespace helm {

class GraphService final : public v1::GraphService::CallbackService {
 public:
  explicit GraphService(GraphCore* core) : core_(core) {}  // not owned

  grpc::ServerUnaryReactor* CreateGraph(grpc::CallbackServerContext* ctx,
                                        const v1::CreateGraphRequest* req,
                                        v1::GraphInfo* resp) override;
  grpc::ServerUnaryReactor* Update(grpc::CallbackServerContext* ctx, const v1::UpdateRequest* req,
                                   v1::UpdateReply* resp) override;
  grpc::ServerUnaryReactor* Plan(grpc::CallbackServerContext* ctx, const v1::PlanRequest* req,
                                 v1::PlanReply* resp) override;
  grpc::ServerUnaryReactor* GetGraph(grpc::CallbackServerContext* ctx,
                                     const v1::GetGraphRequest* req, v1::GraphReply* resp) override;
  grpc::ServerUnaryReactor* ShortestPath(grpc::CallbackServerContext* ctx,
                                         const v1::ShortestPathRequest* req,
                                         v1::ShortestPathReply* resp) override;
  grpc::ServerUnaryReactor* DropGraph(grpc::CallbackServerContext* ctx, const v1::GraphRequest* req,
                                      v1::DropReply* resp) override;
  grpc::ServerUnaryReactor* SetPreference(grpc::CallbackServerContext* ctx,
                                          const v1::SetGraphPreferenceRequest* req,
                                          v1::GraphPreferenceReply* resp) override;

 private:
  GraphCore* core_;
  // Every handler runs here, not on gRPC's callback threads: a call waiting for its session's
  // lock (behind a long call on the same session) would hold a callback thread, and with the few
  // there are held, every service of the process stops answering, health checks included.
  rpc::BlockingPool blocking_{"graph", rpc::ServiceThreads(), 4096};
};

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_GRAPH_SERVICE_H_
