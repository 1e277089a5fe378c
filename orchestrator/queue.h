// The job queue: every transition of job_state.h's state machine, each one BEGIN IMMEDIATE
// transaction on the write connection (database.h), so a daemon killed at any instant leaves
// either the state before or the state after, never half of one.
//
// Guarantees, and the tests that prove them (tests/daemon/test_store.cpp):
//   - one result per job: complete() inserts the result in the transaction that marks the job
//     done, and only while that attempt is still the running one; a late or repeated answer
//     changes nothing (Store.ResultIsStoredOnceAndOnlyForTheRunningAttempt);
//   - no job lost: a job leaves `running` only through complete, fail, requeue or recover, each
//     of which puts it in a state that is final or claimable again
//     (Store.RecoveryRequeuesWhatADeadDaemonLeftRunning, Store.FailuresAreRetriedAfterTheBackoff...);
//   - an interrupted attempt (shutdown, daemon killed) does not count against max attempts;
//   - every attempt that ends is logged in the job's history (table attempts);
//   - a job of a cancelled campaign ends `cancelled` when its attempt fails or is interrupted,
//     and `done` with its result when the result arrives anyway: nothing computed is lost
//     (Store.CancelStopsTheQueueAndReportsRunningJobs);
//   - claims prefer the sample the worker holds, then one no other worker is on
//     (Store.ClaimTakesEveryCasesFirstLocationFirstOnAFreeSampleHeldOneFirst), and never a
//     sample another worker is depositing (Store.ClaimWaitsForASampleAnotherWorkerDeposits).
#pragma once
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "campaign.h"
#include "common/study.h"
#include "records.h"

namespace talus::orch {

class Database;  // database.h

// Codes of an interrupted attempt: the daemon's own reasons, not the worker protocol's (nothing
// went wrong in the run, so they never count as a failure).
inline constexpr const char* kInterruptedByRestart = "daemon_restart";  // found running at start
inline constexpr const char* kInterruptedByShutdown = "shutdown";       // talusd stopped cleanly
// Codes of a location an adaptive campaign did not need (campaign spec locations.adaptive; the
// job ends `cancelled`, the message says when): its case's verdict was already significant, or
// already settled (the case's remaining locations could not change it, whatever they give).
inline constexpr const char* kNotNeeded = "verdict_significant";
inline constexpr const char* kSettled = "verdict_settled";

class Queue {
 public:
  explicit Queue(Database& db) : db_(db) {}

  // Inserts the campaign (of plan.kind: an impact campaign or a calibration), its cases and jobs
  // (queued), or returns the live (not cancelled) campaign of that kind with the same content hash.
  Submitted submit(const std::string& verbatim, const Plan& plan);
  // Fidelity mode auto (pilot.h): inserts the campaign and its cases without jobs, and its pilot
  // studies (verbatim spec and plan each; a live study with the same hash is shared, not
  // inserted again), or returns the live campaign with the same content hash. `reused`: pilot
  // runs answered by done jobs already in the store.
  Submitted submit_piloted(const std::string& verbatim, const Plan& plan,
                           const std::vector<std::pair<std::string, common::StudyPlan>>& pilot);
  // The pilot is over: inserts the jobs of `chosen` (the campaign's plan at the chosen fidelity)
  // and stores `choice`, in one transaction. False (nothing written) when the campaign is not
  // waiting on a pilot (unknown, cancelled, or already started by another caller).
  bool start_piloted(const std::string& campaign, const Plan& chosen, const json& choice);
  // Inserts the study (a campaigns row of kind study) and one run per distinct scene: the done
  // job of any campaign or study with the same scene content hash when the store has one (no run
  // of its own), else a queued job of the study. Or returns the live study with the same hash.
  Submitted submit_study(const std::string& verbatim, const common::StudyPlan& plan);
  // queued, running --cancel--> cancelled: marks the campaign cancelled and its queued jobs
  // cancelled; returns the ids of its running jobs (to be stopped by the backend; they end
  // `cancelled` through fail/requeue), or nullopt for an unknown campaign. A campaign with no
  // queued or running job is left as it is. A campaign still piloting is cancelled with the
  // pilot studies no other live campaign waits on (their running jobs returned).
  std::optional<std::vector<std::string>> cancel(const std::string& campaign);
  // Startup: jobs left `running` by a dead daemon go back to the queue (the interrupted attempt
  // does not count) or, for a cancelled campaign, to `cancelled`. Returns how many. With
  // `adopt_batch` (the Slurm backend), an attempt with a batch task (batch_tasks.h) stays
  // running: the backend re-adopts it.
  int recover(bool adopt_batch = false);
  // queued --claim--> running: the next queued job whose backoff has passed, on a sample not in
  // `busy` (being prepared or run by another worker) before any other; then by campaign, then
  // rank first: every case's first location before any case's second (the cost model learns
  // each case's cost early, and a case's locations spread over the campaign's time), the
  // worker's `held_sample` first within a rank, then case and location; attempt + 1.
  // A job on a sample in `preparing` (another worker is depositing it) that no done job has
  // used is not claimed: the worker would deposit the same bed again beside it, where waiting
  // loads it from the cache once written.
  std::optional<Claim> claim(const std::string& worker, const std::string& held_sample,
                             const std::set<std::string>& busy, double now,
                             const std::set<std::string>& preparing = {});
  // running --complete--> done, the result inserted in the same transaction. False (nothing
  // written) when that attempt is no longer the running one. In an adaptive campaign, a result
  // that makes its case's verdict significant ends the case's queued jobs `cancelled`
  // (kNotNeeded, kSettled), in the same transaction; with locations.mean_tolerance, only once
  // the case's mean max F_boul is known within it too (stats.h mean_relative_half_width). `analysis`: the result's analyses object (null: none).
  bool complete(const std::string& job, int attempt, const json& metrics, const json& run,
                const json& series, double now, const json& analysis = nullptr);
  // running --fail--> queued (retry_at set: not before then) or failed (unset), the reason kept;
  // cancelled for a cancelled campaign. False when not the running attempt.
  bool fail(const std::string& job, int attempt, const std::string& code, const std::string& message,
            std::optional<double> retry_at, double now);
  // running --requeue--> queued: talusd interrupted the attempt (shutdown); not counted.
  bool requeue(const std::string& job, int attempt, const std::string& why, double now);

 private:
  Database& db_;
};

}  // namespace talus::orch
