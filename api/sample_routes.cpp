// The sample routes: GET /v1/samples (every sample, what determines it and a summary of how it
// came out) and GET /v1/samples/{key} (one sample with the engine's full report of its
// preparation: method, H obtained against the target, porosity, coordination, and the quality
// block with its depth profile, surface and floating grains). The report is the run.sample the
// engine sent with a result (orchestrator/queue.cpp complete()), served verbatim; null until a
// run on the sample reported it.
#include <httplib.h>

#include "common/numbers.h"
#include "params.h"
#include "server.h"
#include "store.h"

namespace talus::api {

namespace {

using common::json_number;

// The field of the engine's report the listing leaves out: one row per depth slice, the bulk of
// the report (GET one sample has it).
constexpr const char* kQuality = "quality";
constexpr const char* kProfile = "profile";

// key, dimension, thickness_rm, medium, runs, first_used, last_used, prepared, sample (the
// engine's report, or null), jobs; `brief` drops sample.quality.profile.
json sample_json(const orch::SampleRow& s, bool brief) {
  json report = s.info;
  if (brief && report.is_object() && report.contains(kQuality) && report[kQuality].is_object())
    report[kQuality].erase(kProfile);
  return {{"key", s.key},
          {"dimension", s.dimension},
          {"thickness_rm", json_number(s.thickness_rm)},
          {"medium", s.medium},
          {"runs", s.runs},
          {"first_used", json_number(s.first_used)},
          {"last_used", json_number(s.last_used)},
          {"prepared", !s.info.is_null()},
          {"sample", report},
          {"jobs", s.jobs}};
}

}  // namespace

void Api::list_samples(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  json a = json::array();
  for (const orch::SampleRow& s : store_.samples()) a.push_back(sample_json(s, true));
  send_json(res, 200, {{"samples", a}});
}

void Api::get_sample(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string key = sample_param(req);
  const auto s = store_.sample(key);
  if (!s) throw ApiError{404, "not_found", "no sample " + key, {{"parameter", "key"}}};
  send_json(res, 200, sample_json(*s, false));
}

}  // namespace talus::api
