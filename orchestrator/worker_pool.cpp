// The local worker pool (worker_pool.h): the slots, their supervisor loop and its steps up to
// the claim. The run of one claimed job (run, progress, result, error, cancel, hang) is in
// worker_pool_run.cpp.
#include "worker_pool.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pilot_store.h"
#include "store_error.h"
#include "worker_pool_slot.h"

namespace talus::orch {

WorkerPool::WorkerPool(Store& store, PoolOptions options)
    : store_(store),
      options_(std::move(options)),
      retry_{options_.max_attempts, options_.backoff, options_.backoff_max} {
  options_.workers = std::max(1, options_.workers);
  for (int i = 0; i < options_.workers; ++i) {
    auto s = std::make_unique<Slot>();
    s->index = i;
    s->name = "w" + std::to_string(i);
    slots_.push_back(std::move(s));
  }
}

WorkerPool::~WorkerPool() { stop(); }

void WorkerPool::start() {
  for (auto& s : slots_) {
    Slot* slot = s.get();
    slot->thread = std::thread([this, slot] { supervise(*slot); });
  }
}

void WorkerPool::stop() {
  if (!stopping_.exchange(true)) {
    notify();
    for (auto& s : slots_) s->wake.poke();
  }
  for (auto& s : slots_)
    if (s->thread.joinable()) s->thread.join();
}

void WorkerPool::notify() {
  {
    std::lock_guard<std::mutex> lock(work_mutex_);
    ++work_generation_;
  }
  work_cv_.notify_all();
}

void WorkerPool::wait_for_work(double seconds) {
  std::unique_lock<std::mutex> lock(work_mutex_);
  const std::uint64_t g = work_generation_;
  work_cv_.wait_for(lock, std::chrono::duration<double>(std::max(kShortestWait, seconds)),
                    [&] { return stopping_ || work_generation_ != g; });
}

void WorkerPool::cancel_jobs(const std::vector<std::string>& jobs) {
  const std::set<std::string> wanted(jobs.begin(), jobs.end());
  for (auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->busy && wanted.count(s->live.job)) {
      s->cancel_requests.insert(s->live.job);
      s->wake.poke();
    }
  }
}

std::vector<SlotStatus> WorkerPool::status() const {
  std::vector<SlotStatus> out;
  for (const auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    SlotStatus st;
    st.slot = s->index;
    st.pid = s->process.pid();
    st.busy = s->busy;
    st.sample = s->held_sample;
    st.engine = s->engine;
    st.restarts = s->restarts;
    st.live = s->live;
    out.push_back(st);
  }
  return out;
}

std::map<std::string, Live> WorkerPool::live() const {
  std::map<std::string, Live> out;
  for (const auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->busy) out[s->live.job] = s->live;
  }
  return out;
}

PoolCounters WorkerPool::counters() const {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  return counters_;
}

void WorkerPool::count(std::uint64_t PoolCounters::*field) {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  ++(counters_.*field);
}

WorkerPool::SamplesInUse WorkerPool::samples_in_use(const Slot& except) const {
  SamplesInUse out;
  for (const auto& s : slots_) {
    if (s.get() == &except) continue;
    std::lock_guard<std::mutex> lock(s->mutex);
    if (!s->busy || s->held_sample.empty()) continue;
    out.busy.insert(s->held_sample);
    if (preparing_sample(s->live.phase)) out.preparing.insert(s->held_sample);
  }
  return out;
}

// --- the supervisor ------------------------------------------------------------------------------

void WorkerPool::supervise(Slot& slot) {
  while (!stopping_) {
    try {
      supervise_once(slot);
    } catch (const std::exception& e) {  // never the end of the slot (nor of talusd)
      spdlog::error("worker {}: {}", slot.name, e.what());
      wait_for_work(options_.idle_poll);
    }
  }
  retire_worker(slot);
}

// One round of a slot: a live worker, a job claimed and run, or a wait.
void WorkerPool::supervise_once(Slot& slot) {
  {
    slot.wake.drain();
    if (!ensure_worker(slot)) return;
    bool store_failed = false;
    const std::optional<Claim> claim = claim_job(slot, &store_failed);
    if (store_failed) {
      // The store cannot write (disk full, read-only): try again later, not every few ms.
      slot.claim_failures = std::min(slot.claim_failures + 1, 10);
      wait_for_work(std::min(options_.idle_poll, kShortestWait * std::pow(2.0, slot.claim_failures)));
      return;
    }
    slot.claim_failures = 0;
    if (!claim) {
      wait_idle();
      return;
    }
    run_job(slot, *claim);
    finish(slot);
  }
}

// A live worker on the slot: the one it has, else a new one (after a backoff when starting
// failed). A worker found dead while idle is replaced here, before it could be given a job.
bool WorkerPool::ensure_worker(Slot& slot) {
  if (slot.process.running() && slot.process.exited()) {
    const std::string how = reap(slot, false, 0);
    count(&PoolCounters::crashed);
    spdlog::warn("worker {}: {} while idle; starting another", slot.name, how);
  }
  if (slot.process.running()) return true;
  if (!start_worker(slot)) {
    ++slot.spawn_failures;
    wait_for_work(respawn_delay(slot.spawn_failures));
    return false;
  }
  slot.spawn_failures = 0;
  return true;
}

bool WorkerPool::start_worker(Slot& slot) {
  std::vector<std::string> argv = {options_.engine, "worker", "--threads",
                                   std::to_string(std::max(1, options_.threads_per_worker))};
  if (!options_.cache_dir.empty()) {
    argv.push_back("--cache");
    argv.push_back(options_.cache_dir);
  }
  if (!options_.outputs_dir.empty()) {
    argv.push_back("--outputs");
    argv.push_back(options_.outputs_dir);
  }
  const std::string log =
      options_.log_dir.empty() ? "" : options_.log_dir + "/worker-" + std::to_string(slot.index) + ".log";
  if (!slot.process.spawn(argv, log)) return false;
  const pid_t pid = slot.process.pid();
  const std::string why = check_hello(slot);
  if (!why.empty()) {
    const std::string how = reap(slot, true, kGraceKilled);
    spdlog::error("worker {}: {} cannot start ({}; {}); see its log", slot.name, options_.engine, why, how);
    count(&PoolCounters::spawn_failures);
    return false;
  }
  count(&PoolCounters::spawned);
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    ++slot.restarts;
  }
  spdlog::info("worker {}: pid {} ready", slot.name, pid);
  return true;
}

// Reads the new worker's first line: "" when it is a hello of our protocol version (its engine
// build is kept), else why not.
std::string WorkerPool::check_hello(Slot& slot) {
  const auto t0 = PoolClock::now();
  auto elapsed = [&] { return seconds_since(t0); };
  std::string line;
  WorkerProcess::Read r;
  do {
    r = slot.process.read_line(options_.hello_timeout - elapsed(), line, slot.wake);
  } while (r == WorkerProcess::Read::woken && !stopping_ && elapsed() < options_.hello_timeout);
  if (r != WorkerProcess::Read::line)
    return r == WorkerProcess::Read::timeout ? "no hello within the timeout" : "no hello";
  try {
    const json hello = json::parse(line);
    if (hello.value("type", "") != protocol::kHello) return "first line is not a hello: " + line.substr(0, kLogExcerpt);
    if (hello.value("protocol", 0) != protocol::kVersion)
      return "protocol " + hello["protocol"].dump() + " (this talusd speaks " + std::to_string(protocol::kVersion) +
             ")";
    std::lock_guard<std::mutex> lock(slot.mutex);
    slot.engine = hello.value("engine", "");
    return "";
  } catch (const std::exception& e) {
    return std::string("hello is not JSON: ") + e.what();
  }
}

// The next job for this slot, marked busy with it in the same step for the other slots.
std::optional<Claim> WorkerPool::claim_job(Slot& slot, bool* store_failed) {
  std::string held;
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    held = slot.held_sample;
  }
  std::lock_guard<std::mutex> serial(claim_mutex_);
  std::optional<Claim> claim;
  try {
    const SamplesInUse in_use = samples_in_use(slot);
    claim = store_.claim(slot.name, held, in_use.busy, now_seconds(), in_use.preparing);
  } catch (const StoreError& e) {
    // Logged by the store once per change (database.h); here only at debug, once per try.
    spdlog::debug("worker {}: claiming a job: {}", slot.name, e.what());
    *store_failed = true;
  } catch (const std::exception& e) {
    spdlog::error("worker {}: claiming a job: {}", slot.name, e.what());
    *store_failed = true;
  }
  if (claim) {
    std::lock_guard<std::mutex> lock(slot.mutex);
    slot.busy = true;
    slot.held_sample = claim->sample;  // the worker loads it for this job
    slot.live = {claim->job, claim->campaign, kPhaseStarting, 0, 0, 0, 0, claim->attempt};
    slot.cancel_requests.clear();
  }
  return claim;
}

// Nothing ready: wait for a notify, the end of the earliest backoff, or the idle poll.
void WorkerPool::wait_idle() {
  double wait = options_.idle_poll;
  try {
    const double next = store_.next_ready();
    if (std::isfinite(next)) wait = std::clamp(next - now_seconds(), kShortestWait, options_.idle_poll);
  } catch (...) {
    // the store cannot answer now: poll again later
  }
  wait_for_work(wait);
}

void WorkerPool::finish(Slot& slot) {
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    slot.busy = false;
    slot.live = {};
  }
  // The job may have been the last run of a campaign's pilot (fidelity mode auto): its jobs
  // start now. A failure here is the pilot's, never the job's (already stored); the next job's
  // end or the next start tries again.
  try {
    for (const std::string& id : start_piloted_campaigns(store_)) spdlog::info("campaign {}: pilot over, jobs queued", id);
  } catch (const std::exception& e) {
    spdlog::error("starting the campaigns whose pilot is over: {}", e.what());
  }
  notify();  // a slot may now take the sample this one leaves (or a piloted campaign's jobs)
}

// Daemon shutdown: an idle worker is asked to exit.
void WorkerPool::retire_worker(Slot& slot) {
  slot.process.send(json({{"type", protocol::kShutdown}}).dump());
  reap(slot, false, kGraceShutdown);
}

// Ends the slot's worker; the sample it held goes with it.
std::string WorkerPool::reap(Slot& slot, bool kill, double grace) {
  const std::string how = slot.process.reap(kill, grace);
  std::lock_guard<std::mutex> lock(slot.mutex);
  slot.held_sample.clear();
  return how;
}

}  // namespace talus::orch
