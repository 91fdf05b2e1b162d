// One-line unary handlers for callback-API services: run the body, translate its absl::Status
// once, never let an exception escape into gRPC.
#ifndef HELM_COMMON_RPC_UNARY_H_
#define HELM_COMMON_RPC_UNARY_H_

#include <exception>
#include <string>

#include "absl/status/status.h"
#include "common/rpc/status.h"
#include "grpcpp/grpcpp.h"
#include "spdlog/spdlog.h"

namespace helm::rpc {

// `body` returns absl::Status; the reactor finishes with it.
template <typename Body>
grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* context, const char* method,
                                Body&& body) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::Status status;
  try {
    status = body();
  } catch (const std::exception& e) {
    spdlog::error("{}: unexpected exception: {}", method, e.what());
    status = absl::InternalError(std::string(method) + ": internal error: " + e.what());
  }
  if (!status.ok() && status.code() != absl::StatusCode::kNotFound &&
      status.code() != absl::StatusCode::kInvalidArgument) {
    spdlog::warn("{}: {}", method, status.ToString());
  }
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_UNARY_H_
