// The result routes, all computed from stored results for the criteria asked (no rerun):
// GET /v1/campaigns/{id}/diagram, .../cases, .../cases/{case}/locations, .../cases/{case}/stats.
#include <httplib.h>

#include "csv.h"
#include "params.h"
#include "server.h"
#include "store.h"
#include "svg.h"
#include "views.h"

namespace talus::api {

void Api::diagram(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "p_cri", "format"});
  const orch::CampaignRow c = require_campaign(campaign_param(req), orch::kKindCampaign);
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv", "svg"});
  const orch::Diagram d = orch::diagram(store_.cases(c.id), int(c.locations), store_.jobs(c.id, std::nullopt, true), k);
  if (format == "csv") return res.set_content(diagram_csv(d), kCsvContentType);
  if (format == "svg") return res.set_content(diagram_svg(d, c.id, c.name), "image/svg+xml");
  json body = orch::diagram_json(d);
  body["campaign"] = c.id;
  body["state"] = c.state();
  send_json(res, 200, body);
}

void Api::cases(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "p_cri", "format"});
  const orch::CampaignRow c = require_campaign(campaign_param(req), orch::kKindCampaign);
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const std::vector<orch::JobRow> jobs = store_.jobs(c.id, std::nullopt, true);
  const orch::Diagram d = orch::diagram(store_.cases(c.id), int(c.locations), jobs, k);
  json rows = json::array();
  for (const orch::CaseResult& r : d.cases) {
    json row = case_row(r, jobs);
    // For trajectory codes; the confidence level is the statistics route's default.
    row["restitution"] = orch::restitution_json(orch::case_restitution(jobs, r.spec.index), options_.confidence);
    rows.push_back(row);
  }
  if (format == "csv") return res.set_content(cases_csv(rows), kCsvContentType);
  send_json(res, 200, {{"campaign", c.id},
                       {"criteria", {{"alpha_cri", k.alpha_cri}, {"p_cri", k.p_cri}}},
                       {"cases", rows}});
}

void Api::locations(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "format"});
  const orch::CampaignRow c = require_campaign(campaign_param(req), orch::kKindCampaign);
  const int ci = case_param(req, c);
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  json rows = json::array();
  for (const orch::JobRow& j : store_.jobs(c.id, ci, true)) rows.push_back(location_row(j, k.alpha_cri));
  if (format == "csv") return res.set_content(locations_csv(rows), kCsvContentType);
  const orch::CaseSpec cs = store_.cases(c.id).at(std::size_t(ci));
  send_json(res, 200, {{"campaign", c.id},
                       {"case", ci},
                       {"radius_rm", cs.radius_rm},
                       {"thickness_rm", cs.thickness_rm},
                       {"alpha_cri", k.alpha_cri},
                       {"locations", rows}});
}

void Api::stats(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"metric", "reference", "confidence"});
  const orch::CampaignRow c = require_campaign(campaign_param(req), orch::kKindCampaign);
  const int ci = case_param(req, c);
  const std::string metric = metric_param(req);
  const double confidence = number_param(req, "confidence", options_.confidence, {0, 1, true, true});
  const std::vector<double> values = orch::case_values(store_.jobs(c.id, ci, true), ci, metric);
  std::optional<std::vector<double>> ref_values;
  const std::optional<CaseRef> ref = reference_param(req, c.id);
  if (ref) {
    const auto rcamp = store_.campaign(ref->campaign);
    if (!rcamp)
      throw ApiError{404, "not_found", "reference campaign " + ref->campaign + " does not exist", {{"parameter", "reference"}}};
    if (ref->case_index >= rcamp->cases)
      throw ApiError{404, "not_found",
                     "reference campaign " + ref->campaign + " has no case " + ref->case_text,
                     {{"parameter", "reference"}}};
    ref_values = orch::case_values(store_.jobs(ref->campaign, ref->case_index, true), ref->case_index, metric);
  }
  json body = orch::stats_json(values, ref_values ? &*ref_values : nullptr, confidence);
  body["campaign"] = c.id;
  body["case"] = ci;
  body["metric"] = metric;
  body["locations"] = c.locations;
  body["values"] = values;
  if (ref) {
    body["reference"]["campaign"] = ref->campaign;
    body["reference"]["case"] = ref->case_index;
  }
  send_json(res, 200, body);
}

}  // namespace talus::api
