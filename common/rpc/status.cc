#include "common/rpc/status.h"

#include "absl/strings/str_cat.h"
#include "common/utf8.h"

namespace helm::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // The message travels as metadata, which gRPC limits to 8 KB a call: a longer one would reach
  // the caller as RESOURCE_EXHAUSTED, the real error lost. Messages quote what they name short;
  // this is the backstop.
  constexpr size_t kMaxMessageBytes = 2048;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      Utf8Abbrev(std::string(status.message()), kMaxMessageBytes));
}

absl::Status FromGrpcStatus(const grpc::Status& status, const std::string& what) {
  if (status.ok()) return absl::OkStatus();
  const std::string prefix = what.empty() ? "" : absl::StrCat(what, ": ");
  if (status.error_code() == grpc::StatusCode::CANCELLED) {
    // Our clients never cancel their own calls, so a CANCELLED comes from the server: one that
    // shuts down cancels the calls in flight. It is an outage, to be retried like any other.
    return absl::UnavailableError(absl::StrCat(
        prefix, "the service cancelled the call (shutting down?)",
        status.error_message().empty() ? "" : absl::StrCat(": ", status.error_message())));
  }
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                      absl::StrCat(prefix, status.error_message()));
}

}  // namespace helm::rpc
