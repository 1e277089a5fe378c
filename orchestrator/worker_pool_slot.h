// Private to the worker pool (worker_pool.cpp, worker_pool_run.cpp): a slot's state, the state
// of the one attempt it runs, and the pool's time constants.
#pragma once
#include <chrono>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "common/protocol.h"
#include "common/task_files.h"
#include "worker_pool.h"
#include "worker_process.h"

namespace talus::orch {

using PoolClock = std::chrono::steady_clock;

inline double seconds_since(PoolClock::time_point t) {
  return std::chrono::duration<double>(PoolClock::now() - t).count();
}

// [s] How long a worker is given to exit once told to: after SIGKILL (only the reaping is left),
// after its pipe closed on its own (it is already ending), after a `shutdown` (it answers
// between two steps of a run).
inline constexpr double kGraceKilled = 1.0;
inline constexpr double kGraceEnded = 2.0;
inline constexpr double kGraceShutdown = 5.0;
inline constexpr double kShortestWait = 0.01;  // [s] an idle slot never spins faster than this
inline constexpr double kStoreRetryMax = 5;     // [s] between two tries to store while the store cannot write
inline constexpr std::size_t kLogExcerpt = 200;  // characters of a bad line quoted in the log

// A claimed job's phase until its worker's first progress line.
inline constexpr const char* kPhaseStarting = "starting";

// Whether a job in this phase may still be preparing its sample (deposited, or loaded from the
// cache): its worker has not said `impact` (nor another scene's phase) yet.
inline bool preparing_sample(const std::string& phase) {
  return phase == kPhaseStarting || phase == protocol::kPhaseReceived || phase == protocol::kPhaseDeposition;
}

struct WorkerPool::Slot {
  int index = 0;
  std::string name;
  std::thread thread;
  WakePipe wake;  // poked by stop() and cancel_jobs()

  // Owned by the slot thread (the pid is readable by any).
  WorkerProcess process;
  int spawn_failures = 0;
  int claim_failures = 0;  // claims in a row the store could not answer (backoff)

  mutable std::mutex mutex;  // guards what status() reads, and cancel_requests
  bool busy = false;
  std::string held_sample, engine;
  int restarts = 0;
  Live live;
  std::set<std::string> cancel_requests;
};

// The attempt a slot runs, as run_job follows it.
struct WorkerPool::Run {
  explicit Run(const Claim& c) : claim(c), wire_id(common::attempt_wire_id(c.job, c.attempt)) {}
  const Claim& claim;
  std::string wire_id;  // "<job>#<attempt>": a late answer of an earlier attempt is not ours
  PoolClock::time_point started = PoolClock::now();
  PoolClock::time_point last_line = PoolClock::now();  // the hang clock
  bool reached = false;  // a line of the worker about this run came (it has the run)
  std::string last_mark;                               // what the last line about the job said
  std::optional<PoolClock::time_point> cancel_sent;
};

}  // namespace talus::orch
