// gRPC adapter of the simulation core (helm.v1.SimulationService).
#ifndef HELM_SERVICES_SIMULATION_SIMULATION_SERVICE_H_
#define HELM_SERVICES_SIMULATION_SIMULATION_SERVICE_H_

#include "common/config.h"
#include "common/rpc/blocking_pool.h"
#include "helm/v1/simulation.grpc.pb.h"
#include "services/simulation/simulation_core.h"

namespace helm {

// The core's options from the settings maps_dir and maps_only (INVALID_ARGUMENT for a maps_only
// that is not a boolean, or set without a maps_dir that is a readable folder).
absl::StatusOr<SimulationOptions> SimulationOptionsFrom(const Config& config);

class SimulationService final : public v1::SimulationService::CallbackService {
 public:
  explicit SimulationService(SimulationCore* core) : core_(core) {}  // core not owned

  grpc::ServerUnaryReactor* CreateWorld(grpc::CallbackServerContext* ctx,
                                        const v1::CreateWorldRequest* req,
                                        v1::WorldInfo* resp) override;
  grpc::ServerUnaryReactor* Sense(grpc::CallbackServerContext* ctx, const v1::SessionRequest* req,
                                  v1::SenseReply* resp) override;
  grpc::ServerUnaryReactor* Follow(grpc::CallbackServerContext* ctx, const v1::FollowRequest* req,
                                   v1::FollowReply* resp) override;
  grpc::ServerUnaryReactor* GetGroundTruth(grpc::CallbackServerContext* ctx,
                                           const v1::SessionRequest* req, v1::Grid* resp) override;
  grpc::ServerUnaryReactor* GetCoverage(grpc::CallbackServerContext* ctx,
                                        const v1::SessionRequest* req,
                                        v1::CoverageReply* resp) override;
  grpc::ServerUnaryReactor* DropWorld(grpc::CallbackServerContext* ctx,
                                      const v1::SessionRequest* req, v1::DropReply* resp) override;

 private:
  SimulationCore* core_;
  // Every handler runs here, not on gRPC's callback threads: a call waiting for its session's
  // lock (behind a long call on the same session) would hold a callback thread, and with the few
  // there are held, every service of the process stops answering, health checks included.
  rpc::BlockingPool blocking_{"simulation", rpc::ServiceThreads(), 4096};
};

}  // namespace helm

#endif  // HELM_SERVICES_SIMULATION_SIMULATION_SERVICE_H_
