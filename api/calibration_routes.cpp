// The calibration route: GET /v1/campaigns/{id}/calibration?format=json|csv, a calibration's
// tests, envelopes and verdicts computed from its stored triaxial results
// (orchestrator/calibration_report.h). Its submission is POST /v1/campaigns (campaign_routes.cpp).
#include <httplib.h>

#include "calibration_report.h"
#include "csv.h"
#include "params.h"
#include "server.h"
#include "store.h"

namespace talus::api {

void Api::calibration(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"format"});
  const orch::CampaignRow c = require_campaign(campaign_param(req), orch::kKindCalibration);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const orch::CalibrationReport r = orch::calibration_report(c.normalized, store_.jobs(c.id, std::nullopt, true));
  json body = orch::calibration_json(c.normalized, r);
  if (format == "csv") return res.set_content(calibration_csv(body), kCsvContentType);
  body["campaign"] = c.id;
  body["name"] = c.name;
  body["state"] = c.state();
  send_json(res, 200, body);
}

}  // namespace talus::api
