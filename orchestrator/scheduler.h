// The local backend of SERVICE.md: a supervised pool of `talus-engine worker` processes
// (fork/exec, newline-delimited JSON over pipes). One supervisor thread per slot claims jobs from
// the store (preferring the sample its worker already holds), sends `run`, follows `progress`,
// stores `result`/`error`, and handles failures:
//   - worker exit or crash, no progress within the progress timeout (no line, or only progress
//     lines repeating the same simulated time; the worker is killed), or an
//     `internal` error: retried with exponential backoff up to max_attempts, then failed with
//     the reason kept;
//   - `invalid_scene`, `unstable`: failed at once (retrying cannot help), reason kept;
//   - cancel: the campaign's running jobs get a `cancel` message (and are killed when they do
//     not answer within the grace period).
// Workers die with the daemon (PR_SET_PDEATHSIG); jobs left running by a killed daemon are
// requeued by Store::recover() at the next start.
#pragma once
#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "store.h"

namespace talus::orch {

struct PoolOptions {
  std::string engine = "talus-engine";  // path of the executable
  std::string cache_dir;                // passed as --cache
  std::string log_dir;                  // worker stderr: <log_dir>/worker-<slot>.log ("" : inherit)
  int workers = 1;
  int threads_per_worker = 1;           // passed as --threads
  double progress_timeout = 60;         // [s] without progress (new simulated time) from a busy worker: hung
  double hello_timeout = 20;            // [s] for the first line of a new worker
  double cancel_grace = 10;             // [s] after a cancel before the worker is killed
  int max_attempts = 3;
  double backoff = 1;                   // [s] before the 2nd attempt; doubles each time
  double backoff_max = 60;              // [s]
  double idle_poll = 1;                 // [s] between queue checks when idle
};

struct Live {
  std::string job, campaign, phase;
  double fraction = 0, time = 0, rate = 0, wall = 0;
  int attempt = 0;
};

struct SlotStatus {
  int slot = 0;
  pid_t pid = 0;          // 0: no process
  bool busy = false;
  std::string sample;     // the sample the worker holds ("" : none yet)
  std::string engine;     // from hello
  int restarts = 0;
  Live live;
};

struct PoolCounters {
  std::uint64_t spawned = 0, crashed = 0, hung = 0, retried = 0, failed = 0, done = 0, cancelled = 0,
                spawn_failures = 0;
};

class WorkerPool {
 public:
  WorkerPool(Store& store, PoolOptions options);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start();
  // Shuts the workers down; their running jobs go back to the queue (attempt not counted).
  void stop();
  // New work may be queued.
  void notify();
  // Stops these running jobs (their campaign was cancelled).
  void cancel_jobs(const std::vector<std::string>& jobs);

  std::vector<SlotStatus> status() const;
  std::map<std::string, Live> live() const;  // job id -> progress of the running ones
  PoolCounters counters() const;
  int size() const { return options_.workers; }
  const PoolOptions& options() const { return options_; }

 private:
  struct Slot;
  void supervise(Slot& slot);
  std::set<std::string> busy_samples(const Slot& except) const;
  void wait_for_work(double seconds);

  Store& store_;
  PoolOptions options_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::atomic<bool> stopping_{false};
  std::mutex claim_mutex_;  // a claim and the slot's busy mark are one step for the other slots
  std::mutex work_mutex_;
  std::condition_variable work_cv_;
  std::uint64_t work_generation_ = 0;
  mutable std::mutex counters_mutex_;
  PoolCounters counters_;
};

}  // namespace talus::orch
