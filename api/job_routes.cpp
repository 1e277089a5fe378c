// The job routes: GET /v1/campaigns/{id}/jobs (a campaign's jobs), GET /v1/jobs/{id} (one run:
// metrics, run info, scene, attempt history, live progress), GET /v1/jobs/{id}/series and the
// analyses its scene asked for (GET /v1/jobs/{id}/energy-propagation, /force-chains: analyses.h;
// the frames' files are frame_files.cpp).
#include <httplib.h>

#include "analyses.h"
#include "common/metrics.h"
#include "csv.h"
#include "params.h"
#include "backend.h"
#include "server.h"
#include "store.h"
#include "views.h"

namespace talus::api {

namespace {

orch::JobRow require_job(orch::Store& store, const std::string& id) {
  auto j = store.job(id);
  if (!j) throw ApiError{404, "not_found", "no job " + id, {{"parameter", "id"}}};
  return std::move(*j);
}

ApiError no_result(const std::string& id, orch::JobState state) {
  return {404, "no_result", "job " + id + " has no result (state " + orch::state_name(state) + ")",
          {{"state", orch::state_name(state)}}};
}

}  // namespace

json Api::stored_analysis(const std::string& id, const char* key) {
  const orch::JobRow j = require_job(store_, id);
  const auto all = store_.analysis(id);
  if (!all) throw no_result(id, j.state);
  if (!all->is_object() || !all->contains(key))
    throw ApiError{404, "no_analysis",
                   "job " + id + " did not ask for " + key + " (its scene has no analysis." + key + ")",
                   {{"analysis", key}}};
  return (*all)[key];
}

void Api::campaign_jobs(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"state"});
  const orch::CampaignRow c = require_campaign(campaign_param(req));
  const std::optional<orch::JobState> state = job_state_param(req);
  json a = json::array();
  for (const orch::JobRow& j : store_.jobs(c.id, std::nullopt, false))
    if (!state || j.state == *state) a.push_back(job_json(j));
  send_json(res, 200, {{"campaign", c.id}, {"jobs", a}});
}

void Api::get_job(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string id = job_param(req);
  const orch::JobRow j = require_job(store_, id);
  json body = job_json(j);
  body["metrics"] = common::undefined_as_null(j.metrics);  // a result stored with -1 reads as the engine writes today
  body["validity"] = job_validity_json(j);
  body["run"] = j.run;
  body["scene"] = j.scene;
  json attempts = json::array();
  for (const orch::Attempt& a : store_.attempts(id)) attempts.push_back(attempt_json(a));
  body["history"] = attempts;
  json live = nullptr;
  if (backend_ && j.state == orch::JobState::running) {
    const auto l = backend_->live();
    if (auto it = l.find(id); it != l.end()) live = live_json(it->second);
  }
  body["progress"] = live;
  body["links"] = {{"series", "/v1/jobs/" + id + "/series"}, {"campaign", "/v1/campaigns/" + j.campaign}};
  for (const AnalysisRoute& a : kAnalyses)
    if (j.scene.is_object() && j.scene.contains("analysis") && j.scene["analysis"].contains(a.key))
      body["links"][a.key] = "/v1/jobs/" + id + "/" + a.route;
  // The frames are files, not a table: their route is frame_files.cpp's, outside kAnalyses.
  if (j.scene.is_object() && j.scene.contains("analysis") && j.scene["analysis"].contains("frames"))
    body["links"]["frames"] = "/v1/jobs/" + id + "/frames";
  send_json(res, 200, body);
}

void Api::series(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"format"});
  const std::string id = job_param(req);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const orch::JobRow j = require_job(store_, id);
  const auto s = store_.series(id);
  if (!s) throw no_result(id, j.state);
  if (format == "csv") return res.set_content(series_csv(*s), kCsvContentType);
  json body = *s;
  body["job"] = id;
  send_json(res, 200, body);
}

void Api::job_analysis(const AnalysisRoute& a, const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"format"});
  const std::string id = job_param(req);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  json body = stored_analysis(id, a.key);
  if (format == "csv") return res.set_content(a.csv(body), kCsvContentType);
  body["job"] = id;
  send_json(res, 200, body);
}

}  // namespace talus::api
