// Per-session state of a stateful service (a world, a belief, a graph), keyed by the mission id.
// Thread-safe: the map has its own lock and each session is handed out with its own mutex, so
// calls on different sessions run in parallel and calls on one session are serialised.
#ifndef HELM_COMMON_SESSION_MAP_H_
#define HELM_COMMON_SESSION_MAP_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"

namespace helm {

template <typename T>
class SessionMap {
 public:
  struct Entry {
    std::mutex mu;
    T value;
    explicit Entry(T v) : value(std::move(v)) {}
  };

  // `what` names the state in messages ("world", "map", "graph"); `create_rpc` the call that
  // creates it.
  SessionMap(std::string what, std::string create_rpc)
      : what_(std::move(what)), create_rpc_(std::move(create_rpc)) {}

  // INVALID_ARGUMENT for an empty id; ALREADY_EXISTS if the session has one.
  absl::Status Insert(const std::string& id, T value) {
    if (absl::Status s = CheckId(id); !s.ok()) return s;
    std::lock_guard<std::mutex> lock(mu_);
    if (entries_.count(id)) {
      return absl::AlreadyExistsError(
          absl::StrCat("session '", id, "' already has a ", what_, "; drop it first"));
    }
    entries_.emplace(id, std::make_shared<Entry>(std::move(value)));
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
  static absl::Status CheckId(const std::string& id) {
    if (id.empty()) return absl::InvalidArgumentError("session_id: must not be empty");
    if (id.size() > 128)
      return absl::InvalidArgumentError("session_id: longer than 128 characters");
    return absl::OkStatus();
  }

  std::string what_;
  std::string create_rpc_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Entry>> entries_;
};

}  // namespace helm

#endif  // HELM_COMMON_SESSION_MAP_H_
