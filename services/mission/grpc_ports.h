// gRPC implementations of the mission's ports (client stubs of the other services). Every call
// carries a deadline; transport failures come back as UNAVAILABLE / DEADLINE_EXCEEDED, which the
// mission treats as "service unreachable, retry".
#ifndef HELM_SERVICES_MISSION_GRPC_PORTS_H_
#define HELM_SERVICES_MISSION_GRPC_PORTS_H_

#include <memory>

#include "grpcpp/grpcpp.h"
#include "services/mission/ports.h"

namespace helm {

std::unique_ptr<SimulationPort> GrpcSimulation(std::shared_ptr<grpc::Channel> channel,
                                               int deadline_ms);
std::unique_ptr<MappingPort> GrpcMapping(std::shared_ptr<grpc::Channel> channel, int deadline_ms);
std::unique_ptr<GraphPort> GrpcGraph(std::shared_ptr<grpc::Channel> channel, int deadline_ms);
std::unique_ptr<PromptPort> GrpcPrompt(std::shared_ptr<grpc::Channel> channel, int deadline_ms);
// The gateway's own timeouts and retries happen inside one Decide: give it a long deadline.
// CompilePreference has its own (`compile_deadline_ms`): a person waits for its answer, and when
// it passes the mission compiles with its rule compiler.
std::unique_ptr<LlmPort> GrpcLlm(std::shared_ptr<grpc::Channel> channel, int deadline_ms,
                                 int compile_deadline_ms);

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_GRPC_PORTS_H_
