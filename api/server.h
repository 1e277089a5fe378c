// The HTTP API of SERVICE.md (cpp-httplib): which handler answers which route, and the handlers.
// What every request goes through (405, token, error envelope, request log) is router.h; the
// reading of parameters params.h; the JSON rows views.h; CSV csv.h; SVG svg.h; /metrics
// prometheus.h. The handlers live by subject: campaign_routes.cpp (submit, list, get, cancel),
// study_routes.cpp (a fidelity study: submit, list, get, variants, chart, cancel),
// result_routes.cpp (diagram, cases, locations, stats), calibration_routes.cpp (a calibration's
// submission and its tests, envelopes and verdicts), job_routes.cpp (a campaign's jobs, a job,
// its series, its analyses), frame_files.cpp (a job's ParaView frames: listing, files, zip),
// sample_routes.cpp (the samples and the engine's report of each preparation),
// service_routes.cpp (dashboard, assets, health, metrics, OpenAPI, workers).
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "campaign.h"  // Limits
#include "http_server.h"
#include "records.h"   // CampaignRow
#include "router.h"

namespace talus::common {
struct StudyPlan;
}  // namespace talus::common

namespace talus::orch {
class Store;
class Backend;
}  // namespace talus::orch

namespace talus::api {

using nlohmann::json;
struct AnalysisRoute;

// This build's version (CMake's PROJECT_VERSION).
const std::string& build_version();

struct ApiOptions {
  std::string token;                  // "" : no authentication
  bool auth_all = false;              // the token for reads too (--auth all), not only for POSTs
  std::size_t max_body = 1u << 20;    // [bytes] larger request bodies get 413
  orch::Limits limits;
  double confidence = 0.95;           // default C of the stats CI
  std::string version = build_version();  // as /healthz reports it
  // Where the engine writes each job's ParaView frames (<outputs_dir>/<job>/frames.pvd and
  // frames/*.vtp, scene analysis.frames; talusd --outputs-dir). "": the frames are listed but their
  // files not served.
  std::string outputs_dir;
};

class Api {
 public:
  using Handler = Router::Handler;
  using Route = Router::Route;

  // backend may be null (the API over the store alone, as in tests).
  Api(orch::Store& store, orch::Backend* backend, ApiOptions options);

  // Registers every route and the pre-routing, error and logging handlers; /metrics reports the
  // server's connection counts.
  void install(HttpServer& server) {
    router_.install(server);
    http_ = &server.counters();
  }
  const std::vector<Route>& routes() const { return router_.routes(); }
  std::string metrics_text();

 private:
  // service_routes.cpp
  void dashboard(const httplib::Request&, httplib::Response&);
  void chart_script(const httplib::Request&, httplib::Response&);
  void healthz(const httplib::Request&, httplib::Response&);
  void metrics(const httplib::Request&, httplib::Response&);
  void openapi(const httplib::Request&, httplib::Response&);
  void workers(const httplib::Request&, httplib::Response&);
  // campaign_routes.cpp
  void submit(const httplib::Request&, httplib::Response&);
  void list(const httplib::Request&, httplib::Response&);
  void get_campaign(const httplib::Request&, httplib::Response&);
  void cancel(const httplib::Request&, httplib::Response&);
  void campaign_fidelity(const httplib::Request&, httplib::Response&);
  // result_routes.cpp
  void diagram(const httplib::Request&, httplib::Response&);
  void cases(const httplib::Request&, httplib::Response&);
  void locations(const httplib::Request&, httplib::Response&);
  void stats(const httplib::Request&, httplib::Response&);
  // calibration_routes.cpp (its submission: campaign_routes.cpp)
  void calibration(const httplib::Request&, httplib::Response&);
  void submit_calibration(const httplib::Request&, httplib::Response&, const json& spec, bool dry_run, int slots);
  // campaign_routes.cpp: the answer of a submission (201 created, 200 the identical live one).
  void send_submitted(const orch::Submitted& s, httplib::Response& res);
  // study_routes.cpp
  void submit_study(const httplib::Request&, httplib::Response&);
  void list_studies(const httplib::Request&, httplib::Response&);
  void get_study(const httplib::Request&, httplib::Response&);
  void study_variants(const httplib::Request&, httplib::Response&);
  void study_chart(const httplib::Request&, httplib::Response&);
  void cancel_study(const httplib::Request&, httplib::Response&);
  // job_routes.cpp
  void campaign_jobs(const httplib::Request&, httplib::Response&);
  void get_job(const httplib::Request&, httplib::Response&);
  void series(const httplib::Request&, httplib::Response&);
  void job_analysis(const AnalysisRoute& analysis, const httplib::Request&, httplib::Response&);
  // frame_files.cpp
  void job_frames(const httplib::Request&, httplib::Response&);
  void job_frame_file(const httplib::Request&, httplib::Response&);
  void job_frames_zip(const httplib::Request&, httplib::Response&);
  // sample_routes.cpp
  void list_samples(const httplib::Request&, httplib::Response&);
  void get_sample(const httplib::Request&, httplib::Response&);

  // The campaign (an impact campaign or a calibration), or 404. With `only` (campaign.h's kinds),
  // one of the other kind is 409 wrong_kind: its results are not of that route.
  orch::CampaignRow require_campaign(const std::string& id, const char* only = nullptr);
  // The stored analysis `key` of a done job (job_routes.cpp); 404 not_found when there is no such
  // job, no_result before it is done, no_analysis when its scene did not ask for it.
  json stored_analysis(const std::string& job, const char* key);
  // The study, or 404.
  orch::CampaignRow require_study(const std::string& id);
  // The study's plan, expanded once from its stored spec and kept (by content hash).
  std::shared_ptr<const common::StudyPlan> study_plan(const orch::CampaignRow& study);
  // common::study_report of the stored runs, each variant with the jobs of its scenes, and the
  // study's id, state and run progress.
  json study_report(const orch::CampaignRow& study);
  // id, name, state, variants, run progress; `full` adds the design, reference, Pareto front,
  // stability boundaries, specs and links.
  json study_json(const orch::CampaignRow& study, bool full);
  // views.h campaign_json with the backend's live progress and the store's recent pace.
  json campaign_json(const orch::CampaignRow& c, bool full);

  orch::Store& store_;
  orch::Backend* backend_;
  ApiOptions options_;
  Router router_;
  const HttpCounters* http_ = nullptr;  // the server install() registered on
  std::mutex plans_mutex_;
  std::map<std::string, std::shared_ptr<const common::StudyPlan>> plans_;
};

}  // namespace talus::api
