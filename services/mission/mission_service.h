// gRPC adapter of the mission manager (helm.v1.MissionService).
#ifndef HELM_SERVICES_MISSION_MISSION_SERVICE_H_
#define HELM_SERVICES_MISSION_MISSION_SERVICE_H_

#include <functional>
#include <map>
#include <mutex>

#include "common/rpc/blocking_pool.h"
#include "helm/v1/mission.grpc.pb.h"
#include "services/mission/mission_manager.h"

namespace helm {

// The wire form of a report (also what MissionArchive stores).
void ToProto(const MissionReport& report, v1::MissionReport* out);

class MissionService final : public v1::MissionService::CallbackService {
 public:
  // `manager` is not owned. `archived`: missions that ended before a restart (from
  // MissionArchive); Get/List/GetReport serve them, the state-changing calls refuse them with
  // FAILED_PRECONDITION.
  // `state_dir` (may be empty): where the records are, for missions the manager no longer keeps
  // whole (GetReport reads them from there).
  explicit MissionService(MissionManager* manager, std::vector<v1::MissionReport> archived = {},
                          std::string state_dir = "");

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
  grpc::ServerUnaryReactor* StatusCall(
      grpc::CallbackServerContext* ctx, const char* name, const v1::MissionRef* req,
      v1::MissionStatus* resp, bool read_only,
      const std::function<absl::StatusOr<MissionSnapshot>(const std::string&)>& call);
  // The archived record of `id`, or null.
  const v1::MissionStatus* Archived(const std::string& id) const;
  absl::Status ArchivedRefusal(const std::string& id) const;

  MissionManager* manager_;
  // The statuses of the archived missions (their reports are read from state_dir when asked
  // for: a thousand llm missions' reports are hundreds of MB). Immutable after construction.
  std::map<std::string, v1::MissionStatus> archived_;
  std::string state_dir_;
  // The calls that may wait long (a preference compile waits for a model; a report for a mission
  // winding up) run here, not on gRPC's callback threads, which the status calls, the watches
  // and the mission loops' own client calls need.
  rpc::BlockingPool blocking_{"mission", 8, 256};
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_MISSION_SERVICE_H_
