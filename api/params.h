// What a request says, read and checked: path ids (campaign, case, job, sample), query parameters
// (unknown ones refused by name, each given at most once, numbers within their range, enums,
// states, criteria, a stats reference) and the content type. Each check throws the exact
// ApiError the API answers: 400 invalid_id / invalid_parameter, 404 for a case beyond the
// campaign's.
#pragma once
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "aggregate.h"  // Criteria, and the store's rows
#include "common/json_schema.h"
#include "router.h"

namespace httplib {
struct Request;
}

namespace talus::api {

// Request text as quoted in an error message: control characters replaced, at most 60 characters.
std::string shown(const std::string& s);

bool valid_campaign_id(const std::string& s);  // c<n>, n >= 1
bool valid_study_id(const std::string& s);     // st<n>, n >= 1
bool valid_job_id(const std::string& s);       // c<campaign>-<case>-<location>, st<study>-<run>-<location>
bool valid_sample_key(const std::string& s);   // s + 16 lower-case hex digits (orchestrator/campaign.h)

// The campaign id of /v1/campaigns/{id}/...
std::string campaign_param(const httplib::Request& req);
// The case of .../cases/{case}/..., one of c's.
int case_param(const httplib::Request& req, const orch::CampaignRow& c);
// The study id of /v1/studies/{id}/...
std::string study_param(const httplib::Request& req);
// The job id of /v1/jobs/{id}...
std::string job_param(const httplib::Request& req);
// The sample key of /v1/samples/{key}.
std::string sample_param(const httplib::Request& req);

// Refuses query parameters not in `allowed`.
void check_params(const httplib::Request& req, std::initializer_list<const char*> allowed);
// The parameter's value, if given (once).
std::optional<std::string> param(const httplib::Request& req, const char* name);

// The values a number parameter may take: [lo, hi], either end open on request.
struct Range {
  double lo, hi;
  bool open_lo = false, open_hi = false;
};
double number_param(const httplib::Request& req, const char* name, double fallback, const Range& range);
// A whole number in [lo, hi]; `fallback` when not given.
int integer_param(const httplib::Request& req, const char* name, int fallback, int lo, int hi);
// One of `values`; the first when not given.
std::string enum_param(const httplib::Request& req, const char* name, const std::vector<std::string>& values);

// alpha_cri and p_cri, each defaulting to the campaign's own criteria.
orch::Criteria criteria_params(const httplib::Request& req, const orch::CampaignRow& c);
// ?state= of a job listing (job_state.h's names).
std::optional<orch::JobState> job_state_param(const httplib::Request& req);
// ?state= of the campaign listing (orch::CampaignRow::state()'s values).
std::optional<std::string> campaign_state_param(const httplib::Request& req);
// ?metric= of the stats route (common/metrics.h's names); max_f_boul when not given.
std::string metric_param(const httplib::Request& req);

// ?reference=<case> (of `campaign`) or <campaign>/<case>, checked for form only.
struct CaseRef {
  std::string campaign;
  int case_index = 0;
  std::string case_text;  // as given
};
std::optional<CaseRef> reference_param(const httplib::Request& req, const std::string& campaign);

// Content-Type is application/json (any parameters, any case).
bool is_json_content(const httplib::Request& req);

// 415 unless the body of a submit (a campaign or a study spec, named by `what`) is sent as JSON;
// checked first (a form body would otherwise read as query parameters).
void require_json_content(const httplib::Request& req, const std::string& what);
// The body of a submit as JSON: 400 when it is empty or does not parse.
json json_body(const httplib::Request& req, const std::string& what);
// 422 `code` for a spec's violations: every one in the details, their text (cut) in the message.
ApiError invalid_spec(const std::string& code, const std::string& what, const std::vector<common::Violation>& v);

}  // namespace talus::api
