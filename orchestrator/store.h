// The SQLite store of SERVICE.md: campaigns (spec verbatim, normalized, content hash), cases,
// jobs (the queue), results (metrics, run info, compressed series), job attempts and prepared
// samples. WAL mode with a busy timeout; every write goes through the one write connection
// (serialized by a mutex) inside a BEGIN IMMEDIATE transaction, so each state change is atomic;
// reads use a small pool of connections and never wait for writers.
#pragma once
#include <condition_variable>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "campaign.h"
#include "job_state.h"
#include "store_error.h"

namespace talus::orch {

namespace sql {
class Connection;
}

double now_seconds();  // Unix time [s]

struct CampaignRow {
  std::string id;
  std::int64_t seq = 0;
  std::string name;
  std::string hash;
  bool cancelled = false;
  double created = 0, updated = 0;
  std::string spec;        // verbatim
  json normalized;
  std::int64_t cases = 0, locations = 0;
  Counts counts;
  double done_wall = 0;           // sum of wall times of the done jobs [s]
  double done_particle_steps = 0; // sum of steps x grains of the done jobs
  double first_started = 0, last_finished = 0;  // NaN when none
  // queued, running, completed (every job done, failed or cancelled), cancelled.
  std::string state() const;
};

struct JobRow {
  std::string id;
  std::string campaign;
  int case_index = 0, location = 0;
  double x = 0, y = 0;
  std::string sample;
  JobState state = JobState::queued;
  int attempts = 0;
  double queued_at = 0, started_at = 0, finished_at = 0, not_before = 0;  // NaN when not yet
  std::optional<std::string> worker, error_code, error_message;
  double wall = 0, particle_steps = 0;
  json metrics;  // null unless done (and asked for)
  json run;
  json scene;    // job() only
};

struct Attempt {
  int attempt = 0;
  double started = 0, finished = 0;
  std::string worker, outcome, code, message;
};

struct Submitted {
  std::string id;
  bool created = false;  // false: an identical spec (same content hash) was already submitted
  CampaignRow row;
};

struct Claim {
  std::string job;
  std::string campaign;
  std::string sample;
  int attempt = 0;  // 1 for the first run
  json scene;
};

struct StoreStats {
  Counts jobs;
  std::int64_t campaigns = 0;
  double particle_steps = 0;  // of every stored result
  std::int64_t results = 0;
};

class Store {
 public:
  // Opens or creates the database file (its directory must exist).
  explicit Store(const std::string& path, int read_connections = 8);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const { return path_; }

  // --- writes (each one transaction) ---

  // Inserts the campaign, its cases and jobs, or returns the live (not cancelled) campaign with
  // the same content hash.
  Submitted submit(const std::string& verbatim, const Plan& plan);
  // Marks the campaign cancelled and its queued jobs cancelled; returns the ids of its running
  // jobs (to be stopped by the scheduler), or nullopt for an unknown campaign. A campaign with no
  // queued or running job is left as it is.
  std::optional<std::vector<std::string>> cancel(const std::string& campaign);
  // Startup recovery: jobs left `running` by a dead daemon go back to the queue (the
  // interrupted attempt does not count) or, for a cancelled campaign, to `cancelled`.
  int recover();
  // The next queued job whose backoff has passed: first one on `held_sample`, then one on a
  // sample no other worker is on (`busy`), then any; marked running in the same transaction.
  std::optional<Claim> claim(const std::string& worker, const std::string& held_sample,
                             const std::set<std::string>& busy, double now);
  // The running attempt succeeded: the result is inserted and the job marked done in one
  // transaction. False (nothing written) when that attempt is no longer the running one.
  bool complete(const std::string& job, int attempt, const json& metrics, const json& run,
                const json& series, double now);
  // The running attempt failed. `retry_at` set: back to the queue until then; unset: failed for
  // good. A job of a cancelled campaign ends `cancelled`. False when not the running attempt.
  bool fail(const std::string& job, int attempt, const std::string& code, const std::string& message,
            std::optional<double> retry_at, double now);
  // The running attempt was interrupted by the daemon (shutdown): back to the queue, attempt
  // not counted.
  bool requeue(const std::string& job, int attempt, const std::string& why, double now);

  // --- reads ---
  std::optional<CampaignRow> campaign(const std::string& id);
  std::vector<CampaignRow> campaigns();
  // Jobs of a campaign (optionally one case), in case/location order; with_metrics loads the
  // metrics and run info of the done ones.
  std::vector<JobRow> jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics);
  std::optional<JobRow> job(const std::string& id);
  std::vector<Attempt> attempts(const std::string& job);
  // The stored series ({"columns", "rows"}) of a done job.
  std::optional<json> series(const std::string& job);
  std::vector<CaseSpec> cases(const std::string& campaign);
  StoreStats stats();
  // Mean wall time of the last `n` done jobs [s] (NaN when none).
  double recent_mean_wall(int n);
  // Counts of results per job id (test support: every value must be 1).
  std::int64_t results_count(const std::string& campaign);
  // The earliest not_before of a queued job (NaN when none queued).
  double next_ready();

 private:
  class ReadLease;
  std::string path_;
  std::mutex write_mutex_;
  std::unique_ptr<sql::Connection> writer_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<sql::Connection>> readers_;
  std::vector<sql::Connection*> idle_;

  sql::Connection& acquire();
  void release(sql::Connection&);
};

// zlib around a string (the series are stored compressed).
std::string deflate_text(const std::string& text);
std::string inflate_text(const std::string& bytes);

}  // namespace talus::orch
