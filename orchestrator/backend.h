// Where jobs run: the interface between talusd (its API and main) and a way of running the
// queue's jobs. The local pool of `talus-engine worker` processes (worker_pool.h) is the first
// implementation; a Slurm backend (job arrays of `talus-engine run` on scene files) is the
// second, chosen by one option.
//
// An implementation must guarantee, for the queue's invariants (queue.h) to hold end to end:
//   - it takes work only through Store::claim, and ends every attempt it claimed with exactly
//     one of Store::complete (the result), Store::fail (a protocol::ErrorCode name and a
//     message; retry or not decided by RetryPolicy) or Store::requeue (it stopped the attempt
//     itself): one result per attempt, and an attempt is never abandoned while talusd lives;
//   - stop() ends every running attempt with Store::requeue before it returns (the attempt does
//     not count), so a clean shutdown leaves no job `running`; what a killed talusd leaves
//     running, Store::recover requeues at the next start. The exception is a backend whose runs
//     outlive talusd (Slurm, slurm_backend.h): stop() leaves them running, their attempts stay
//     `running` with their batch tasks recorded (batch_tasks.h), Store::recover(true) keeps
//     them and the next start() re-adopts them;
//   - cancel_jobs() makes the named running jobs end soon (Store::fail with `cancelled`, or a
//     kill after the cancel grace);
//   - notify() is cheap and may be called from any thread (the API calls it after a submit);
//     status(), live() and counters() are snapshots safe to take from any thread.
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace talus::orch {

// The backends' names (talusd --backend, and the jobs' and workers' "backend" in the API).
inline constexpr const char* kLocalBackend = "local";
inline constexpr const char* kSlurmBackend = "slurm";

// The progress of one running job, as the backend last heard it.
struct Live {
  std::string job, campaign, phase;
  double fraction = 0, time = 0, rate = 0, wall = 0;
  int attempt = 0;
};

// One place a job can run (a local worker slot; a Slurm array task).
struct SlotStatus {
  int slot = 0;
  pid_t pid = 0;          // 0: no process
  bool busy = false;
  std::string sample;     // the sample the worker holds ("" : none yet)
  std::string engine;     // from hello
  int restarts = 0;
  Live live;
  // A batch scheduler's task (Slurm: "<array>_<task>", squeue's state, its node); "" locally.
  std::string task, task_state, node;
};

// Totals since start (GET /metrics).
struct PoolCounters {
  std::uint64_t spawned = 0, crashed = 0, hung = 0, retried = 0, failed = 0, done = 0, cancelled = 0,
                spawn_failures = 0;
};

// What a batch scheduler holds of ours (the Slurm backend; not there for the local pool).
struct SchedulerGauges {
  bool present = false;
  int submitted = 0, pending = 0, running = 0;  // our tasks: not yet answered; of them, as squeue last said
  double poll_seconds = 0;                       // how long the last squeue took
};

class Backend {
 public:
  virtual ~Backend() = default;

  virtual void start() = 0;
  // Stops running jobs (requeued, attempt not counted) and releases every resource.
  virtual void stop() = 0;
  // New work may be queued.
  virtual void notify() = 0;
  // Stops these running jobs (their campaign was cancelled).
  virtual void cancel_jobs(const std::vector<std::string>& jobs) = 0;

  virtual std::vector<SlotStatus> status() const = 0;
  virtual std::map<std::string, Live> live() const = 0;  // job id -> progress of the running ones
  virtual PoolCounters counters() const = 0;
  virtual int size() const = 0;  // how many jobs may run at once
  virtual SchedulerGauges scheduler() const { return {}; }
};

}  // namespace talus::orch
