// One-line unary handlers for callback-API services: run the body, translate its absl::Status
// once, never let an exception escape into gRPC.
#ifndef HELM_COMMON_RPC_UNARY_H_
#define HELM_COMMON_RPC_UNARY_H_

#include <exception>
#include <string>

#include "absl/status/status.h"
#include "common/rpc/blocking_pool.h"
#include "common/rpc/status.h"
#include "grpcpp/grpcpp.h"
#include "spdlog/spdlog.h"

namespace helm::rpc {

namespace internal {

template <typename Body>
absl::Status RunBody(const char* method, Body& body) {
  absl::Status status;
  try {
    status = body();
  } catch (const std::exception& e) {
    spdlog::error("{}: unexpected exception: {}", method, e.what());
    status = absl::InternalError(std::string(method) + ": internal error: " + e.what());
  }
  // The caller's mistakes and refusals of its request are its news, not the operator's: debug.
  // What went wrong on this side (or beyond it) is a warning.
  switch (status.code()) {
    case absl::StatusCode::kOk:
      break;
    case absl::StatusCode::kInternal:
    case absl::StatusCode::kUnknown:
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kDataLoss:
    case absl::StatusCode::kDeadlineExceeded:
      spdlog::warn("{}: {}", method, status.ToString());
      break;
    default:
      spdlog::debug("{}: {}", method, status.ToString());
  }
  return status;
}

}  // namespace internal

// `body` returns absl::Status; the reactor finishes with it.
template <typename Body>
grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* context, const char* method,
                                Body&& body) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(internal::RunBody(method, body)));
  return reactor;
}

// The same for a body that may block for long: it runs on `pool`, and the callback thread is
// free at once. The body runs after the handler returned, so it must hold what it uses by value
// (the request, reply and context pointers stay valid until the reactor finishes). A full pool
// is UNAVAILABLE ("busy … retry later"): transient, and what callers (the mission) retry.
template <typename Body>
grpc::ServerUnaryReactor* BlockingUnary(grpc::CallbackServerContext* context, const char* method,
                                        BlockingPool* pool, Body body) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  const bool queued = pool->Submit([reactor, method, body = std::move(body)]() mutable {
    reactor->Finish(ToGrpcStatus(internal::RunBody(method, body)));
  });
  if (!queued) {
    reactor->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 std::string(method) +
                                     ": busy: " + std::to_string(pool->threads()) +
                                     " calls running and " + std::to_string(pool->max_waiting()) +
                                     " waiting in '" + pool->name() + "'; retry later"));
  }
  return reactor;
}

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_UNARY_H_
