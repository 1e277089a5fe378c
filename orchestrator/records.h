// What the store hands out: the rows of campaigns, jobs, attempts and samples as callers see
// them, the answers of the queue operations (Submitted, Claim), and the clock every stored
// timestamp uses.
// Plain data; the queue (queue.h) and the reads (reads.h) fill them.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "batch_tasks.h"
#include "campaign.h"
#include "job_state.h"

namespace talus::orch {

double now_seconds();  // Unix time [s]

struct CampaignRow {
  std::string id;
  std::int64_t seq = 0;
  std::string name;
  std::string hash;
  bool cancelled = false;
  double created = 0, updated = 0;
  std::string kind = kKindCampaign;  // campaign.h's kinds
  std::string spec;        // verbatim
  json normalized;
  std::int64_t cases = 0, locations = 0;  // a study: its variants and its distinct runs
  Counts counts;
  double done_wall = 0;           // sum of wall times of the done jobs [s]
  double done_particle_steps = 0; // sum of steps x grains of the done jobs
  double first_started = 0, last_finished = 0;  // NaN when none
  // Fidelity mode auto (pilot.h): the pilot studies' ids, and the choice made from them (null
  // until then, and for a campaign at fixed fidelity).
  std::vector<std::string> pilots;
  json fidelity;
  bool piloting() const { return !pilots.empty() && fidelity.is_null() && !cancelled; }
  // One of kCampaignStates: queued, running, completed (every job done, failed or cancelled),
  // cancelled, piloting (mode auto: its pilot studies run, it has no jobs yet).
  std::string state() const;
};

// Every value CampaignRow::state() takes.
inline constexpr const char* kCampaignStates[] = {"queued", "running", "completed", "cancelled", "piloting"};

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
  json run;      // job() only
  json scene;    // job() only
  std::optional<BatchTask> batch;  // the batch-scheduler task of the current attempt, if any
};

struct Attempt {
  int attempt = 0;
  double started = 0, finished = 0;
  std::string worker, outcome, code, message;  // outcome: outcome_name() of job_state.h
  std::optional<BatchTask> batch;              // its batch-scheduler task, if it had one
};

// A sample (campaign.h sample_key): what determines it, and what the engine reported of it.
struct SampleRow {
  std::string key;          // "s" + 16 hex digits
  int dimension = 3;
  double thickness_rm = 0;  // H / R_m
  json medium;              // the medium, its thickness left out
  json info;                // the engine's run.sample of the last run that reported one; null until then
  double first_used = 0, last_used = 0;  // of a done job on it; NaN when none yet
  std::int64_t runs = 0;    // done jobs that ran on it
  std::int64_t jobs = 0;    // jobs on it, in any state, of every campaign and study
};

struct Submitted {
  std::string id;
  bool created = false;  // false: an identical spec (same content hash) was already submitted
  std::int64_t reused = 0;  // a new study: runs answered by done jobs already in the store
  CampaignRow row;
};

// One distinct run of a study: its scene's content hash and the job that runs or ran it (the
// study's own, or a done job of another campaign or study with the same scene), with that job's
// state and outcome.
struct StudyRun {
  std::string scene_hash, job;
  bool reused = false;  // the job belongs to another campaign or study
  JobState state = JobState::queued;
  std::optional<std::string> error_code, error_message;
  json metrics, run;    // null unless done
};

struct Claim {
  std::string job;
  std::string campaign;
  std::string sample;
  int attempt = 0;  // 1 for the first run
  json scene;
};

// Whether the store can write: false from a write that failed (disk full, read-only, I/O) until
// one succeeds.
struct StoreHealth {
  bool writable = true;
  std::string error;           // the failure's SQLite message
  double since = 0;            // when writes began to fail [s since the epoch]
  std::uint64_t failures = 0;  // failed writes since the store opened
};

struct StoreStats {
  Counts jobs;
  std::int64_t campaigns = 0;
  double particle_steps = 0;  // of every stored result
  std::int64_t results = 0;
  std::int64_t samples_rebuilt = 0;  // done jobs that found their sample's cache file corrupt
};

}  // namespace talus::orch
