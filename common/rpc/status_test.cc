#include "common/rpc/status.h"

#include <gtest/gtest.h>

namespace helm::rpc {
namespace {

TEST(StatusTest, CodesAndMessagesCrossTheEdgeBothWays) {
  EXPECT_TRUE(FromGrpcStatus(grpc::Status::OK, "graph.Update").ok());
  const absl::Status s =
      FromGrpcStatus(grpc::Status(grpc::StatusCode::NOT_FOUND, "no session m-1"), "graph.Update");
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "graph.Update: no session m-1");
  EXPECT_EQ(FromGrpcStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "bad")).message(),
            "bad");

  const grpc::Status g = ToGrpcStatus(absl::FailedPreconditionError("not running"));
  EXPECT_EQ(g.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(g.error_message(), "not running");
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
}

TEST(StatusTest, ACallTheServerCancelledIsAnOutage) {
  // A server shutting down cancels the calls in flight; the caller retries as for UNAVAILABLE.
  const absl::Status s =
      FromGrpcStatus(grpc::Status(grpc::StatusCode::CANCELLED, "Cancelled"), "graph.UpdateDelta");
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(s.message(),
            "graph.UpdateDelta: the service cancelled the call (shutting down?): Cancelled");
  EXPECT_EQ(FromGrpcStatus(grpc::Status(grpc::StatusCode::CANCELLED, "")).message(),
            "the service cancelled the call (shutting down?)");
}

TEST(StatusTest, ALongMessageIsCutToFitTheMetadata) {
  // gRPC refuses a status message over about 8 KB: the caller would get RESOURCE_EXHAUSTED.
  const grpc::Status g = ToGrpcStatus(absl::NotFoundError(std::string(9000, 'a')));
  EXPECT_EQ(g.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(g.error_message(), std::string(2048, 'a') + "\u2026");
  EXPECT_EQ(ToGrpcStatus(absl::NotFoundError("short")).error_message(), "short");
}

}  // namespace
}  // namespace helm::rpc
