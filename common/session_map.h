// Per-session state of a stateful service (a world, a belief, a graph), keyed by the mission id.
// Thread-safe: the map has its own lock and each session is handed out with its own mutex, so
// calls on different sessions run in parallel and calls on one session are serialised. Bounded:
// at most `max_sessions` at once, and a session no call has used for `idle_ms` is dropped when a
// new one is made (a mission whose service lost its session rebuilds it; a killed client's
// sessions would otherwise stay for the life of the process).
#ifndef HELM_COMMON_SESSION_MAP_H_
#define HELM_COMMON_SESSION_MAP_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "common/config.h"

namespace helm {

struct SessionLimits {
  int max_sessions = 1024;
  int64_t idle_ms = 3600 * 1000;  // 0: never dropped for idleness
};

// The keys of a stateful service (simulation, mapping, graph; helm-all for the three).
inline std::map<std::string, std::string> SessionLimitDefaults() {
  return {{"max_sessions", "1024"}, {"session_idle_s", "3600"}};
}
// From those keys: max_sessions 1..1000000, session_idle_s 0 (never) .. 30 days.
inline absl::StatusOr<SessionLimits> SessionLimitsFrom(const Config& config) {
  absl::StatusOr<int> max = config.GetInt("max_sessions", 1, 1000000);
  if (!max.ok()) return max.status();
  absl::StatusOr<int> idle = config.GetInt("session_idle_s", 0, 30 * 86400);
  if (!idle.ok()) return idle.status();
  return SessionLimits{*max, int64_t{*idle} * 1000};
}

template <typename T>
class SessionMap {
 public:
  struct Entry {
    std::mutex mu;
    T value;
    std::atomic<int64_t> last_used_ms{0};
    explicit Entry(T v) : value(std::move(v)) {}
  };

  // `what` names the state in messages ("world", "map", "graph"); `create_rpc` the call that
  // creates it.
  SessionMap(std::string what, std::string create_rpc)
      : what_(std::move(what)), create_rpc_(std::move(create_rpc)) {}

  void set_limits(const SessionLimits& limits) {
    std::lock_guard<std::mutex> lock(mu_);
    limits_ = limits;
  }

  // INVALID_ARGUMENT for an empty id; ALREADY_EXISTS if the session has one; RESOURCE_EXHAUSTED
  // when max_sessions are open (after the idle ones were dropped).
  absl::Status Insert(const std::string& id, T value) {
    if (absl::Status s = CheckId(id); !s.ok()) return s;
    std::lock_guard<std::mutex> lock(mu_);
    const int64_t now = NowMs();
    if (limits_.idle_ms > 0) {
      for (auto it = entries_.begin(); it != entries_.end();) {
        // (A call holding the entry keeps it alive until it returns.)
        if (now - it->second->last_used_ms.load() > limits_.idle_ms) {
          it = entries_.erase(it);
        } else {
          ++it;
        }
      }
    }
    if (entries_.count(id)) {
      return absl::AlreadyExistsError(
          absl::StrCat("session '", id, "' already has a ", what_, "; drop it first"));
    }
    if (entries_.size() >= static_cast<size_t>(limits_.max_sessions)) {
      return absl::ResourceExhaustedError(absl::StrCat(
          entries_.size(), " sessions have a ", what_,
          ", the most this service keeps (max_sessions); drop one, or wait until one has been "
          "unused for session_idle_s"));
    }
    auto entry = std::make_shared<Entry>(std::move(value));
    entry->last_used_ms = now;
    entries_.emplace(id, std::move(entry));
    return absl::OkStatus();
  }

  // NOT_FOUND naming the session and the call that creates it.
  absl::StatusOr<std::shared_ptr<Entry>> Find(const std::string& id) const {
    if (absl::Status s = CheckId(id); !s.ok()) return s;
    std::lock_guard<std::mutex> lock(mu_);
    auto it = entries_.find(id);
    if (it == entries_.end()) {
      return absl::NotFoundError(absl::StrCat("unknown session '", id, "': no ", what_,
                                              " (create one with ", create_rpc_, ")"));
    }
    it->second->last_used_ms = NowMs();
    return it->second;
  }

  bool Erase(const std::string& id) {
    std::lock_guard<std::mutex> lock(mu_);
    return entries_.erase(id) > 0;
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return entries_.size();
  }

 private:
  static int64_t NowMs() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  static absl::Status CheckId(const std::string& id) {
    if (id.empty()) return absl::InvalidArgumentError("session_id: must not be empty");
    if (id.size() > 128)
      return absl::InvalidArgumentError("session_id: longer than 128 characters");
    return absl::OkStatus();
  }

  std::string what_;
  std::string create_rpc_;
  mutable std::mutex mu_;
  SessionLimits limits_;
  std::map<std::string, std::shared_ptr<Entry>> entries_;
};

}  // namespace helm

#endif  // HELM_COMMON_SESSION_MAP_H_
