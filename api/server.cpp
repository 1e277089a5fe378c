// The Api's route table: which handler answers which method and path (server.h). The handlers
// are in the *_routes.cpp files.
#include "server.h"

#include "analyses.h"
#include "store.h"

#ifndef TALUS_VERSION
#error "TALUS_VERSION (the project's version) is set by api/CMakeLists.txt"
#endif

namespace talus::api {

const std::string& build_version() {
  static const std::string version = TALUS_VERSION;
  return version;
}

Api::Api(orch::Store& store, orch::Backend* backend, ApiOptions options)
    : store_(store), backend_(backend), options_(std::move(options)), router_(options_.token, options_.auth_all, options_.max_body) {
  auto h = [this](void (Api::*f)(const httplib::Request&, httplib::Response&)) {
    return [this, f](const httplib::Request& q, httplib::Response& r) { (this->*f)(q, r); };
  };
  constexpr Access kMutating = Access::mutating, kReading = Access::reading, kOpen = Access::open;
  router_.add("GET", "/", kOpen, h(&Api::dashboard));
  router_.add("GET", "/assets/chart.min.js", kOpen, h(&Api::chart_script));
  router_.add("GET", "/healthz", kOpen, h(&Api::healthz));
  router_.add("GET", "/metrics", kReading, h(&Api::metrics));
  router_.add("GET", "/openapi.yaml", kReading, h(&Api::openapi));
  router_.add("GET", "/v1/campaigns", kReading, h(&Api::list));
  router_.add("POST", "/v1/campaigns", kMutating, h(&Api::submit));
  router_.add("GET", "/v1/campaigns/{id}", kReading, h(&Api::get_campaign));
  router_.add("POST", "/v1/campaigns/{id}/cancel", kMutating, h(&Api::cancel));
  router_.add("GET", "/v1/campaigns/{id}/fidelity", kReading, h(&Api::campaign_fidelity));
  router_.add("GET", "/v1/campaigns/{id}/diagram", kReading, h(&Api::diagram));
  router_.add("GET", "/v1/campaigns/{id}/cases", kReading, h(&Api::cases));
  router_.add("GET", "/v1/campaigns/{id}/cases/{case}/locations", kReading, h(&Api::locations));
  router_.add("GET", "/v1/campaigns/{id}/cases/{case}/stats", kReading, h(&Api::stats));
  router_.add("GET", "/v1/campaigns/{id}/calibration", kReading, h(&Api::calibration));
  router_.add("GET", "/v1/campaigns/{id}/jobs", kReading, h(&Api::campaign_jobs));
  router_.add("GET", "/v1/studies", kReading, h(&Api::list_studies));
  router_.add("POST", "/v1/studies", kMutating, h(&Api::submit_study));
  router_.add("GET", "/v1/studies/{id}", kReading, h(&Api::get_study));
  router_.add("POST", "/v1/studies/{id}/cancel", kMutating, h(&Api::cancel_study));
  router_.add("GET", "/v1/studies/{id}/variants", kReading, h(&Api::study_variants));
  router_.add("GET", "/v1/studies/{id}/chart", kReading, h(&Api::study_chart));
  router_.add("GET", "/v1/jobs/{id}", kReading, h(&Api::get_job));
  router_.add("GET", "/v1/jobs/{id}/series", kReading, h(&Api::series));
  for (const AnalysisRoute& a : kAnalyses)
    router_.add("GET", std::string("/v1/jobs/{id}/") + a.route, kReading,
                [this, &a](const httplib::Request& q, httplib::Response& r) { job_analysis(a, q, r); });
  router_.add("GET", "/v1/jobs/{id}/frames", kReading, h(&Api::job_frames));
  router_.add("GET", "/v1/jobs/{id}/frames/{name}", kReading, h(&Api::job_frame_file));
  router_.add("GET", "/v1/jobs/{id}/frames.zip", kReading, h(&Api::job_frames_zip));
  router_.add("GET", "/v1/samples", kReading, h(&Api::list_samples));
  router_.add("GET", "/v1/samples/{key}", kReading, h(&Api::get_sample));
  router_.add("GET", "/v1/workers", kReading, h(&Api::workers));
}

orch::CampaignRow Api::require_campaign(const std::string& id, const char* only) {
  auto c = store_.campaign(id);
  if (!c || (c->kind != orch::kKindCampaign && c->kind != orch::kKindCalibration))
    throw ApiError{404, "not_found", "no campaign " + id, {{"parameter", "id"}}};
  auto what = [](const std::string& kind) { return kind == orch::kKindCalibration ? "a calibration" : "an impact campaign"; };
  if (only && c->kind != only)
    throw ApiError{409, "wrong_kind", "campaign " + id + " is " + what(c->kind) + ": this route answers for " + what(only),
                   {{"parameter", "id"}, {"kind", c->kind}, {"expected", only}}};
  return *c;
}

}  // namespace talus::api
