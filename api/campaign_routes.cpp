// The campaign routes: POST /v1/campaigns (submit an impact campaign or, with "kind":
// "calibration", a calibration; ?dry_run=true: the predicted cost, nothing stored), GET /v1/campaigns (list), GET /v1/campaigns/{id}, POST /v1/campaigns/{id}/cancel.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <thread>

#include "backend.h"
#include "calibration.h"
#include "cost_model.h"
#include "fidelity_view.h"
#include "params.h"
#include "pilot.h"
#include "pilot_store.h"
#include "server.h"
#include "store.h"
#include "views.h"

namespace talus::api {

namespace {

// Done jobs the store's recent pace is measured on, for the mean job wall of a campaign none of
// whose jobs is done yet.
constexpr int kRecentJobs = 50;

// The most slots a dry run may be priced on (?slots=).
constexpr int kMaxSlots = 1000000;

// No model rate (a campaign with nothing left to run: none is asked).
const orch::Estimate kNoEstimate{std::numeric_limits<double>::quiet_NaN(), orch::Basis::prior};

// Threads of each worker, for core-hours: talusd's default (--worker-threads 0: cores / workers,
// at least 1, api/main.cpp); the API does not see an explicit --worker-threads.
int threads_per_worker(int workers) {
  return std::max(1, int(std::thread::hardware_concurrency()) / std::max(workers, 1));
}

// The answer of a dry run: `plan` priced on `slots` slots as `priced` (the plan itself, or an auto
// campaign's at its pilot's reference).
json dry_run_json(orch::Store& store, const orch::Plan& plan, const orch::Plan& priced, int slots) {
  const orch::CostModel model(store.done_runs("", orch::kCalibrationJobs));
  const int threads = threads_per_worker(slots);
  const orch::PlanCost cost = orch::plan_cost(model, priced, "", slots, threads);
  return plan_cost_json(plan, cost, model, slots, threads);
}

}  // namespace

json Api::campaign_json(const orch::CampaignRow& c, bool full) {
  // The cost model is only asked while jobs are left (a finished campaign's ETA is 0) or its pilot
  // runs (for the pace of a run that has not reported one).
  std::optional<orch::CostModel> model;
  if (c.counts.pending() > 0 || c.piloting()) model.emplace(store_.done_runs(c.id, orch::kCalibrationJobs));
  std::optional<orch::Counts> pilot;
  if (c.piloting()) {
    pilot.emplace();
    for (const std::string& id : c.pilots)
      if (const auto s = store_.campaign(id))
        for (const orch::JobState k : orch::kJobStates) (*pilot)[k] += s->counts[k];
  }
  const nlohmann::json spec = orch::jobs_spec(c);  // the spec its jobs run at: the pilot's choice once made
  CampaignActivity a = campaign_activity(c, backend_, model ? model->throughput(c.id, spec) : kNoEstimate, pilot);
  if (c.counts.done == 0) a.mean_job_wall = store_.recent_mean_wall(kRecentJobs);
  if (model && c.counts.pending() > 0) {
    a.model_jobs = model->done_jobs();
    // An adaptive campaign's ETA reads its results' verdicts and forces (orch::adaptive_claims).
    a.expected_locations = orch::expected_locations_priced(c.normalized);
    a.remaining_wall = orch::remaining_wall(*model, c, spec, store_.cases(c.id),
                                            store_.jobs(c.id, std::nullopt, a.expected_locations), int(a.workers),
                                            orch::now_seconds());
  }
  return api::campaign_json(c, a, full);
}

void Api::submit(const httplib::Request& req, httplib::Response& res) {
  require_json_content(req, "campaign");
  check_params(req, {"dry_run", "slots"});
  const bool dry_run = enum_param(req, "dry_run", {"false", "true"}) == "true";
  // A dry run priced on this many jobs at once (e.g. a cluster's CPUs) instead of this talusd's.
  const int slots = integer_param(req, "slots", backend_ ? backend_->size() : 1, 1, kMaxSlots);
  const json spec = json_body(req, "campaign");
  if (orch::is_calibration(spec)) return submit_calibration(req, res, spec, dry_run, slots);
  const std::vector<orch::Violation> violations = orch::campaign_violations(spec, options_.limits);
  if (!violations.empty()) throw invalid_spec("invalid_campaign", "campaign", violations);
  const orch::Plan plan = orch::plan_campaign(spec, options_.limits);
  const bool automatic = orch::auto_fidelity(plan.normalized);
  const orch::Pilot pilot = automatic ? orch::plan_pilot(plan, spec) : orch::Pilot{};
  std::vector<std::pair<std::string, common::StudyPlan>> studies;  // the pilot's, planned once
  for (const orch::PilotCase& pc : pilot.cases) studies.emplace_back(pc.study.dump(), common::plan_study(pc.study));
  if (dry_run) {
    // Mode auto: predicted at the pilot's reference, the finest candidates (an upper bound).
    const orch::Plan priced =
        automatic ? orch::plan_campaign(orch::chosen_spec(plan.normalized, orch::reference_settings(plan.normalized, pilot)),
                                        options_.limits)
                  : plan;
    json body = dry_run_json(store_, plan, priced, slots);
    if (automatic) body["fidelity"] = pilot_cost_json(plan.normalized, pilot, studies);
    send_json(res, 200, body);
    return;
  }
  orch::Submitted s;
  if (automatic) {
    s = store_.queue().submit_piloted(req.body, plan, studies);
  } else {
    s = store_.submit(req.body, plan);
  }
  if (s.created) {
    if (automatic)
      spdlog::info("campaign {} submitted: {} cases x {} locations, fidelity auto: {} pilot studies ({} runs reused)",
                   s.id, plan.cases.size(), plan.locations.size(), pilot.cases.size(), s.reused);
    else
      spdlog::info("campaign {} submitted: {} cases x {} locations = {} jobs", s.id, plan.cases.size(),
                   plan.locations.size(), plan.jobs());
    if (automatic) orch::start_piloted_campaigns(store_);  // every pilot run may be in the store already
    if (backend_) backend_->notify();
  }
  send_submitted(s, res);
}

void Api::submit_calibration(const httplib::Request& req, httplib::Response& res, const json& spec, bool dry_run,
                             int slots) {
  const std::vector<orch::Violation> violations = orch::calibration_violations(spec, options_.limits);
  if (!violations.empty()) throw invalid_spec("invalid_campaign", "calibration", violations);
  const orch::Plan plan = orch::plan_calibration(spec, options_.limits);
  if (dry_run) return send_json(res, 200, dry_run_json(store_, plan, plan, slots));
  const orch::Submitted s = store_.submit(req.body, plan);
  if (s.created) {
    spdlog::info("calibration {} submitted: {} combinations x {} confining pressures = {} triaxial tests", s.id,
                 plan.cases.size(), plan.locations.size(), plan.jobs());
    if (backend_) backend_->notify();
  }
  send_submitted(s, res);
}

void Api::send_submitted(const orch::Submitted& s, httplib::Response& res) {
  const orch::CampaignRow c = require_campaign(s.id);
  json body = campaign_json(c, true);
  body["created"] = s.created;
  body["jobs"] = c.counts.total();
  res.set_header("Location", "/v1/campaigns/" + s.id);
  send_json(res, s.created ? 201 : 200, body);
}

void Api::campaign_fidelity(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const orch::CampaignRow c = require_campaign(campaign_param(req));
  std::vector<orch::CampaignRow> pilots;
  for (const std::string& id : c.pilots)
    if (auto s = store_.campaign(id)) pilots.push_back(*s);
  send_json(res, 200, fidelity_json(c, pilots));
}

void Api::list(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"state"});
  const std::optional<std::string> state = campaign_state_param(req);
  json a = json::array();
  for (const orch::CampaignRow& c : store_.campaigns())
    if (!state || c.state() == *state) a.push_back(campaign_json(c, false));
  send_json(res, 200, {{"campaigns", a}});
}

void Api::get_campaign(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  send_json(res, 200, campaign_json(require_campaign(campaign_param(req)), true));
}

void Api::cancel(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string id = campaign_param(req);
  const auto running = store_.cancel(id);
  if (!running) throw ApiError{404, "not_found", "no campaign " + id, {{"parameter", "id"}}};
  if (backend_) backend_->cancel_jobs(*running);
  spdlog::info("campaign {} cancelled ({} running jobs stopped)", id, running->size());
  json body = campaign_json(require_campaign(id), false);
  body["stopping"] = *running;
  send_json(res, 200, body);
}

}  // namespace talus::api
