// absl::Status ⇄ grpc::Status, translated once at the edge (adapters and client stubs only).
#ifndef HELM_COMMON_RPC_STATUS_H_
#define HELM_COMMON_RPC_STATUS_H_

#include <string>

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace helm::rpc {

// Messages over 2 KB are cut ("…"): gRPC refuses metadata over 8 KB.
grpc::Status ToGrpcStatus(const absl::Status& status);
// For client stubs. `what` prefixes the message ("simulation.Sense: ..."), so errors name the call
// that failed. CANCELLED becomes UNAVAILABLE: a server that shuts down cancels the calls in flight,
// and a caller that never cancels its own calls should see that as the outage it is.
absl::Status FromGrpcStatus(const grpc::Status& status, const std::string& what = "");

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_STATUS_H_
