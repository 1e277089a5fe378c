// The run of one claimed job on a slot's worker (worker_pool.h): send `run`, then until the
// attempt ends follow shutdown and cancel requests, read the worker's lines within the progress
// timeout and handle each message type. Every path ends the attempt with exactly one of
// Store::complete, Store::fail or Store::requeue (backend.h).
#include <spdlog/spdlog.h>

#include "answer.h"
#include "store_error.h"
#include "worker_pool.h"
#include "worker_pool_slot.h"

namespace talus::orch {

using protocol::ErrorCode;

void WorkerPool::run_job(Slot& slot, const Claim& claim) {
  Run run(claim);
  spdlog::debug("worker {}: job {} attempt {}", slot.name, claim.job, claim.attempt);
  const json message = {{"type", protocol::kRun}, {"job", run.wire_id}, {"scene", claim.scene}};
  if (!slot.process.send(message.dump())) {
    const std::string how = reap(slot, true, kGraceKilled);
    count(&PoolCounters::crashed);
    give_back(slot, claim, how);
    return;
  }
  for (;;) {
    if (stopping_) {  // talusd shuts down: the attempt goes back to the queue, not counted
      slot.process.send(json({{"type", protocol::kShutdown}}).dump());
      reap(slot, false, kGraceShutdown);
      until_stored([&] {
        store_.requeue(claim.job, claim.attempt, "talusd shut down", now_seconds());
        return Ended::not_stored;
      });
      return;
    }
    if (follow_cancel(slot, run) == Step::finished) return;
    if (read_message(slot, run) == Step::finished) return;
  }
}

// Sends `cancel` once the job's campaign was cancelled; kills the worker when it has not
// answered within the grace period.
WorkerPool::Step WorkerPool::follow_cancel(Slot& slot, Run& run) {
  bool wanted;
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    wanted = slot.cancel_requests.count(run.claim.job) > 0;
  }
  if (wanted && !run.cancel_sent) {
    slot.process.send(json({{"type", protocol::kCancel}, {"job", run.wire_id}}).dump());
    run.cancel_sent = PoolClock::now();
    spdlog::info("worker {}: cancel sent for job {}", slot.name, run.claim.job);
  }
  if (!run.cancel_sent || seconds_since(*run.cancel_sent) <= options_.cancel_grace) return Step::more;
  reap(slot, true, kGraceKilled);
  until_stored([&] {
    store_.fail(run.claim.job, run.claim.attempt, protocol::name(ErrorCode::cancelled),
                "killed: no answer to cancel within the grace period", std::nullopt, now_seconds());
    return Ended::not_stored;
  });
  count(&PoolCounters::cancelled);
  return Step::finished;
}

// One line from the worker within what is left of the progress timeout: a hung or ended worker
// fails the attempt; a message is handled.
WorkerPool::Step WorkerPool::read_message(Slot& slot, Run& run) {
  std::string line;
  const double left = options_.progress_timeout - seconds_since(run.last_line);
  switch (slot.process.read_line(std::max(0.0, left), line, slot.wake)) {
    case WorkerProcess::Read::woken: return Step::more;  // a shutdown or cancel to look at
    case WorkerProcess::Read::timeout: {
      const std::string how = reap(slot, true, kGraceKilled);
      count(&PoolCounters::hung);
      record_failure(run.claim, ErrorCode::timeout,
                     "no progress from the worker within " + std::to_string(int(options_.progress_timeout)) +
                         " s (killed, " + how + ")");
      return Step::finished;
    }
    case WorkerProcess::Read::eof: {
      const std::string how = reap(slot, false, kGraceEnded);
      count(&PoolCounters::crashed);
      if (!run.reached) {  // it died before it had the run: not the job's doing
        give_back(slot, run.claim, how);
        return Step::finished;
      }
      record_failure(run.claim, ErrorCode::worker_crashed, "the worker " + how + " while running the job");
      return Step::finished;
    }
    case WorkerProcess::Read::line: break;
  }
  json msg;
  try {
    msg = json::parse(line);
  } catch (const std::exception&) {
    spdlog::warn("worker {}: not JSON: {}", slot.name, line.substr(0, kLogExcerpt));
    return Step::more;
  }
  return handle_message(slot, run, msg, line);
}

// A message about our attempt: progress goes on, result and error end it. Anything else (a line
// about an earlier attempt, an unknown type) is ignored.
WorkerPool::Step WorkerPool::handle_message(Slot& slot, Run& run, const json& msg, const std::string& line) {
  const std::string type = msg.value("type", "");
  const bool ours = msg.contains("job") && msg["job"].is_string() && msg["job"] == run.wire_id;
  auto ignore = [&] {
    spdlog::debug("worker {}: ignored line: {}", slot.name, line.substr(0, kLogExcerpt));
    return Step::more;
  };
  if (!ours) return ignore();
  run.reached = true;
  // The hang clock restarts on any line about the job except a progress line that repeats the
  // last one (a worker whose heartbeat goes on while its run is stuck is hung too).
  const bool progress = type == protocol::kProgress;
  const std::string mark = progress ? msg.value("phase", "") + "/" + msg["time"].dump() : type;
  if (!progress || mark != run.last_mark) run.last_line = PoolClock::now();
  run.last_mark = mark;
  if (progress) {
    on_progress(slot, run, msg);
    return Step::more;
  }
  if (type == protocol::kResult) {
    on_result(run, msg);
    return Step::finished;
  }
  if (type == protocol::kError) {
    on_error(run, msg);
    return Step::finished;
  }
  return ignore();
}

void WorkerPool::on_progress(Slot& slot, const Run& run, const json& msg) {
  bool prepared = false;  // the sample is now in the cache: a slot waiting for it may claim
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    const std::string phase = msg.value("phase", "");
    prepared = preparing_sample(slot.live.phase) && !preparing_sample(phase);
    slot.live.phase = phase;
    slot.live.fraction = msg.value("fraction", 0.0);
    slot.live.time = msg.value("time", 0.0);
    slot.live.rate = msg.value("particle_steps_per_s", 0.0);
    slot.live.wall = seconds_since(run.started);
  }
  if (prepared) notify();
}

// The worker died idle, between its last check and this job, or after the job was sent but
// before it said it had it: the job never ran on it, so its attempt goes back uncounted (only a
// job's own run may use its attempts).
void WorkerPool::give_back(Slot& slot, const Claim& claim, const std::string& how) {
  spdlog::warn("worker {}: gone before job {} reached it ({}); the job goes back to the queue", slot.name, claim.job,
               how);
  until_stored([&] {
    store_.requeue(claim.job, claim.attempt, "the worker was gone before the job reached it (" + how + ")",
                   now_seconds());
    return Ended::not_stored;
  });
}

void WorkerPool::on_result(const Run& run, const json& msg) {
  tally(until_stored([&] { return store_answer(store_, retry_, run.claim.job, run.claim.attempt, msg, false); }));
}

void WorkerPool::on_error(const Run& run, const json& msg) {
  tally(until_stored(
      [&] { return store_answer(store_, retry_, run.claim.job, run.claim.attempt, msg, bool(run.cancel_sent)); }));
}

// Stores a failed attempt: queued again after the backoff, or failed for good (RetryPolicy).
void WorkerPool::record_failure(const Claim& c, ErrorCode error, const std::string& message) {
  tally(until_stored([&] { return store_failure(store_, retry_, c.job, c.attempt, error, message); }));
}

// `store` until the store takes it: while it cannot write (disk full, read-only), the slot holds
// what it has and tries again, waiting longer each time (up to kStoreRetryMax). Given up only
// when talusd stops: the attempt is then still `running` in the store, and the next start
// requeues it (recomputed, never lost nor stored twice).
Ended WorkerPool::until_stored(const std::function<Ended()>& store) {
  double wait = kShortestWait;
  for (;;) {
    try {
      return store();
    } catch (const StoreError& e) {
      if (stopping_) {
        spdlog::warn("the store could not take an attempt's end before shutdown ({}); requeued at the next start",
                     e.what());
        return Ended::not_stored;
      }
      wait = std::min(kStoreRetryMax, wait * 2);
      std::unique_lock<std::mutex> lock(work_mutex_);
      work_cv_.wait_for(lock, std::chrono::duration<double>(wait), [&] { return stopping_.load(); });
    }
  }
}

void WorkerPool::tally(Ended e) {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  orch::tally(counters_, e);
}

}  // namespace talus::orch
