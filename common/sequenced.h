// Sequenced calls, for retries that are safe: a client numbers the calls that change a session
// (1, 2, 3, …) and sends a retry with the number of the call it repeats. A call whose number
// repeats the last one applied gets that call's result again and changes nothing: the first try
// was applied but its reply was lost (a timeout, a connection that broke, a server shutting
// down). Number 0 means "not sequenced": applied every time (older clients, replays).
#ifndef HELM_COMMON_SEQUENCED_H_
#define HELM_COMMON_SEQUENCED_H_

#include <cstdint>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace helm {

template <typename Result>
class LastSequenced {
 public:
  // For a call numbered `sequence`: the stored result if it repeats the last call applied;
  // FAILED_PRECONDITION naming `what` if it is older than that (a stale retry); none if the call
  // is to be applied (then Record its result).
  std::optional<absl::StatusOr<Result>> Repeat(uint64_t sequence, absl::string_view what) const {
    if (sequence == 0 || last_ == 0 || sequence > last_) return std::nullopt;
    if (sequence == last_) return absl::StatusOr<Result>(*result_);
    return absl::StatusOr<Result>(absl::FailedPreconditionError(
        absl::StrCat(what, ": sequence ", sequence, " is older than the last call applied (", last_,
                     "); a retry must repeat the number of the call it retries")));
  }
  // A call numbered `sequence` was applied with `result` (nothing is kept for number 0).
  void Record(uint64_t sequence, const Result& result) {
    if (sequence == 0) return;
    last_ = sequence;
    result_ = result;
  }

 private:
  uint64_t last_ = 0;
  std::optional<Result> result_;
};

}  // namespace helm

#endif  // HELM_COMMON_SEQUENCED_H_
