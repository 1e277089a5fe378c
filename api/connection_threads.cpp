// HTTP connections on threads of their own (connection_threads.h).
#include "connection_threads.h"

namespace talus::api {

void ConnectionThreads::enqueue(std::function<void()> fn) {
  std::lock_guard<std::mutex> lock(mutex_);
  reap_locked();
  if (running_ >= max_) {
    waiting_.push_back(std::move(fn));
    return;
  }
  ++running_;
  const std::size_t id = next_id_++;
  threads_.emplace(id, std::thread([this, id, fn = std::move(fn)]() mutable { run(id, std::move(fn)); }));
}

void ConnectionThreads::run(std::size_t id, std::function<void()> fn) {
  for (;;) {
    fn();
    std::lock_guard<std::mutex> lock(mutex_);
    if (waiting_.empty()) {
      --running_;
      ended_.push_back(id);
      idle_.notify_all();
      return;
    }
    fn = std::move(waiting_.front());
    waiting_.pop_front();
  }
}

void ConnectionThreads::reap_locked() {
  // An ended thread only has its return left: joining it here, lock held, never waits on us.
  for (const std::size_t id : ended_) {
    const auto it = threads_.find(id);
    if (it == threads_.end()) continue;
    it->second.join();
    threads_.erase(it);
  }
  ended_.clear();
}

void ConnectionThreads::shutdown() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return running_ == 0 && waiting_.empty(); });
  reap_locked();
}

}  // namespace talus::api
