// The local backend (backend.h): a supervised pool of `talus-engine worker` processes speaking
// the newline-delimited JSON protocol of SERVICE.md (common/protocol.h) over pipes. One
// supervisor thread per slot runs the same steps: ensure a live worker, claim a job (the sample
// its worker holds first, then one no other worker is on), send `run`, follow `progress`, store
// `result` or `error`, finish. Failures:
//   - the worker exits or crashes, sends no progress within the progress timeout (no line, or
//     only progress lines repeating the same simulated time; it is killed), or answers
//     `internal`: retried per RetryPolicy (retry_policy.h), then failed with the reason kept;
//   - `invalid_scene`, `unstable`, `outside_validity`: failed at once (retrying cannot help),
//     reason kept;
//   - cancel: the campaign's running jobs get a `cancel` message, and are killed when they do
//     not answer within the grace period;
//   - a worker that dies while idle is replaced before the next claim (no attempt charged).
// Workers die with the daemon (PR_SET_PDEATHSIG, worker_process.h); jobs left running by a
// killed daemon are requeued by Store::recover() at the next start. Proved end to end by
// tests/daemon/test_daemon*.cpp (SIGKILL and SIGSTOP of a worker mid-job, cancel, shutdown).
#pragma once
#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "answer.h"
#include "backend.h"
#include "common/protocol.h"
#include "retry_policy.h"
#include "store.h"

namespace talus::orch {

struct PoolOptions {
  std::string engine = "talus-engine";  // path of the executable
  std::string cache_dir;                // passed as --cache
  std::string outputs_dir;              // passed as --outputs: the jobs' files (frames), "" none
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

class WorkerPool final : public Backend {
 public:
  WorkerPool(Store& store, PoolOptions options);
  ~WorkerPool() override;
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start() override;
  void stop() override;
  void notify() override;
  void cancel_jobs(const std::vector<std::string>& jobs) override;

  std::vector<SlotStatus> status() const override;
  std::map<std::string, Live> live() const override;
  PoolCounters counters() const override;
  int size() const override { return options_.workers; }
  const PoolOptions& options() const { return options_; }

 private:
  struct Slot;
  struct Run;
  enum class Step { more, finished };  // whether the run of a job goes on

  // The supervisor of one slot, as a sequence of steps.
  void supervise(Slot& slot);
  bool ensure_worker(Slot& slot);
  bool start_worker(Slot& slot);
  std::string check_hello(Slot& slot);
  std::optional<Claim> claim_job(Slot& slot, bool* store_failed);
  void wait_idle();
  void run_job(Slot& slot, const Claim& claim);
  Step follow_cancel(Slot& slot, Run& run);
  Step read_message(Slot& slot, Run& run);
  Step handle_message(Slot& slot, Run& run, const json& msg, const std::string& line);
  void on_progress(Slot& slot, const Run& run, const json& msg);
  void on_result(const Run& run, const json& msg);
  void on_error(const Run& run, const json& msg);
  void record_failure(const Claim& claim, protocol::ErrorCode code, const std::string& message);
  void tally(Ended ended);
  Ended until_stored(const std::function<Ended()>& store);
  void supervise_once(Slot& slot);
  void give_back(Slot& slot, const Claim& claim, const std::string& how);
  void finish(Slot& slot);
  void retire_worker(Slot& slot);

  std::string reap(Slot& slot, bool kill, double grace);
  // The samples the other slots are on, and of those the ones still being prepared (their job
  // has not said `impact` yet).
  struct SamplesInUse {
    std::set<std::string> busy, preparing;
  };
  SamplesInUse samples_in_use(const Slot& except) const;
  void wait_for_work(double seconds);
  void count(std::uint64_t PoolCounters::*field);

  Store& store_;
  PoolOptions options_;
  RetryPolicy retry_;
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
