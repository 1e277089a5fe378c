// The JSON rows the API answers with, built from the store's rows and the backend's snapshots:
// a campaign (progress, rates, ETA), a plan's predicted cost (a dry run), a job, its attempts and
// live progress, a case with its metric summaries, a location with its bouncing inputs, a worker
// slot. Non-finite numbers are null (common/numbers.h). The routes add only what is particular
// to one answer.
#pragma once
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aggregate.h"
#include "backend.h"
#include "cost_model.h"

namespace talus::api {

using nlohmann::json;

// The metrics a case row summarizes (n, mean, s, ...), in column order.
inline constexpr const char* kCaseMetrics[] = {"max_f_boul", "rebound_velocity", "max_penetration", "impact_duration"};

// What the backend says of a campaign's running jobs, and what the cost model (cost_model.h)
// says of its unfinished ones.
struct CampaignActivity {
  // [particle-steps/s] sum over the running jobs, each at its last reported rate, or at
  // model_rate while it has reported none (starting, depositing its sample, first second).
  double live_rate = 0;
  int live_jobs = 0;
  double workers = 1;        // slots jobs run on at once
  double mean_job_wall = 0;  // [s] per done job: this campaign's, else the store's recent mean (NaN: none)
  orch::Estimate model_rate{std::numeric_limits<double>::quiet_NaN(), orch::Basis::prior};  // one slot's throughput
  std::size_t model_jobs = 0;  // done jobs the model was calibrated on
  double remaining_wall = std::numeric_limits<double>::quiet_NaN();  // [s] orch::remaining_wall (NaN: not computed)
  // While the campaign pilots (fidelity mode auto): its pilot studies' runs, summed; its own jobs
  // are not planned yet.
  std::optional<orch::Counts> pilot;
  bool expected_locations = false;  // the ETA priced adaptive cases' expected locations (cost_model.h)
};
// The live part, with `model_rate` (the cost model's throughput of one slot) standing in for a
// running job that has not reported a rate. `pilot`: the pilot studies' runs while c pilots; their
// running jobs then count as the campaign's.
CampaignActivity campaign_activity(const orch::CampaignRow& c, const orch::Backend* backend,
                                   const orch::Estimate& model_rate, std::optional<orch::Counts> pilot = {});

// Jobs (or a study's runs) by state: total, each state, and the finished fraction.
json progress_json(const orch::Counts& counts);

// The submitted spec of a campaign or study as JSON (as text when it does not parse).
json verbatim_spec(const orch::CampaignRow& c);

// id, name, state, counts, progress, rate, eta_seconds, eta_model, eta_reason; `full` adds the
// verbatim and normalized specs and the links. While the campaign pilots, progress.fraction and
// eta_seconds are null (its jobs are not planned before the pilot chooses their fidelity),
// progress.pilot counts the pilot's runs and eta_reason says why.
json campaign_json(const orch::CampaignRow& c, const CampaignActivity& activity, bool full);

// The answer of POST /v1/campaigns?dry_run=true: the plan's predicted cost in total and per case,
// on `workers` slots of `threads` threads, and where the model's constants came from.
json plan_cost_json(const orch::Plan& plan, const orch::PlanCost& cost, const orch::CostModel& model, int workers,
                    int threads);

// {code, message} of a failed job, else null.
json job_error_json(const orch::JobRow& j);
// id, campaign, case, location, x, y, sample (its key, /v1/samples/{key}), state, attempts,
// worker, times, wall, error.
json job_json(const orch::JobRow& j);
// Where a job stands against the model's validity (common/validity.h): for a done job
// {ok, flags} from its metrics; for a job failed outside_validity {ok: false, flags: [{name:
// the limit, reason: the error message}]}; else null (nothing to judge).
json job_validity_json(const orch::JobRow& j);
json attempt_json(const orch::Attempt& a);
json live_json(const orch::Live& l);
json worker_json(const orch::SlotStatus& s);

// The case row of orch::case_json plus sample, done and the kCaseMetrics summaries over `jobs`.
json case_row(const orch::CaseResult& r, const std::vector<orch::JobRow>& jobs);
// job_json plus bounced (for alpha_cri), min_window_force and the stored metrics t_prime,
// weight, max_f_boul, rebound_velocity, max_penetration, final_penetration, impact_duration
// (all null unless the job is done), undefined (metric -> why the run could not know it) and
// validity (job_validity_json).
json location_row(const orch::JobRow& j, double alpha_cri);

}  // namespace talus::api
