// The Slurm backend (slurm_backend.h).
#include "slurm_backend.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "answer.h"
#include "command.h"
#include "cost_model.h"
#include "common/task_files.h"
#include "pilot_store.h"
#include "records.h"

namespace talus::orch {

namespace fs = std::filesystem;
using protocol::ErrorCode;

namespace {

constexpr const char* kAnswers = "answers";
constexpr const char* kManifest = "manifest.jsonl";
constexpr const char* kScript = "task.sh";
// The worker name of a claim (jobs.worker): the backend, then the task once submitted.
constexpr const char* kClaimer = kSlurmBackend;
// In the message of an attempt whose task Slurm ended at its time limit: how the next attempt's
// limit counts them (time_limits_hit).
constexpr const char* kTimeLimitHit = "hit its time limit";

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A path inside single quotes for sh.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

fs::path answer_path(const BatchTask& t) { return fs::path(t.dir) / kAnswers / common::task_answer_name(t.job, t.attempt); }
fs::path exit_path(const BatchTask& t) { return fs::path(t.dir) / kAnswers / ("exit-" + std::to_string(t.task)); }

// The script every task of an array runs: its manifest line through `talus-engine task`, then
// its exit status into exit-<index> (absent when the task was killed: a node failure, scancel
// or the time limit).
std::string task_script(const SlurmOptions& o, const std::string& dir, const std::string& cache) {
  const std::string answers = dir + "/" + kAnswers;
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# One task of a talusd job array: manifest line $SLURM_ARRAY_TASK_ID (talus-engine task).\n"
    << quoted(o.engine) << " task " << quoted(dir + "/" + kManifest) << " --results " << quoted(answers)
    << " --cache " << quoted(cache) << " --threads " << o.slurm.cpus_per_task
    << (o.outputs_dir.empty() ? std::string() : " --outputs " + quoted(o.outputs_dir)) << "\n"
    << "status=$?\n"
    << "echo $status > " << quoted(answers) << "/exit-$SLURM_ARRAY_TASK_ID.tmp && mv " << quoted(answers)
    << "/exit-$SLURM_ARRAY_TASK_ID.tmp " << quoted(answers) << "/exit-$SLURM_ARRAY_TASK_ID\n"
    << "exit $status\n";
  return s.str();
}

}  // namespace

SlurmBackend::SlurmBackend(Store& store, SlurmOptions options)
    : store_(store), options_(std::move(options)), retry_{options_.max_attempts, options_.backoff, options_.backoff_max} {
  if (options_.cache_dir.empty()) options_.cache_dir = (fs::path(options_.spool) / "cache").string();
  options_.poll_interval = std::max(options_.poll_interval, kMinPollInterval);
  options_.progress_timeout = std::max(options_.progress_timeout, common::kTaskProgressTimeoutFloor);
  // Before talusd serves: the first dry run already shares the work over the cluster's slots.
  std::string error;
  if (const std::optional<int> cpus = sinfo_cpus(options_.slurm, &error)) {
    slots_ = std::max(1, *cpus / std::max(1, options_.slurm.cpus_per_task));
    spdlog::info("slurm: the partition has {} CPUs: {} tasks at once", *cpus, slots_.load());
  } else {
    spdlog::warn("slurm: sinfo: {} (the cost model assumes --max-in-flight tasks at once)", error);
  }
}

SlurmBackend::~SlurmBackend() { stop(); }

int SlurmBackend::size() const {
  const int slots = slots_.load();
  return slots > 0 ? std::min(slots, options_.max_in_flight) : options_.max_in_flight;
}

void SlurmBackend::start() {
  fs::create_directories(fs::path(options_.spool) / "arrays");
  fs::create_directories(options_.cache_dir);

  // Re-adoption: the attempts a previous talusd submitted and that are still running in the store.
  std::lock_guard<std::mutex> lock(mutex_);
  for (const BatchTask& t : store_.batch().running()) {
    Flight f;
    f.task = t;
    if (const auto row = store_.job(t.job)) f.campaign = row->campaign;
    f.live = {t.job, f.campaign, "queued", 0, 0, 0, 0, t.attempt};
    flight_[t.job] = f;
    // Cancelled while no talusd was there to scancel: done now.
    if (const auto c = store_.campaign(f.campaign); c && c->cancelled) wanted_cancels_.insert(t.job);
  }
  if (!flight_.empty()) spdlog::info("slurm: {} tasks of the previous talusd re-adopted", flight_.size());
  thread_ = std::thread([this] { loop(); });
}

void SlurmBackend::stop() {
  stopping_ = true;
  notify();
  if (thread_.joinable()) thread_.join();
}

void SlurmBackend::notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    notified_ = true;
  }
  cv_.notify_all();
}

void SlurmBackend::cancel_jobs(const std::vector<std::string>& jobs) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    wanted_cancels_.insert(jobs.begin(), jobs.end());
  }
  notify();
}

std::vector<SlotStatus> SlurmBackend::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<SlotStatus> out;
  int i = 0;
  for (const auto& [job, f] : flight_) {
    SlotStatus s;
    s.slot = i++;
    s.busy = true;
    s.engine = kSlurmBackend;
    s.task = slurm_task_id(f.task.batch_job, f.task.task);
    s.task_state = f.seen.state.empty() ? "SUBMITTED" : f.seen.state;  // submitted, not yet seen by squeue
    s.node = f.seen.node;
    s.live = f.live;
    out.push_back(s);
  }
  return out;
}

std::map<std::string, Live> SlurmBackend::live() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, Live> out;
  for (const auto& [job, f] : flight_)
    if (f.seen.state == "RUNNING") out[job] = f.live;
  return out;
}

SchedulerGauges SlurmBackend::scheduler() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SchedulerGauges g;
  g.present = true;
  g.submitted = int(flight_.size());
  for (const auto& [job, f] : flight_) {
    g.pending += f.seen.state == "PENDING";
    g.running += f.seen.state == "RUNNING";
  }
  g.poll_seconds = poll_seconds_;
  return g;
}

PoolCounters SlurmBackend::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void SlurmBackend::tally_locked(Ended e) {
  std::lock_guard<std::mutex> lock(mutex_);
  tally(counters_, e);
}

void SlurmBackend::count(std::uint64_t PoolCounters::*field) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++(counters_.*field);
}

void SlurmBackend::loop() {
  while (!stopping_) {
    try {
      ingest();
      const double now = now_seconds();
      if (now >= next_poll_) {
        poll();
        next_poll_ = now_seconds() + options_.poll_interval;
      }
      send_cancels();
      if (now >= next_submit_) submit();
    } catch (const std::exception& e) {
      spdlog::error("slurm backend: {}", e.what());
    }
    // Answers are files: looked for every second; squeue at the poll interval.
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::seconds(1), [&] { return notified_ || stopping_.load(); });
    notified_ = false;
  }
}

void SlurmBackend::ingest() {
  std::vector<Flight> snapshot;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [job, f] : flight_) snapshot.push_back(f);
  }
  bool ended = false;
  for (Flight& f : snapshot) {
    const fs::path p = answer_path(f.task);
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      read_progress(f);
      continue;
    }
    if (!ingest_answer(f, p.string())) continue;
    ended = true;
    std::lock_guard<std::mutex> lock(mutex_);
    // Its final state is still to see (the next polls: settling_).
    if (const auto it = flight_.find(f.task.job); it != flight_.end() && !slurm_final(it->second.task.state))
      settling_[slurm_task_id(f.task.batch_job, f.task.task)] = it->second.task;
    flight_.erase(f.task.job);
  }
  if (ended) after_end();
}

// Stores the answer of one attempt; true once it is dealt with (the file is then removed).
bool SlurmBackend::ingest_answer(Flight& f, const std::string& path) {
  // The task renames a whole file into place, so a file that is no answer of this attempt is a
  // foreign one: set aside (<file>.rejected), and the task resolved as if it had left none.
  auto reject = [&](const std::string& why) {
    spdlog::warn("slurm: {}: {}; set aside, the task is resolved without it", path, why);
    std::error_code ec;
    fs::rename(path, path + ".rejected", ec);
    return false;
  };
  nlohmann::json msg;
  try {
    msg = nlohmann::json::parse(read_file(path));
  } catch (const std::exception& e) {
    return reject(std::string("not an answer (") + e.what() + ")");
  }
  const std::string wire = common::attempt_wire_id(f.task.job, f.task.attempt);
  if (!msg.is_object() || msg.value("job", "") != wire) return reject("answers another attempt than " + wire);
  bool cancel_asked;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancel_asked = flight_.count(f.task.job) && flight_[f.task.job].cancel_asked;
  }
  tally_locked(store_answer(store_, retry_, f.task.job, f.task.attempt, msg, cancel_asked));
  std::error_code ec;
  fs::remove(path, ec);
  return true;
}

void SlurmBackend::read_progress(Flight& f) {
  const fs::path p = fs::path(f.task.dir) / kAnswers / common::task_progress_name(f.task.job, f.task.attempt);
  std::error_code ec;
  if (!fs::exists(p, ec)) return;
  try {
    const nlohmann::json m = nlohmann::json::parse(read_file(p));
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = flight_.find(f.task.job);
    if (it == flight_.end()) return;
    Live& l = it->second.live;
    const std::string mark = m.value("phase", "") + "/" + m.value("time", nlohmann::json(0)).dump();
    if (mark != it->second.progress_mark) {
      it->second.progress_mark = mark;
      it->second.progress_at = now_seconds();
    }
    l.phase = m.value("phase", "");
    l.fraction = m.value("fraction", 0.0);
    l.time = m.value("time", 0.0);
    l.rate = m.value("particle_steps_per_s", 0.0);
    l.wall = m.value("wall", 0.0);
  } catch (const std::exception&) {
    // rewritten while read (the progress file is replaced, not synced): the next round reads it
  }
}

void SlurmBackend::poll() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (flight_.empty() && settling_.empty()) return;
  }
  std::string error;
  const double t0 = now_seconds();
  const auto tasks = squeue_tasks(options_.slurm, &error);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    poll_seconds_ = now_seconds() - t0;
  }
  if (!tasks) {
    spdlog::warn("slurm: squeue: {} (nothing resolved this poll)", error);
    return;
  }
  const double now = now_seconds();
  last_seen_ = *tasks;
  last_seen_at_ = now;
  std::vector<Flight> missing;
  std::vector<std::string> hung;
  std::vector<BatchTask> seen;  // tasks whose state or node changed, for the store
  // What squeue says of `t`, when it changed: into `t` and `seen`.
  auto note = [&](BatchTask& t, const SlurmTaskState& s) {
    if (s.state == t.state && (s.node.empty() || s.node == t.node)) return;
    t.state = s.state;
    if (!s.node.empty()) t.node = s.node;
    t.seen = now;
    seen.push_back(t);
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [job, f] : flight_) {
      const auto it = tasks->find(slurm_task_id(f.task.batch_job, f.task.task));
      const bool listed = it != tasks->end();
      if (listed) {
        f.seen = it->second;
        note(f.task, f.seen);
      }
      if (listed && !slurm_final(f.seen.state)) {  // pending, running, requeued: wait
        f.over_since = -1;
        if (f.seen.state != "RUNNING") {
          f.running_since = -1;  // a requeued task starts over
          continue;
        }
        if (f.live.phase == "queued") f.live.phase = "started";
        if (f.running_since < 0) f.running_since = now;
        if (!f.hung && now - std::max(f.running_since, f.progress_at) > options_.progress_timeout) {
          f.hung = true;
          hung.push_back(slurm_task_id(f.task.batch_job, f.task.task));
        }
        continue;
      }
      // Ended (or forgotten): its answer, written before the task ends, normally is there already;
      // the grace covers a shared filesystem that shows it late.
      if (f.over_since < 0) f.over_since = now;
      if (now - f.over_since >= options_.answer_grace) missing.push_back(f);
    }
  }
  // Tasks whose answer came before squeue showed them ended: their final state, then let go (or
  // let go unseen once squeue forgot them).
  for (auto it = settling_.begin(); it != settling_.end();) {
    const auto t = tasks->find(it->first);
    if (t != tasks->end()) note(it->second, t->second);
    if (t == tasks->end() || slurm_final(t->second.state)) {
      it = settling_.erase(it);
    } else {
      ++it;
    }
  }
  if (!hung.empty()) {
    spdlog::warn("slurm: {} tasks without progress for {:.0f} s: scancelled", hung.size(), options_.progress_timeout);
    if (!scancel_tasks(options_.slurm, hung, &error)) {
      spdlog::warn("slurm: scancel: {} (tried again at the next poll)", error);
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& [job, f] : flight_)
        if (std::find(hung.begin(), hung.end(), slurm_task_id(f.task.batch_job, f.task.task)) != hung.end()) f.hung = false;
    }
  }
  ask_accounting(missing, now, seen);
  store_.batch().note_seen(seen);
  for (Flight& f : missing) resolve_missing(f);
  if (!missing.empty()) after_end();
}

// The tasks squeue forgot before it showed them ended: their final state from sacct, in one
// call, when the cluster keeps accounting (asked once; without accounting, never again).
void SlurmBackend::ask_accounting(std::vector<Flight>& missing, double now, std::vector<BatchTask>& seen) {
  if (!accounting_) return;
  std::vector<std::string> ids;
  for (const Flight& f : missing)
    if (!slurm_final(f.seen.state)) ids.push_back(slurm_task_id(f.task.batch_job, f.task.task));
  if (ids.empty()) return;
  std::string error;
  bool none = false;
  const auto found = sacct_tasks(options_.slurm, ids, &none, &error);
  if (!found) {
    if (none) {
      accounting_ = false;
      spdlog::info("slurm: the cluster keeps no accounting: tasks squeue forgot are resolved from their files");
    } else {
      spdlog::warn("slurm: sacct: {} (those tasks are resolved from their files)", error);
    }
    return;
  }
  for (Flight& f : missing) {
    const auto it = found->find(slurm_task_id(f.task.batch_job, f.task.task));
    if (it == found->end() || !slurm_final(it->second.state)) continue;
    f.seen = it->second;
    f.seen_by_sacct = true;
    f.task.state = f.seen.state;
    if (!f.seen.node.empty()) f.task.node = f.seen.node;
    f.task.seen = now;
    seen.push_back(f.task);
  }
}

// Slurm no longer lists the task and no answer came within the grace.
void SlurmBackend::resolve_missing(Flight& f) {
  std::error_code ec;
  if (fs::exists(answer_path(f.task), ec)) return;  // it came after all: the next ingest stores it
  const std::string exit_status = trimmed(read_file(exit_path(f.task)));
  const std::string id = slurm_task_id(f.task.batch_job, f.task.task);
  const bool final = slurm_final(f.seen.state);
  const std::string where = f.seen.node.empty() ? "" : " on " + f.seen.node;
  const std::string last = f.seen.state.empty() ? "never seen by squeue"
                           : final              ? (f.seen_by_sacct ? "sacct: " : "Slurm: ") + f.seen.state + where +
                                         (f.seen.reason.empty() ? "" : " (" + f.seen.reason + ")")
                                                : "last seen " + f.seen.state + where + ", then forgotten by Slurm";
  const std::string how = exit_status.empty() ? "no exit file: the task was killed (node failure, scancel or time limit)"
                                              : "talus-engine task exited with " + exit_status;
  bool cancel_asked;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancel_asked = flight_.count(f.task.job) && flight_[f.task.job].cancel_asked;
  }
  const std::string message = "Slurm task " + id + " ended without an answer (" + last + "; " + how + ")";
  if (f.hung) {
    count(&PoolCounters::hung);
    record_failure(f, ErrorCode::timeout,
                   "no progress from Slurm task " + id + " within " + std::to_string(int(options_.progress_timeout)) +
                       " s: scancelled (" + last + "; " + how + ")");
  } else if (cancel_asked) {
    if (store_.fail(f.task.job, f.task.attempt, protocol::name(ErrorCode::cancelled), "scancelled: " + message,
                    std::nullopt, now_seconds()))
      count(&PoolCounters::cancelled);
  } else if (f.seen.state == "TIMEOUT") {
    // One retry at twice the limit (submit); a second time limit fails the job.
    const std::string why = "Slurm task " + id + " " + kTimeLimitHit + " (" + last + ")";
    if (time_limits_hit(f.task.job) >= 1) {
      if (store_.fail(f.task.job, f.task.attempt, protocol::name(ErrorCode::timeout),
                      why + "; it hit the doubled limit too: not retried", std::nullopt, now_seconds()))
        count(&PoolCounters::failed);
    } else {
      record_failure(f, ErrorCode::timeout, why + "; retried at twice the limit");
    }
  } else {
    count(&PoolCounters::crashed);
    record_failure(f, ErrorCode::worker_crashed, message);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  flight_.erase(f.task.job);
}

void SlurmBackend::record_failure(const Flight& f, ErrorCode code, const std::string& message) {
  tally_locked(store_failure(store_, retry_, f.task.job, f.task.attempt, code, message));
}

void SlurmBackend::send_cancels() {
  std::vector<std::string> ids;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& job : wanted_cancels_) {
      auto it = flight_.find(job);
      if (it == flight_.end() || it->second.cancel_sent) continue;
      it->second.cancel_asked = true;
      ids.push_back(slurm_task_id(it->second.task.batch_job, it->second.task.task));
    }
    wanted_cancels_.clear();
  }
  if (ids.empty()) return;
  std::string error;
  if (!scancel_tasks(options_.slurm, ids, &error)) {
    spdlog::warn("slurm: scancel of {} tasks: {} (tried again)", ids.size(), error);
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [job, f] : flight_)
      if (f.cancel_asked && !f.cancel_sent) wanted_cancels_.insert(job);
    return;
  }
  spdlog::info("slurm: scancel of {} tasks", ids.size());
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [job, f] : flight_)
    if (f.cancel_asked) f.cancel_sent = true;
}

void SlurmBackend::submit() {
  int room;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    room = std::min(options_.max_array, options_.max_in_flight - int(flight_.size()));
  }
  std::vector<Claim> claims;
  while (int(claims.size()) < room) {
    std::optional<Claim> c = store_.claim(kClaimer, "", {}, now_seconds());
    if (!c) break;
    claims.push_back(std::move(*c));
  }
  if (claims.empty()) return;
  // Group by time limit: one array each.
  std::map<int, std::vector<Claim>> by_limit;
  std::optional<CostModel> model;  // read only when a limit is to be predicted
  std::map<std::string, std::pair<std::optional<CampaignRow>, std::vector<CaseSpec>>> campaigns;
  for (Claim& c : claims) {
    int limit = options_.slurm.time_limit_minutes;
    if (limit <= 0) {
      auto it = campaigns.find(c.campaign);
      if (it == campaigns.end())
        it = campaigns.emplace(c.campaign, std::make_pair(store_.campaign(c.campaign), store_.cases(c.campaign))).first;
      const auto& [row, cases] = it->second;
      const std::optional<JobRow> job = store_.job(c.job);
      if (row && row->kind != kKindStudy && job && job->case_index >= 0 && job->case_index < int(cases.size())) {
        if (!model) model.emplace(store_.done_runs("", kCalibrationJobs));
        const JobCost j = model->job(row->normalized, cases[std::size_t(job->case_index)], c.campaign);
        const double full_wall = j.fraction.value > 0 ? j.wall / j.fraction.value : j.wall;  // no early stop
        limit = std::max(kMinTimeLimit, int(std::ceil(kTimeLimitMargin * full_wall / 60)));
      }
    }
    if (limit > 0) limit <<= std::min(time_limits_hit(c.job), 1);
    by_limit[limit].push_back(std::move(c));
  }
  for (const auto& [limit, group] : by_limit) submit_array(group, limit);
}

// Times this job's attempts hit their Slurm time limit (the phrase resolve_missing writes).
int SlurmBackend::time_limits_hit(const std::string& job) {
  int n = 0;
  for (const Attempt& a : store_.attempts(job)) n += a.message.find(kTimeLimitHit) != std::string::npos;
  return n;
}

// One array of these claims at this time limit [min] (0: the partition's default).
void SlurmBackend::submit_array(const std::vector<Claim>& claims, int time_limit) {
  const double now = now_seconds();
  const std::string name = "a" + std::to_string(std::int64_t(now * 1000)) + "-" + std::to_string(::getpid()) + "-" +
                           std::to_string(arrays_++);
  const fs::path dir = fs::path(options_.spool) / "arrays" / name;
  std::string error;
  try {
    fs::create_directories(dir / kAnswers);
    std::ofstream manifest(dir / kManifest, std::ios::binary);
    for (const Claim& c : claims) manifest << common::task_line_json({c.job, c.attempt, c.scene}).dump() << "\n";
    std::ofstream(dir / kScript) << task_script(options_, dir.string(), options_.cache_dir);
    manifest.close();
    if (!manifest) error = (dir / kManifest).string() + ": cannot write";
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::optional<std::string> array;
  if (error.empty()) {
    const std::vector<std::string> after = prepare_samples(claims, dir.string());
    SlurmSettings settings = options_.slurm;
    settings.time_limit_minutes = time_limit;
    array = sbatch_array(settings, (dir / kScript).string(), int(claims.size()), options_.max_in_flight,
                         (dir / "task-%a.log").string(), after, &error);
  }
  if (!array) {
    spdlog::error("slurm: submitting {} jobs: {}; requeued, next try in {:.0f} s", claims.size(), error,
                  options_.submit_backoff);
    for (const Claim& c : claims) store_.requeue(c.job, c.attempt, "sbatch failed: " + error, now_seconds());
    next_submit_ = now_seconds() + options_.submit_backoff;
    return;
  }
  std::vector<BatchTask> tasks;
  for (std::size_t i = 0; i < claims.size(); ++i)
    tasks.push_back(BatchTask::submitted_now(claims[i].job, claims[i].attempt, *array, int(i), dir.string(), now));
  store_.batch().record(tasks);
  spdlog::info("slurm: array {} of {} jobs, time limit {} ({})", *array, claims.size(),
               time_limit > 0 ? std::to_string(time_limit) + " min" : std::string("the partition's"), dir.string());
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < claims.size(); ++i) {
    Flight f;
    f.task = tasks[i];
    f.campaign = claims[i].campaign;
    f.live = {claims[i].job, claims[i].campaign, "queued", 0, 0, 0, 0, claims[i].attempt};
    flight_[claims[i].job] = f;
  }
}

// The preparation jobs the array must wait for: one per sample of the claims that no done job has
// used yet, the one already submitted while Slurm shows it pending or running (or has not been
// polled since), else a new one. A preparation that ended COMPLETED, or that Slurm has forgotten,
// left the sample in the cache; one that failed is submitted again. A job without a sample (a
// calibration's triaxial test, calibration.h) needs none.
std::vector<std::string> SlurmBackend::prepare_samples(const std::vector<Claim>& claims, const std::string& dir) {
  std::map<std::string, int> first;  // sample -> its first line in the manifest
  for (std::size_t i = 0; i < claims.size(); ++i) first.emplace(claims[i].sample, int(i));
  std::vector<std::string> after;
  for (const auto& [sample, line] : first) {
    if (sample.empty()) continue;  // a calibration's triaxial test compacts its own sample
    const std::optional<SampleRow> row = store_.sample(sample);
    if (row && row->runs > 0) continue;  // a done job ran on it: it is in the cache
    if (auto p = preparations_.find(sample); p != preparations_.end()) {
      const auto seen = last_seen_.find(p->second.job);
      if (seen == last_seen_.end() && last_seen_at_ > p->second.submitted + options_.poll_interval) continue;  // forgotten: done
      if (seen == last_seen_.end() || !slurm_final(seen->second.state)) {
        after.push_back(p->second.job);
        continue;
      }
      if (seen->second.state == "COMPLETED") continue;
    }
    const std::string script = dir + "/prepare.sh";
    std::ofstream(script) << "#!/bin/sh\n"
                          << "# The sample of manifest line $1, into the cache (talus-engine task --prepare).\n"
                          << "exec " << quoted(options_.engine) << " task " << quoted(dir + "/" + kManifest)
                          << " --index \"$1\" --prepare --results " << quoted(dir + "/" + kAnswers) << " --cache "
                          << quoted(options_.cache_dir) << " --threads " << options_.slurm.cpus_per_task << "\n";
    std::string error;
    const std::optional<std::string> id = sbatch_job(options_.slurm, script, {std::to_string(line)},
                                                     dir + "/prepare-" + std::to_string(line) + ".log", &error);
    if (!id) {
      spdlog::warn("slurm: preparing sample {}: {} (its tasks prepare it themselves)", sample, error);
      continue;
    }
    spdlog::info("slurm: sample {} prepared by job {} before array of {}", sample, *id, dir);
    preparations_[sample] = {*id, now_seconds()};
    after.push_back(*id);
  }
  return after;
}

void SlurmBackend::after_end() {
  // The job may have been the last run of a campaign's pilot (fidelity mode auto).
  try {
    for (const std::string& id : start_piloted_campaigns(store_)) spdlog::info("campaign {}: pilot over, jobs queued", id);
  } catch (const std::exception& e) {
    spdlog::error("starting the campaigns whose pilot is over: {}", e.what());
  }
}

}  // namespace talus::orch
