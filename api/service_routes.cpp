// The routes about talusd itself: GET / (the dashboard), /assets/chart.min.js, /healthz,
// /metrics (Prometheus text), /openapi.yaml and /v1/workers (the backend's slots).
#include <httplib.h>

#include "assets.h"
#include "params.h"
#include "prometheus.h"
#include "backend.h"
#include "server.h"
#include "store.h"
#include "talusd_assets.h"
#include "views.h"

namespace talus::api {

namespace {

// How long a browser may keep Chart.js (it changes only with the Debian package) [s].
constexpr int kChartCacheSeconds = 86400;

}  // namespace

void Api::dashboard(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(dashboard_html(), "text/html; charset=utf-8");
}

void Api::chart_script(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_header("Cache-Control", "max-age=" + std::to_string(kChartCacheSeconds));
  res.set_content(chart_js(), "text/javascript; charset=utf-8");
}

void Api::healthz(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  json workers = nullptr;
  if (backend_) {
    int alive = 0, busy = 0;
    for (const auto& s : backend_->status()) {
      alive += s.pid > 0;
      busy += s.busy;
    }
    workers = {{"total", backend_->size()}, {"alive", alive}, {"busy", busy}};
  }
  const orch::StoreStats st = store_.stats();  // throws (503) when the store cannot answer
  const orch::StoreHealth h = store_.health();
  json store = {{"campaigns", st.campaigns}, {"queued", st.jobs.queued}, {"writable", h.writable}};
  if (!h.writable) {
    // Nothing submitted or computed can be kept while this lasts: not healthy.
    store["error"] = h.error;
    store["since"] = h.since;
    return send_json(res, 503, {{"status", "store_unwritable"}, {"version", options_.version}, {"workers", workers},
                                {"store", store}});
  }
  send_json(res, 200, {{"status", "ok"}, {"version", options_.version}, {"workers", workers}, {"store", store}});
}

std::string Api::metrics_text() {
  return prometheus_text(store_.stats(), store_.health(), backend_, router_.requests().snapshot(), http_);
}

void Api::metrics(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(metrics_text(), "text/plain; version=0.0.4; charset=utf-8");
}

void Api::openapi(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(embedded::kOpenApi, "application/yaml");
}

void Api::workers(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  json a = json::array();
  if (backend_)
    for (const orch::SlotStatus& s : backend_->status()) a.push_back(worker_json(s));
  send_json(res, 200, {{"workers", a}});
}

}  // namespace talus::api
