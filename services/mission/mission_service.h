// gRPC adapter of the mission manager (helm.v1.MissionService).
#ifndef HELM_SERVICES_MISSION_MISSION_SERVICE_H_
#define HELM_SERVICES_MISSION_MISSION_SERVICE_H_

#include "helm/v1/mission.grpc.pb.h"
#include "services/mission/mission_manager.h"

namespace helm {

class MissionService final : public v1::MissionService::CallbackService {
 public:
  explicit MissionService(MissionManager* manager) : manager_(manager) {}  // not owned

  grpc::ServerUnaryReactor* StartMission(grpc::CallbackServerContext* ctx,
                                         const v1::StartMissionRequest* req,
                                         v1::StartMissionReply* resp) override;
  grpc::ServerUnaryReactor* SetPreference(grpc::CallbackServerContext* ctx,
                                          const v1::SetPreferenceRequest* req,
                                          v1::SetPreferenceReply* resp) override;
  grpc::ServerUnaryReactor* Pause(grpc::CallbackServerContext* ctx, const v1::MissionRef* req,
                                  v1::MissionStatus* resp) override;
  grpc::ServerUnaryReactor* Resume(grpc::CallbackServerContext* ctx, const v1::MissionRef* req,
                                   v1::MissionStatus* resp) override;
  grpc::ServerUnaryReactor* Stop(grpc::CallbackServerContext* ctx, const v1::MissionRef* req,
                                 v1::MissionStatus* resp) override;
  grpc::ServerUnaryReactor* GetMission(grpc::CallbackServerContext* ctx, const v1::MissionRef* req,
                                       v1::MissionStatus* resp) override;
  grpc::ServerUnaryReactor* ListMissions(grpc::CallbackServerContext* ctx,
                                         const v1::ListMissionsRequest* req,
                                         v1::ListMissionsReply* resp) override;
  grpc::ServerWriteReactor<v1::MissionEvent>* WatchMission(grpc::CallbackServerContext* ctx,
                                                           const v1::MissionRef* req) override;
  grpc::ServerUnaryReactor* GetReport(grpc::CallbackServerContext* ctx, const v1::MissionRef* req,
                                      v1::MissionReport* resp) override;

 private:
  MissionManager* manager_;
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_MISSION_SERVICE_H_
