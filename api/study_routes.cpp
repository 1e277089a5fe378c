// The study routes (fidelity studies, common/study.h): POST /v1/studies (submit), GET /v1/studies
// (list), GET /v1/studies/{id} (state, progress, Pareto front, stability boundaries), .../variants
// (every variant against the reference, JSON or CSV), .../chart (cost against error, JSON, CSV or
// SVG; study_chart.h) and POST /v1/studies/{id}/cancel. A study's runs are ordinary jobs of the
// queue; everything here is computed from the stored results of its runs.
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "backend.h"
#include "common/study.h"
#include "common/study_report.h"
#include "csv.h"
#include "params.h"
#include "pilot_store.h"
#include "server.h"
#include "store.h"
#include "study_chart.h"
#include "study_outcomes.h"
#include "views.h"

namespace talus::api {

namespace {

using orch::JobState;

// The runs' progress: counts by state of the jobs they run on, and how many are reused.
json runs_json(const std::vector<orch::StudyRun>& runs) {
  orch::Counts n;
  std::int64_t reused = 0;
  for (const orch::StudyRun& r : runs) {
    ++n[r.state];
    reused += r.reused;
  }
  json j = progress_json(n);
  j["reused"] = reused;
  return j;
}

}  // namespace

orch::CampaignRow Api::require_study(const std::string& id) {
  auto c = store_.campaign(id);
  if (!c || c->kind != orch::kKindStudy) throw ApiError{404, "not_found", "no study " + id, {{"parameter", "id"}}};
  return *c;
}

std::shared_ptr<const common::StudyPlan> Api::study_plan(const orch::CampaignRow& c) {
  {
    std::lock_guard<std::mutex> lock(plans_mutex_);
    const auto it = plans_.find(c.hash);
    if (it != plans_.end()) return it->second;
  }
  auto plan = std::make_shared<const common::StudyPlan>(common::plan_study(json::parse(c.spec)));
  std::lock_guard<std::mutex> lock(plans_mutex_);
  return plans_.emplace(c.hash, std::move(plan)).first->second;
}

json Api::study_report(const orch::CampaignRow& c) {
  const std::vector<orch::StudyRun> runs = store_.study_runs(c.id);
  json report = common::study_report(*study_plan(c), orch::study_outcomes(runs));
  std::map<std::string, std::string> job_of;
  for (const orch::StudyRun& r : runs) job_of[r.scene_hash] = r.job;
  for (json& v : report["variants"]) {
    json jobs = json::array();
    for (const json& h : v["scenes"]) jobs.push_back(job_of.count(h) ? json(job_of[h]) : json(nullptr));
    v["jobs"] = std::move(jobs);
  }
  report["study"]["id"] = c.id;
  report["study"]["state"] = c.state();
  report["study"]["runs"] = runs_json(runs);
  return report;
}

json Api::study_json(const orch::CampaignRow& c, bool full) {
  const std::vector<orch::StudyRun> runs = store_.study_runs(c.id);
  json j = {{"id", c.id},
            {"name", c.name},
            {"state", c.state()},
            {"created", c.created},
            {"updated", c.updated},
            {"hash", c.hash},
            {"variants", c.cases},
            {"runs", runs_json(runs)}};
  if (full) {
    const json report = common::study_report(*study_plan(c), orch::study_outcomes(runs));
    j["design"] = report["study"]["design"];
    j["reference"] = report["study"]["reference"];
    j["pareto"] = report["pareto"];
    j["boundaries"] = report["boundaries"];
    j["spec"] = verbatim_spec(c);
    j["normalized"] = c.normalized;
    j["links"] = {{"variants", "/v1/studies/" + c.id + "/variants"},
                  {"chart", "/v1/studies/" + c.id + "/chart?format=svg"},
                  {"cancel", "/v1/studies/" + c.id + "/cancel"}};
  }
  return j;
}

void Api::submit_study(const httplib::Request& req, httplib::Response& res) {
  require_json_content(req, "study");
  check_params(req, {});
  const json spec = json_body(req, "study");
  const std::vector<common::Violation> violations = common::study_violations(spec);
  if (!violations.empty()) throw invalid_spec("invalid_study", "study", violations);
  const common::StudyPlan plan = common::plan_study(spec);
  if (plan.runs.size() > options_.limits.max_jobs)
    throw invalid_spec("invalid_study", "study",
                       {{"/axes", std::to_string(plan.runs.size()) + " distinct runs, more than the limit of " +
                                      std::to_string(options_.limits.max_jobs) + " jobs"}});
  const orch::Submitted s = store_.submit_study(req.body, plan);
  if (s.created) {
    spdlog::info("study {} submitted: {} variants, {} distinct runs ({} answered by stored results)", s.id,
                 plan.variants.size(), plan.runs.size(), s.reused);
    if (backend_) backend_->notify();
  }
  json body = study_json(require_study(s.id), true);
  body["created"] = s.created;
  res.set_header("Location", "/v1/studies/" + s.id);
  send_json(res, s.created ? 201 : 200, body);
}

void Api::list_studies(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"state"});
  const std::optional<std::string> state = campaign_state_param(req);
  json a = json::array();
  for (const orch::CampaignRow& c : store_.campaigns({orch::kKindStudy}))
    if (!state || c.state() == *state) a.push_back(study_json(c, false));
  send_json(res, 200, {{"studies", a}});
}

void Api::get_study(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  send_json(res, 200, study_json(require_study(study_param(req)), true));
}

void Api::study_variants(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"format"});
  const orch::CampaignRow c = require_study(study_param(req));
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const json report = study_report(c);
  if (format == "csv") return res.set_content(common::study_csv(report), kCsvContentType);
  send_json(res, 200, report);
}

void Api::study_chart(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"metric", "cost", "format"});
  const orch::CampaignRow c = require_study(study_param(req));
  const json& analysis = c.normalized["analysis"];
  // The study's own metric and cost first: enum_param's default.
  auto first = [](std::vector<std::string> names, const std::string& own) {
    std::stable_partition(names.begin(), names.end(), [&](const std::string& n) { return n == own; });
    return names;
  };
  const std::string metric = enum_param(req, "metric", first(chart_metrics(), analysis.value("metric", "")));
  const std::string cost = enum_param(req, "cost", first(chart_costs(), analysis.value("cost", "")));
  const std::string format = enum_param(req, "format", {"svg", "json", "csv"});
  json chart = api::study_chart(study_report(c), metric, cost);
  chart["id"] = c.id;
  if (format == "csv") return res.set_content(study_chart_csv(chart), kCsvContentType);
  if (format == "svg") return res.set_content(study_chart_svg(chart), "image/svg+xml");
  send_json(res, 200, chart);
}

void Api::cancel_study(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string id = study_param(req);
  require_study(id);
  const auto running = store_.cancel(id);
  if (!running) throw ApiError{404, "not_found", "no study " + id, {{"parameter", "id"}}};
  if (backend_) backend_->cancel_jobs(*running);
  spdlog::info("study {} cancelled ({} running jobs stopped)", id, running->size());
  // A campaign whose pilot it was runs at its reference once the study's runs are over.
  orch::start_piloted_campaigns(store_);
  json body = study_json(require_study(id), false);
  body["stopping"] = *running;
  send_json(res, 200, body);
}

}  // namespace talus::api
