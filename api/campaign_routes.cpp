// The campaign routes: POST /v1/campaigns (submit), GET /v1/campaigns (list), GET
// /v1/campaigns/{id}, POST /v1/campaigns/{id}/cancel.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "params.h"
#include "backend.h"
#include "server.h"
#include "store.h"
#include "views.h"

namespace talus::api {

namespace {

// Done jobs the store's recent pace is measured on, for the ETA of a campaign none of whose jobs
// is done yet.
constexpr int kRecentJobs = 50;

}  // namespace

json Api::campaign_json(const orch::CampaignRow& c, bool full) {
  CampaignActivity a = campaign_activity(c, backend_);
  if (c.counts.done == 0) a.mean_job_wall = store_.recent_mean_wall(kRecentJobs);
  return api::campaign_json(c, a, full);
}

void Api::submit(const httplib::Request& req, httplib::Response& res) {
  require_json_content(req, "campaign");
  check_params(req, {});
  const json spec = json_body(req, "campaign");
  const std::vector<orch::Violation> violations = orch::campaign_violations(spec, options_.limits);
  if (!violations.empty()) throw invalid_spec("invalid_campaign", "campaign", violations);
  const orch::Plan plan = orch::plan_campaign(spec, options_.limits);
  const orch::Submitted s = store_.submit(req.body, plan);
  if (s.created) {
    spdlog::info("campaign {} submitted: {} cases x {} locations = {} jobs", s.id, plan.cases.size(),
                 plan.locations.size(), plan.jobs());
    if (backend_) backend_->notify();
  }
  const orch::CampaignRow c = require_campaign(s.id);
  json body = campaign_json(c, true);
  body["created"] = s.created;
  body["jobs"] = c.counts.total();
  res.set_header("Location", "/v1/campaigns/" + s.id);
  send_json(res, s.created ? 201 : 200, body);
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
