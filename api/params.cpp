// Reading and checking what a request says, with the API's exact 400 / 404 answers (params.h).
#include "params.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/json_text.h"
#include "common/metrics.h"
#include "router.h"
#include "records.h"

namespace talus::api {

namespace {

// Longest text of a request quoted in an error message.
constexpr std::size_t kShownChars = 60;
// Most digits of a case or location index (keeps it an int).
constexpr std::size_t kIndexDigits = 9;
// Longest violation text in a 422 message (the details list every violation anyway).
constexpr std::size_t kViolationMessageChars = 2000;
// Most digits after the `c` of a campaign id (keeps it an int64).
constexpr std::size_t kCampaignDigits = 18;
// Hex digits after the `s` of a sample key (common/hash.h hex16).
constexpr std::size_t kSampleKeyDigits = 16;

// The campaign states CampaignRow::state() returns (orchestrator/records.h).
const std::vector<std::string> kCampaignStates(std::begin(orch::kCampaignStates), std::end(orch::kCampaignStates));

const std::string kReferenceForm = "use <case> or <campaign>/<case>, e.g. 3 or c2/3";

bool all_digits(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A case or location index: decimal digits only, at most kIndexDigits.
std::optional<int> parse_index(const std::string& s) {
  int v = -1;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < 0 || s.size() > kIndexDigits) return std::nullopt;
  return v;
}

std::string joined(const std::vector<std::string>& items) {
  std::string list;
  for (const auto& v : items) list += (list.empty() ? "" : ", ") + v;
  return list;
}

ApiError invalid_parameter(const std::string& name, const std::string& message, json details = json::object()) {
  details["parameter"] = name;
  return {400, "invalid_parameter", message, details};
}

}  // namespace

std::string shown(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, kShownChars)) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out + (s.size() > kShownChars ? "..." : "");
}

bool valid_campaign_id(const std::string& s) {
  if (s.size() < 2 || s.size() > 1 + kCampaignDigits || s[0] != 'c' || s[1] == '0') return false;
  return all_digits(s.substr(1));
}

bool valid_study_id(const std::string& s) {
  if (s.size() < 3 || s.size() > 2 + kCampaignDigits || s.rfind("st", 0) != 0 || s[2] == '0') return false;
  return all_digits(s.substr(2));
}

bool valid_job_id(const std::string& s) {
  const auto a = s.find('-');
  if (a == std::string::npos || !(valid_campaign_id(s.substr(0, a)) || valid_study_id(s.substr(0, a)))) return false;
  const auto b = s.find('-', a + 1);
  if (b == std::string::npos) return false;
  auto index = [](const std::string& t) { return !t.empty() && t.size() <= kIndexDigits && all_digits(t); };
  return index(s.substr(a + 1, b - a - 1)) && index(s.substr(b + 1));
}

bool valid_sample_key(const std::string& s) {
  if (s.size() != 1 + kSampleKeyDigits || s[0] != 's') return false;
  return std::all_of(s.begin() + 1, s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string campaign_param(const httplib::Request& req) {
  const std::string id = req.matches[1].str();
  if (!valid_campaign_id(id))
    throw ApiError{400, "invalid_id", "campaign id '" + shown(id) + "' is malformed: campaign ids look like c12",
                   {{"parameter", "id"}}};
  return id;
}

std::string study_param(const httplib::Request& req) {
  const std::string id = req.matches[1].str();
  if (!valid_study_id(id))
    throw ApiError{400, "invalid_id", "study id '" + shown(id) + "' is malformed: study ids look like st4",
                   {{"parameter", "id"}}};
  return id;
}

int case_param(const httplib::Request& req, const orch::CampaignRow& c) {
  const std::string s = req.matches[2].str();
  const auto v = parse_index(s);
  if (!v)
    throw ApiError{400, "invalid_id", "case '" + shown(s) + "' is malformed: cases are numbered 0, 1, ...",
                   {{"parameter", "case"}}};
  if (*v >= c.cases)
    throw ApiError{404, "not_found",
                   "campaign " + c.id + " has no case " + s + " (it has " + std::to_string(c.cases) + ": 0.." +
                       std::to_string(c.cases - 1) + ")",
                   {{"parameter", "case"}}};
  return *v;
}

std::string job_param(const httplib::Request& req) {
  const std::string id = req.matches[1].str();
  if (!valid_job_id(id))
    throw ApiError{400, "invalid_id", "job id '" + shown(id) +
                       "' is malformed: job ids look like c12-3-0 (campaign-case-location) or st4-7-0 "
                       "(study-run-location)",
                   {{"parameter", "id"}}};
  return id;
}

std::string sample_param(const httplib::Request& req) {
  const std::string key = req.matches[1].str();
  if (!valid_sample_key(key))
    throw ApiError{400, "invalid_id",
                   "sample key '" + shown(key) + "' is malformed: sample keys look like s0123456789abcdef (s and " +
                       std::to_string(kSampleKeyDigits) + " lower-case hex digits)",
                   {{"parameter", "key"}}};
  return key;
}

void check_params(const httplib::Request& req, std::initializer_list<const char*> allowed) {
  for (const auto& [k, v] : req.params) {
    if (std::any_of(allowed.begin(), allowed.end(), [&k = k](const char* a) { return k == a; })) continue;
    const std::string list = joined(std::vector<std::string>(allowed.begin(), allowed.end()));
    throw invalid_parameter(k, "unknown query parameter '" + shown(k) + "'" +
                                   (list.empty() ? " (this route takes none)" : " (allowed: " + list + ")"));
  }
}

std::optional<std::string> param(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return std::nullopt;
  if (req.get_param_value_count(name) > 1)
    throw invalid_parameter(name, std::string("query parameter '") + name + "' is given more than once");
  return req.get_param_value(name);
}

double number_param(const httplib::Request& req, const char* name, double fallback, const Range& range) {
  const auto s = param(req, name);
  if (!s) return fallback;
  double v = 0;
  const auto [p, ec] = std::from_chars(s->data(), s->data() + s->size(), v);
  if (s->empty() || ec != std::errc() || p != s->data() + s->size() || !std::isfinite(v))
    throw invalid_parameter(name, std::string("query parameter '") + name + "' must be a number (got '" + shown(*s) + "')");
  const bool below = range.open_lo ? !(v > range.lo) : !(v >= range.lo);
  const bool above = range.open_hi ? !(v < range.hi) : !(v <= range.hi);
  if (below || above) {
    char b[160];
    std::snprintf(b, sizeof b, "query parameter '%s' must be in %s%g, %g%s (got %g)", name, range.open_lo ? "(" : "[",
                  range.lo, range.hi, range.open_hi ? ")" : "]", v);
    throw invalid_parameter(name, b);
  }
  return v;
}

int integer_param(const httplib::Request& req, const char* name, int fallback, int lo, int hi) {
  const double v = number_param(req, name, fallback, {double(lo), double(hi)});
  if (v != std::floor(v))
    throw invalid_parameter(name, std::string("query parameter '") + name + "' must be a whole number (got " +
                                      shown(*param(req, name)) + ")");
  return int(v);
}

std::string enum_param(const httplib::Request& req, const char* name, const std::vector<std::string>& values) {
  const auto s = param(req, name);
  if (!s) return values.front();
  if (std::find(values.begin(), values.end(), *s) != values.end()) return *s;
  throw invalid_parameter(name,
                          std::string("query parameter '") + name + "' must be one of " + joined(values) + " (got '" +
                              shown(*s) + "')",
                          {{"allowed", values}});
}

orch::Criteria criteria_params(const httplib::Request& req, const orch::CampaignRow& c) {
  const json& cr = c.normalized["criteria"];
  const orch::Criteria defaults;
  const Range fraction{0, 1};
  orch::Criteria k;
  k.alpha_cri = number_param(req, "alpha_cri", cr.value("alpha_cri", defaults.alpha_cri), fraction);
  // Early-stopped runs keep their verdicts final up to alpha_max only (README "Early stop"); a
  // store written before alpha_max existed has none, and its runs no such limit.
  const double alpha_max = cr.value("alpha_max", 1.0);
  if (c.normalized["fidelity"].value("early_stop", true) && k.alpha_cri > alpha_max)
    throw invalid_parameter("alpha_cri",
                            "query parameter 'alpha_cri' = " + common::short_number(k.alpha_cri) +
                                " exceeds the campaign's criteria.alpha_max = " + common::short_number(alpha_max) +
                                ": its runs stop early once their verdict is final for every alpha_cri up to "
                                "alpha_max (fidelity.early_stop)",
                            {{"alpha_max", alpha_max}});
  k.p_cri = number_param(req, "p_cri", cr.value("p_cri", defaults.p_cri), fraction);
  return k;
}

std::optional<orch::JobState> job_state_param(const httplib::Request& req) {
  const auto s = param(req, "state");
  if (!s) return std::nullopt;
  if (const auto state = orch::parse_state(*s)) return state;
  std::vector<std::string> names;
  for (orch::JobState st : orch::kJobStates) names.push_back(orch::state_name(st));
  throw invalid_parameter("state", "query parameter 'state' must be one of " + joined(names) + " (got '" + shown(*s) + "')");
}

std::optional<std::string> campaign_state_param(const httplib::Request& req) {
  const auto s = param(req, "state");
  if (s && std::find(kCampaignStates.begin(), kCampaignStates.end(), *s) == kCampaignStates.end())
    throw invalid_parameter("state", "query parameter 'state' must be one of " + joined(kCampaignStates) + " (got '" +
                                         shown(*s) + "')");
  return s;
}

std::string metric_param(const httplib::Request& req) {
  const std::string metric = param(req, "metric").value_or("max_f_boul");
  if (!common::is_metric(metric))
    throw invalid_parameter("metric",
                            "query parameter 'metric': unknown metric '" + shown(metric) + "' (one of " +
                                joined(common::metric_names()) + ")",
                            {{"allowed", common::metric_names()}});
  return metric;
}

std::optional<CaseRef> reference_param(const httplib::Request& req, const std::string& campaign) {
  const auto ref = param(req, "reference");
  if (!ref) return std::nullopt;
  std::string rc = campaign, rcase = *ref;
  if (const auto slash = ref->find('/'); slash != std::string::npos) {
    rc = ref->substr(0, slash);
    rcase = ref->substr(slash + 1);
  }
  if (!valid_campaign_id(rc))
    throw invalid_parameter("reference", "query parameter 'reference': campaign id '" + shown(rc) + "' is malformed (" +
                                             kReferenceForm + ")");
  const auto index = parse_index(rcase);
  if (!index)
    throw invalid_parameter("reference",
                            "query parameter 'reference': case '" + shown(rcase) + "' is malformed (" + kReferenceForm + ")");
  return CaseRef{rc, *index, rcase};
}

bool is_json_content(const httplib::Request& req) {
  std::string t = req.get_header_value("Content-Type");
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  std::string base = t.substr(0, t.find(';'));
  base.erase(std::remove(base.begin(), base.end(), ' '), base.end());
  return base == "application/json";
}


void require_json_content(const httplib::Request& req, const std::string& what) {
  if (!is_json_content(req))
    throw ApiError{415, "unsupported_media_type",
                   "a " + what + " is JSON: send it with Content-Type: application/json (got '" +
                       shown(req.get_header_value("Content-Type")) + "')"};
}

json json_body(const httplib::Request& req, const std::string& what) {
  if (req.body.empty()) throw ApiError{400, "invalid_json", "the request body is empty: send a " + what + " spec"};
  try {
    return common::parse_json_text(req.body);
  } catch (const common::JsonTextError& e) {
    throw ApiError{400, "invalid_json", std::string("the body is not JSON: ") + e.what(), {{"byte", e.byte()}}};
  }
}

ApiError invalid_spec(const std::string& code, const std::string& what, const std::vector<common::Violation>& v) {
  std::string msg = "invalid " + what + ": " + common::violations_text(v);
  if (msg.size() > kViolationMessageChars) msg = msg.substr(0, kViolationMessageChars) + "...";
  return {422, code, msg, {{"violations", common::violations_json(v)}}};
}

}  // namespace talus::api
