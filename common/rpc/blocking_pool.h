// Threads for handlers that block (a model's reply, a preference compile that waits for one):
// run on gRPC's callback threads, a few slow calls would hold all of them, and every other call
// of the process — health checks included, and the client completions a mission loop waits for —
// would queue behind them.
#ifndef HELM_COMMON_RPC_BLOCKING_POOL_H_
#define HELM_COMMON_RPC_BLOCKING_POOL_H_

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace helm::rpc {

// Threads for a service's handlers: 8, or one per core where there are more.
inline int ServiceThreads() {
  return std::max(8, static_cast<int>(std::thread::hardware_concurrency()));
}

class BlockingPool {
 public:
  // `threads` run the work; at most `max_waiting` more wait for one.
  BlockingPool(std::string name, int threads, int max_waiting)
      : name_(std::move(name)), max_waiting_(max_waiting) {
    for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { Work(); });
  }
  // Runs what was submitted, then joins.
  ~BlockingPool() {
    {
      std::lock_guard<std::mutex> l(mu_);
      closing_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  BlockingPool(const BlockingPool&) = delete;
  BlockingPool& operator=(const BlockingPool&) = delete;

  // False (nothing queued) when `max_waiting` calls already wait.
  bool Submit(std::function<void()> work) {
    {
      std::lock_guard<std::mutex> l(mu_);
      if (closing_ || static_cast<int>(queue_.size()) >= max_waiting_) return false;
      queue_.push_back(std::move(work));
    }
    cv_.notify_one();
    return true;
  }
  const std::string& name() const { return name_; }
  int threads() const { return static_cast<int>(workers_.size()); }
  int max_waiting() const { return max_waiting_; }

 private:
  void Work() {
    for (;;) {
      std::function<void()> work;
      {
        std::unique_lock<std::mutex> l(mu_);
        cv_.wait(l, [&] { return closing_ || !queue_.empty(); });
        if (queue_.empty()) return;  // closing, and nothing left
        work = std::move(queue_.front());
        queue_.pop_front();
      }
      work();
    }
  }

  std::string name_;
  int max_waiting_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  bool closing_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_BLOCKING_POOL_H_
