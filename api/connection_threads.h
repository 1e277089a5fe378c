// How talusd's HTTP server runs its connections: each on a thread of its own, at most `max` at
// once, the ones beyond waiting for a thread to end (http_server.h admits at most
// --http-connections and gives `max` a few more, for the refusals). cpp-httplib's own pool serves
// a fixed number of connections and queues the rest behind them, so 20 clients that send a byte
// a second (or nothing) held every thread and /healthz timed out; here they hold their own
// threads, until their deadline, and the others are served.
#pragma once
#include <httplib.h>

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace talus::api {

class ConnectionThreads final : public httplib::TaskQueue {
 public:
  explicit ConnectionThreads(std::size_t max) : max_(max) {}
  ~ConnectionThreads() override { shutdown(); }
  ConnectionThreads(const ConnectionThreads&) = delete;
  ConnectionThreads& operator=(const ConnectionThreads&) = delete;

  void enqueue(std::function<void()> fn) override;
  // Waits for every connection (running and waiting) to end, then joins their threads.
  void shutdown() override;

 private:
  void run(std::size_t id, std::function<void()> fn);
  void reap_locked();

  const std::size_t max_;
  std::mutex mutex_;
  std::condition_variable idle_;
  std::map<std::size_t, std::thread> threads_;
  std::vector<std::size_t> ended_;  // threads that returned, to join
  std::deque<std::function<void()>> waiting_;
  std::size_t running_ = 0, next_id_ = 0;
};

}  // namespace talus::api
