// A circuit breaker for the model's endpoint: after `failures` calls in a row in which the
// endpoint did not answer (connection errors, timeouts, 5xx — after their retries), it is not
// asked for `cooldown`, and the fallback answers at once instead of every decision paying the
// retries × timeout again (minutes per step with a dead endpoint). After the cool-down calls go
// to it again: an answer closes the breaker, a failure opens it for another cool-down.
#ifndef HELM_SERVICES_LLM_GATEWAY_BREAKER_H_
#define HELM_SERVICES_LLM_GATEWAY_BREAKER_H_

#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"

namespace helm {

class EndpointBreaker {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  // `failures` 0: never opens.
  EndpointBreaker(
      int failures, std::chrono::milliseconds cooldown,
      Clock now = [] { return std::chrono::steady_clock::now(); })
      : failures_(failures), cooldown_(cooldown), now_(std::move(now)) {}

  // None when a call may go to the endpoint; otherwise why not, in words.
  std::optional<std::string> Refusal() const {
    std::lock_guard<std::mutex> l(mu_);
    if (failures_ == 0 || in_a_row_ < failures_) return std::nullopt;
    const auto left = open_until_ - now_();
    if (left <= std::chrono::steady_clock::duration::zero()) return std::nullopt;
    return absl::StrCat(
        "the endpoint failed ", in_a_row_, " calls in a row (last: ", last_cause_,
        "); it is not asked again for another ",
        (std::chrono::duration_cast<std::chrono::milliseconds>(left).count() + 999) / 1000,
        " s (breaker_cooldown_ms)");
  }
  // Returns true when this answer closed an open breaker (to log it once).
  bool Answered() {
    std::lock_guard<std::mutex> l(mu_);
    const bool was_open = failures_ > 0 && in_a_row_ >= failures_;
    in_a_row_ = 0;
    return was_open;
  }
  // Returns true when this failure opened the breaker (to log it once).
  bool Failed(const std::string& cause) {
    std::lock_guard<std::mutex> l(mu_);
    ++in_a_row_;
    last_cause_ = cause;
    if (failures_ == 0 || in_a_row_ < failures_) return false;
    open_until_ = now_() + cooldown_;
    return true;
  }
  int failures_in_a_row() const {
    std::lock_guard<std::mutex> l(mu_);
    return in_a_row_;
  }

 private:
  const int failures_;
  const std::chrono::milliseconds cooldown_;
  const Clock now_;
  mutable std::mutex mu_;
  int in_a_row_ = 0;
  std::string last_cause_;
  std::chrono::steady_clock::time_point open_until_{};
};

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_BREAKER_H_
