#include "server.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <set>

#include "aggregate.h"
#include "common/metrics.h"
#include "common/numbers.h"
#include "common/bouncing.h"
#include "render.h"
#include "talusd_assets.h"

namespace talus::api {

using orch::CampaignRow;
using orch::JobRow;
using orch::JobState;

namespace {

using Clock = std::chrono::steady_clock;

const double kLatencyBuckets[] = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10};
constexpr std::size_t kBucketCount = sizeof kLatencyBuckets / sizeof kLatencyBuckets[0];

thread_local Clock::time_point t_request_start{};

const auto number = common::json_number;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n", "application/json");
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400: return "bad request";
    case 401: return "unauthorized";
    case 403: return "forbidden";
    case 404: return "not found";
    case 405: return "method not allowed";
    case 408: return "request timeout";
    case 413: return "payload too large";
    case 414: return "URI too long";
    case 415: return "unsupported media type";
    case 416: return "range not satisfiable";
    case 422: return "unprocessable entity";
    case 500: return "internal error";
    case 503: return "service unavailable";
    default: return "error";
  }
}

// --- request parameters -----------------------------------------------------------------------

bool valid_campaign_id(const std::string& s) {
  if (s.size() < 2 || s.size() > 19 || s[0] != 'c' || s[1] == '0') return false;
  return std::all_of(s.begin() + 1, s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool valid_job_id(const std::string& s) {
  // c<campaign>-<case>-<location>
  const auto a = s.find('-');
  if (a == std::string::npos || !valid_campaign_id(s.substr(0, a))) return false;
  const auto b = s.find('-', a + 1);
  if (b == std::string::npos) return false;
  auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 9 && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  return digits(s.substr(a + 1, b - a - 1)) && digits(s.substr(b + 1));
}

std::string shown(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out + (s.size() > 60 ? "..." : "");
}

std::string campaign_param(const httplib::Request& req) {
  const std::string id = req.matches[1].str();
  if (!valid_campaign_id(id))
    throw ApiError{400, "invalid_id", "campaign id '" + shown(id) + "' is malformed: campaign ids look like c12",
                   {{"parameter", "id"}}};
  return id;
}

int case_param(const httplib::Request& req, const CampaignRow& c) {
  const std::string s = req.matches[2].str();
  int v = -1;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < 0 || s.size() > 9)
    throw ApiError{400, "invalid_id", "case '" + shown(s) + "' is malformed: cases are numbered 0, 1, ...",
                   {{"parameter", "case"}}};
  if (v >= c.cases)
    throw ApiError{404, "not_found",
                   "campaign " + c.id + " has no case " + s + " (it has " + std::to_string(c.cases) + ": 0.." +
                       std::to_string(c.cases - 1) + ")",
                   {{"parameter", "case"}}};
  return v;
}

// Refuses query parameters not in `allowed`.
void check_params(const httplib::Request& req, std::initializer_list<const char*> allowed) {
  for (const auto& [k, v] : req.params) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw ApiError{400, "invalid_parameter",
                     "unknown query parameter '" + shown(k) + "'" +
                         (list.empty() ? " (this route takes none)" : " (allowed: " + list + ")"),
                     {{"parameter", k}}};
    }
  }
}

std::optional<std::string> param(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return std::nullopt;
  if (req.get_param_value_count(name) > 1)
    throw ApiError{400, "invalid_parameter", std::string("query parameter '") + name + "' is given more than once",
                   {{"parameter", name}}};
  return req.get_param_value(name);
}

double number_param(const httplib::Request& req, const char* name, double fallback, double lo, double hi,
                    bool open_lo = false, bool open_hi = false) {
  const auto s = param(req, name);
  if (!s) return fallback;
  double v = 0;
  const auto [p, ec] = std::from_chars(s->data(), s->data() + s->size(), v);
  if (s->empty() || ec != std::errc() || p != s->data() + s->size() || !std::isfinite(v))
    throw ApiError{400, "invalid_parameter", std::string("query parameter '") + name + "' must be a number (got '" + shown(*s) + "')",
                   {{"parameter", name}}};
  const bool below = open_lo ? !(v > lo) : !(v >= lo);
  const bool above = open_hi ? !(v < hi) : !(v <= hi);
  if (below || above) {
    char b[160];
    std::snprintf(b, sizeof b, "query parameter '%s' must be in %s%g, %g%s (got %g)", name, open_lo ? "(" : "[", lo, hi,
                  open_hi ? ")" : "]", v);
    throw ApiError{400, "invalid_parameter", b, {{"parameter", name}}};
  }
  return v;
}

std::string enum_param(const httplib::Request& req, const char* name, const std::vector<std::string>& values) {
  const auto s = param(req, name);
  if (!s) return values.front();
  if (std::find(values.begin(), values.end(), *s) != values.end()) return *s;
  std::string list;
  for (const auto& v : values) list += (list.empty() ? "" : ", ") + v;
  throw ApiError{400, "invalid_parameter",
                 std::string("query parameter '") + name + "' must be one of " + list + " (got '" + shown(*s) + "')",
                 {{"parameter", name}, {"allowed", values}}};
}

orch::Criteria criteria_params(const httplib::Request& req, const CampaignRow& c) {
  const json& cr = c.normalized["criteria"];
  orch::Criteria k;
  k.alpha_cri = number_param(req, "alpha_cri", cr.value("alpha_cri", 0.2), 0, 1);
  k.p_cri = number_param(req, "p_cri", cr.value("p_cri", 0.6), 0, 1);
  return k;
}

bool is_json_content(const httplib::Request& req) {
  std::string t = req.get_header_value("Content-Type");
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const auto semi = t.find(';');
  std::string base = t.substr(0, semi);
  base.erase(std::remove(base.begin(), base.end(), ' '), base.end());
  return base == "application/json";
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

json job_summary(const JobRow& j) {
  json e = nullptr;
  if (j.error_code) e = {{"code", *j.error_code}, {"message", j.error_message.value_or("")}};
  return {{"id", j.id},
          {"campaign", j.campaign},
          {"case", j.case_index},
          {"location", j.location},
          {"x", j.x},
          {"y", j.y},
          {"state", orch::state_name(j.state)},
          {"attempts", j.attempts},
          {"worker", j.worker ? json(*j.worker) : json(nullptr)},
          {"queued_at", number(j.queued_at)},
          {"started_at", number(j.started_at)},
          {"finished_at", number(j.finished_at)},
          {"wall", number(j.wall)},
          {"error", e}};
}

}  // namespace

void send_error(httplib::Response& res, const ApiError& e) {
  send_json(res, e.status, {{"error", {{"code", e.code}, {"message", e.message}, {"details", e.details}}}});
}

Api::Api(orch::Store& store, orch::WorkerPool* pool, ApiOptions options)
    : store_(store), pool_(pool), options_(std::move(options)) {
  using std::placeholders::_1;
  using std::placeholders::_2;
  auto h = [this](void (Api::*f)(const httplib::Request&, httplib::Response&)) {
    return [this, f](const httplib::Request& q, httplib::Response& r) { (this->*f)(q, r); };
  };
  add("GET", "/", false, h(&Api::dashboard));
  add("GET", "/assets/chart.min.js", false, h(&Api::chart_script));
  add("GET", "/healthz", false, h(&Api::healthz));
  add("GET", "/metrics", false, h(&Api::metrics));
  add("GET", "/openapi.yaml", false, h(&Api::openapi));
  add("GET", "/v1/campaigns", false, h(&Api::list));
  add("POST", "/v1/campaigns", true, h(&Api::submit));
  add("GET", "/v1/campaigns/{id}", false, h(&Api::get_campaign));
  add("POST", "/v1/campaigns/{id}/cancel", true, h(&Api::cancel));
  add("GET", "/v1/campaigns/{id}/diagram", false, h(&Api::diagram));
  add("GET", "/v1/campaigns/{id}/cases", false, h(&Api::cases));
  add("GET", "/v1/campaigns/{id}/cases/{case}/locations", false, h(&Api::locations));
  add("GET", "/v1/campaigns/{id}/cases/{case}/stats", false, h(&Api::stats));
  add("GET", "/v1/campaigns/{id}/jobs", false, h(&Api::campaign_jobs));
  add("GET", "/v1/jobs/{id}", false, h(&Api::get_job));
  add("GET", "/v1/jobs/{id}/series", false, h(&Api::series));
  add("GET", "/v1/workers", false, h(&Api::workers));
}

void Api::add(const std::string& method, const std::string& path, bool mutating, Handler handler) {
  static const std::regex param(R"(\{[a-z_]+\})");
  const std::string re = std::regex_replace(path, param, "([^/]+)");
  routes_.push_back({method, path, mutating, std::regex(re), std::move(handler)});
}

const Api::Route* Api::match(const std::string& method, const std::string& path,
                             std::vector<std::string>* allowed) const {
  const std::string m = method == "HEAD" ? "GET" : method;
  const Route* found = nullptr;
  for (const Route& r : routes_) {
    if (!std::regex_match(path, r.pattern)) continue;
    if (r.method == m) found = &r;
    else if (allowed) allowed->push_back(r.method);
  }
  return found;
}

void Api::install(httplib::Server& server) {
  server.set_payload_max_length(options_.max_body);
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    t_request_start = Clock::now();
    std::vector<std::string> allowed;
    const Route* r = match(req.method, req.path, &allowed);
    if (!r) {
      if (allowed.empty()) return httplib::Server::HandlerResponse::Unhandled;  // 404 below
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      res.set_header("Allow", list);
      send_error(res, {405, "method_not_allowed", req.method + " is not allowed on " + shown(req.path) + " (allowed: " + list + ")",
                       {{"allowed", allowed}}});
      return httplib::Server::HandlerResponse::Handled;
    }
    if (r->mutating && !options_.token.empty()) {
      const std::string auth = req.get_header_value("Authorization");
      const std::string prefix = "Bearer ";
      if (auth.empty() || auth.compare(0, prefix.size(), prefix) != 0 ||
          !constant_time_equal(auth.substr(prefix.size()), options_.token)) {
        res.set_header("WWW-Authenticate", "Bearer realm=\"talusd\"");
        send_error(res, {401, "unauthorized",
                         auth.empty() ? "this request needs a bearer token: Authorization: Bearer <token>"
                                      : "the bearer token is missing or invalid",
                         json::object()});
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  for (const Route& r : routes_) {
    const Handler* h = &r.handler;
    auto wrapped = [h](const httplib::Request& req, httplib::Response& res) {
      try {
        (*h)(req, res);
      } catch (const ApiError& e) {
        send_error(res, e);
      } catch (const orch::StoreError& e) {
        spdlog::error("{} {}: store: {}", req.method, req.path, e.what());
        send_error(res, {503, "store_unavailable", std::string("the store could not answer: ") + e.what(), json::object()});
      } catch (const std::exception& e) {
        spdlog::error("{} {}: {}", req.method, req.path, e.what());
        send_error(res, {500, "internal", std::string("internal error: ") + e.what(), json::object()});
      }
    };
    const std::string re = std::regex_replace(r.path, std::regex(R"(\{[a-z_]+\})"), "([^/]+)");
    if (r.method == "GET") server.Get(re, wrapped);
    else if (r.method == "POST") server.Post(re, wrapped);
  }
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;  // a handler's own error
    std::string code = "error", message = reason_phrase(res.status);
    switch (res.status) {
      case 404: code = "not_found"; message = "no route " + req.method + " " + shown(req.path) + " (see /openapi.yaml)"; break;
      case 413: code = "payload_too_large"; message = "the request body is larger than the limit"; break;
      case 400: code = "bad_request"; message = "malformed HTTP request"; break;
      case 414: code = "uri_too_long"; message = "the request URI is too long"; break;
      default: break;
    }
    send_error(res, {res.status, code, message, json::object()});
  });
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_error(res, {500, "internal", "internal error: " + what, json::object()});
  });
  server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    double seconds = -1;
    if (t_request_start != Clock::time_point{}) seconds = std::chrono::duration<double>(Clock::now() - t_request_start).count();
    t_request_start = {};
    const Route* r = match(req.method, req.path, nullptr);
    record(r ? r->path : "unmatched", req.method, res.status, seconds);
    spdlog::debug("{} {} -> {} ({:.1f} ms)", req.method, req.path, res.status, seconds * 1000);
  });
}

void Api::record(const std::string& route, const std::string& method, int status, double seconds) {
  std::lock_guard<std::mutex> lock(metrics_mutex_);
  RouteStats& s = requests_[{route, method.size() > 10 ? std::string("other") : method}];
  if (s.buckets.empty()) s.buckets.assign(kBucketCount, 0);
  ++s.by_status[status];
  if (seconds >= 0) {
    ++s.count;
    s.sum += seconds;
    for (std::size_t i = 0; i < kBucketCount; ++i)
      if (seconds <= kLatencyBuckets[i]) ++s.buckets[i];
  }
}

// --- handlers ----------------------------------------------------------------------------------

void Api::dashboard(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(dashboard_html(), "text/html; charset=utf-8");
}

void Api::chart_script(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_header("Cache-Control", "max-age=86400");
  res.set_content(chart_js(), "text/javascript; charset=utf-8");
}

void Api::healthz(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  json workers = nullptr;
  int alive = 0, busy = 0;
  if (pool_) {
    for (const auto& s : pool_->status()) {
      alive += s.pid > 0;
      busy += s.busy;
    }
    workers = {{"total", pool_->size()}, {"alive", alive}, {"busy", busy}};
  }
  const orch::StoreStats st = store_.stats();  // throws (503) when the store cannot answer
  send_json(res, 200, {{"status", "ok"}, {"version", options_.version}, {"workers", workers},
                       {"store", {{"campaigns", st.campaigns}, {"queued", st.jobs.queued}}}});
}

std::string Api::metrics_text() {
  const orch::StoreStats st = store_.stats();
  std::string out;
  auto line = [&](const std::string& s) { out += s + "\n"; };
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  line("# HELP talus_jobs Jobs by state (every campaign).");
  line("# TYPE talus_jobs gauge");
  line("talus_jobs{state=\"queued\"} " + std::to_string(st.jobs.queued));
  line("talus_jobs{state=\"running\"} " + std::to_string(st.jobs.running));
  line("talus_jobs{state=\"done\"} " + std::to_string(st.jobs.done));
  line("talus_jobs{state=\"failed\"} " + std::to_string(st.jobs.failed));
  line("talus_jobs{state=\"cancelled\"} " + std::to_string(st.jobs.cancelled));
  line("# HELP talus_queue_depth Jobs waiting for a worker.");
  line("# TYPE talus_queue_depth gauge");
  line("talus_queue_depth " + std::to_string(st.jobs.queued));
  line("# HELP talus_campaigns Campaigns in the store.");
  line("# TYPE talus_campaigns gauge");
  line("talus_campaigns " + std::to_string(st.campaigns));
  line("# HELP talus_results Stored results.");
  line("# TYPE talus_results gauge");
  line("talus_results " + std::to_string(st.results));
  line("# HELP talus_particle_steps_total Simulated particle-steps (grains x steps) of the stored results.");
  line("# TYPE talus_particle_steps_total counter");
  line("talus_particle_steps_total " + num(st.particle_steps));
  if (pool_) {
    int alive = 0, busy = 0;
    double rate = 0;
    for (const auto& s : pool_->status()) {
      alive += s.pid > 0;
      busy += s.busy;
      if (s.busy) rate += s.live.rate;
    }
    line("# HELP talus_workers Worker slots by state.");
    line("# TYPE talus_workers gauge");
    line("talus_workers{state=\"busy\"} " + std::to_string(busy));
    line("talus_workers{state=\"idle\"} " + std::to_string(alive - busy));
    line("talus_workers{state=\"down\"} " + std::to_string(pool_->size() - alive));
    line("# HELP talus_workers_total Worker slots configured.");
    line("# TYPE talus_workers_total gauge");
    line("talus_workers_total " + std::to_string(pool_->size()));
    line("# HELP talus_particle_steps_per_second Current throughput of the busy workers.");
    line("# TYPE talus_particle_steps_per_second gauge");
    line("talus_particle_steps_per_second " + num(rate));
    const orch::PoolCounters c = pool_->counters();
    line("# HELP talus_worker_events_total Worker and job events since the daemon started.");
    line("# TYPE talus_worker_events_total counter");
    const std::pair<const char*, std::uint64_t> events[] = {
        {"spawned", c.spawned}, {"spawn_failed", c.spawn_failures}, {"crashed", c.crashed}, {"hung", c.hung},
        {"retried", c.retried}, {"failed", c.failed},        {"done", c.done},       {"cancelled", c.cancelled}};
    for (const auto& [name, n] : events)
      line(std::string("talus_worker_events_total{event=\"") + name + "\"} " + std::to_string(n));
  }
  std::lock_guard<std::mutex> lock(metrics_mutex_);
  line("# HELP talus_http_requests_total HTTP requests answered, by route, method and status.");
  line("# TYPE talus_http_requests_total counter");
  for (const auto& [key, s] : requests_)
    for (const auto& [status, n] : s.by_status)
      line("talus_http_requests_total{route=\"" + key.first + "\",method=\"" + key.second + "\",status=\"" +
           std::to_string(status) + "\"} " + std::to_string(n));
  line("# HELP talus_http_request_duration_seconds Latency of HTTP requests, by route and method.");
  line("# TYPE talus_http_request_duration_seconds histogram");
  for (const auto& [key, s] : requests_) {
    const std::string labels = "route=\"" + key.first + "\",method=\"" + key.second + "\"";
    for (std::size_t i = 0; i < kBucketCount; ++i)
      line("talus_http_request_duration_seconds_bucket{" + labels + ",le=\"" + num(kLatencyBuckets[i]) + "\"} " +
           std::to_string(s.buckets[i]));
    line("talus_http_request_duration_seconds_bucket{" + labels + ",le=\"+Inf\"} " + std::to_string(s.count));
    line("talus_http_request_duration_seconds_sum{" + labels + "} " + num(s.sum));
    line("talus_http_request_duration_seconds_count{" + labels + "} " + std::to_string(s.count));
  }
  return out;
}

void Api::metrics(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(metrics_text(), "text/plain; version=0.0.4; charset=utf-8");
}

void Api::openapi(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  res.set_content(embedded::kOpenApi, "application/yaml");
}

CampaignRow Api::require_campaign(const std::string& id) {
  auto c = store_.campaign(id);
  if (!c) throw ApiError{404, "not_found", "no campaign " + id, {{"parameter", "id"}}};
  return *c;
}

json Api::campaign_json(const CampaignRow& c, bool full) {
  const orch::Counts& n = c.counts;
  const std::int64_t total = n.total();
  // Live progress of the running jobs, and rates measured on the done ones.
  double live_fraction = 0, live_rate = 0;
  int live_jobs = 0;
  if (pool_)
    for (const auto& [job, l] : pool_->live())
      if (l.campaign == c.id) {
        live_fraction += l.fraction;
        live_rate += l.rate;
        ++live_jobs;
      }
  double mean_wall = n.done > 0 ? c.done_wall / double(n.done) : store_.recent_mean_wall(50);
  const double measured_rate = c.done_wall > 0 ? c.done_particle_steps / c.done_wall : std::nan("");
  json eta = nullptr;
  const std::int64_t pending = n.queued + n.running;
  if (pending == 0) eta = 0.0;
  else if (std::isfinite(mean_wall) && !c.cancelled) {
    const double workers = pool_ ? double(pool_->size()) : 1.0;
    const double remaining_jobs = double(pending) - live_fraction;
    eta = std::max(0.0, remaining_jobs * mean_wall / workers);
  }
  json j = {{"id", c.id},
            {"name", c.name},
            {"state", c.state()},
            {"created", c.created},
            {"updated", c.updated},
            {"hash", c.hash},
            {"cases", c.cases},
            {"locations", c.locations},
            {"progress",
             {{"total", total},
              {"done", n.done},
              {"running", n.running},
              {"queued", n.queued},
              {"failed", n.failed},
              {"cancelled", n.cancelled},
              {"fraction", total > 0 ? double(n.done + n.failed + n.cancelled) / double(total) : 1.0}}},
            {"rate",
             {{"particle_steps_per_s", live_jobs > 0 ? number(live_rate) : number(measured_rate)},
              {"measured_particle_steps_per_s", number(measured_rate)},
              {"mean_job_wall", number(mean_wall)}}},
            {"eta_seconds", eta}};
  if (full) {
    json verbatim;
    try {
      verbatim = json::parse(c.spec);
    } catch (...) {
      verbatim = c.spec;
    }
    j["spec"] = verbatim;
    j["normalized"] = c.normalized;
    j["links"] = {{"diagram", "/v1/campaigns/" + c.id + "/diagram"},
                  {"cases", "/v1/campaigns/" + c.id + "/cases"},
                  {"jobs", "/v1/campaigns/" + c.id + "/jobs"}};
  }
  return j;
}

void Api::submit(const httplib::Request& req, httplib::Response& res) {
  if (!is_json_content(req))
    throw ApiError{415, "unsupported_media_type",
                   "a campaign is JSON: send it with Content-Type: application/json (got '" +
                       shown(req.get_header_value("Content-Type")) + "')",
                   json::object()};
  check_params(req, {});
  if (req.body.empty()) throw ApiError{400, "invalid_json", "the request body is empty: send a campaign spec", json::object()};
  json spec;
  try {
    spec = json::parse(req.body);
  } catch (const json::parse_error& e) {
    throw ApiError{400, "invalid_json", std::string("the body is not JSON: ") + e.what(), {{"byte", e.byte}}};
  }
  std::vector<orch::Violation> violations = orch::campaign_violations(spec, options_.limits);
  if (!violations.empty()) {
    std::string msg = "invalid campaign: " + common::violations_text(violations);
    if (msg.size() > 2000) msg = msg.substr(0, 2000) + "...";
    throw ApiError{422, "invalid_campaign", msg, {{"violations", common::violations_json(violations)}}};
  }
  const orch::Plan plan = orch::plan_campaign(spec, options_.limits);
  const orch::Submitted s = store_.submit(req.body, plan);
  if (s.created) {
    spdlog::info("campaign {} submitted: {} cases x {} locations = {} jobs", s.id, plan.cases.size(),
                 plan.locations.size(), plan.jobs());
    if (pool_) pool_->notify();
  }
  const CampaignRow c = require_campaign(s.id);
  json body = campaign_json(c, true);
  body["created"] = s.created;
  body["jobs"] = c.counts.total();
  res.set_header("Location", "/v1/campaigns/" + s.id);
  send_json(res, s.created ? 201 : 200, body);
}

void Api::list(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"state"});
  std::optional<std::string> state = param(req, "state");
  if (state && *state != "queued" && *state != "running" && *state != "completed" && *state != "cancelled")
    throw ApiError{400, "invalid_parameter",
                   "query parameter 'state' must be one of queued, running, completed, cancelled (got '" + shown(*state) + "')",
                   {{"parameter", "state"}}};
  json a = json::array();
  for (const CampaignRow& c : store_.campaigns())
    if (!state || c.state() == *state) a.push_back(campaign_json(c, false));
  send_json(res, 200, {{"campaigns", a}});
}

void Api::get_campaign(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  send_json(res, 200, campaign_json(require_campaign(campaign_param(req)), true));
}

void Api::cancel(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string id = campaign_param(req);
  const auto running = store_.cancel(id);
  if (!running) throw ApiError{404, "not_found", "no campaign " + id, {{"parameter", "id"}}};
  if (pool_) pool_->cancel_jobs(*running);
  spdlog::info("campaign {} cancelled ({} running jobs stopped)", id, running->size());
  json body = campaign_json(require_campaign(id), false);
  body["stopping"] = *running;
  send_json(res, 200, body);
}

void Api::diagram(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "p_cri", "format"});
  const CampaignRow c = require_campaign(campaign_param(req));
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv", "svg"});
  const orch::Diagram d = orch::diagram(store_.cases(c.id), int(c.locations), store_.jobs(c.id, std::nullopt, true), k);
  if (format == "csv") {
    res.set_content(orch::diagram_csv(d), "text/csv; charset=utf-8");
  } else if (format == "svg") {
    res.set_content(diagram_svg(d, c.id, c.name), "image/svg+xml");
  } else {
    json body = orch::diagram_json(d);
    body["campaign"] = c.id;
    body["state"] = c.state();
    send_json(res, 200, body);
  }
}

namespace {

const char* const kCaseMetrics[] = {"max_f_boul", "rebound_velocity", "max_penetration", "impact_duration"};

}  // namespace

void Api::cases(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "p_cri", "format"});
  const CampaignRow c = require_campaign(campaign_param(req));
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const std::vector<JobRow> jobs = store_.jobs(c.id, std::nullopt, true);
  const orch::Diagram d = orch::diagram(store_.cases(c.id), int(c.locations), jobs, k);
  json rows = json::array();
  for (const orch::CaseResult& r : d.cases) {
    json row = {{"case", r.spec.index},
                {"radius_rm", r.spec.radius_rm},
                {"thickness_rm", r.spec.thickness_rm},
                {"sample", r.spec.sample},
                {"locations", r.locations},
                {"done", r.done},
                {"failed", r.failed},
                {"pending", r.queued + r.running},
                {"bounced", r.bounced},
                {"fraction", number(r.fraction)},
                {"verdict", r.bounce ? json(*r.bounce ? "bounce" : "no_bounce") : json(nullptr)},
                {"complete", r.complete}};
    json m = json::object();
    for (const char* name : kCaseMetrics) m[name] = orch::summary_json(orch::case_summary(jobs, r.spec.index, name));
    row["metrics"] = m;
    rows.push_back(row);
  }
  if (format == "csv") {
    std::vector<std::string> cols = {"case", "radius_rm", "thickness_rm", "locations", "done", "failed",
                                     "pending", "bounced", "fraction", "verdict", "complete"};
    json flat = json::array();
    for (const json& r : rows) {
      json f = r;
      for (const char* name : kCaseMetrics) {
        f[std::string(name) + "_mean"] = r["metrics"][name]["mean"];
        f[std::string(name) + "_s"] = r["metrics"][name]["s"];
      }
      flat.push_back(f);
    }
    for (const char* name : kCaseMetrics) {
      cols.push_back(std::string(name) + "_mean");
      cols.push_back(std::string(name) + "_s");
    }
    res.set_content(csv_table(cols, flat), "text/csv; charset=utf-8");
    return;
  }
  send_json(res, 200, {{"campaign", c.id},
                       {"criteria", {{"alpha_cri", k.alpha_cri}, {"p_cri", k.p_cri}}},
                       {"cases", rows}});
}

void Api::locations(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"alpha_cri", "format"});
  const CampaignRow c = require_campaign(campaign_param(req));
  const int ci = case_param(req, c);
  const orch::Criteria k = criteria_params(req, c);
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const auto cases = store_.cases(c.id);
  json rows = json::array();
  for (const JobRow& j : store_.jobs(c.id, ci, true)) {
    json row = job_summary(j);
    const bool done = j.state == JobState::done;
    row["bounced"] = done ? json(common::local_bounce(j.metrics, k.alpha_cri)) : json(nullptr);
    double fmin = std::nan("");
    if (done && j.metrics.contains("window_forces"))
      for (const json& f : j.metrics["window_forces"])
        if (f.is_number()) fmin = std::isnan(fmin) ? f.get<double>() : std::min(fmin, f.get<double>());
    row["min_window_force"] = number(fmin);
    for (const char* name : {"t_prime", "weight", "max_f_boul", "rebound_velocity", "max_penetration",
                             "final_penetration", "impact_duration"})
      row[name] = done && j.metrics.contains(name) ? j.metrics[name] : json(nullptr);
    row["error"] = j.error_code ? json{{"code", *j.error_code}, {"message", j.error_message.value_or("")}} : json(nullptr);
    rows.push_back(row);
  }
  if (format == "csv") {
    json flat = json::array();
    for (json r : rows) {
      r["error_code"] = r["error"].is_object() ? r["error"]["code"] : json(nullptr);
      flat.push_back(r);
    }
    res.set_content(csv_table({"location", "x", "y", "id", "state", "attempts", "bounced", "t_prime", "min_window_force",
                               "weight", "max_f_boul", "rebound_velocity", "max_penetration", "final_penetration",
                               "impact_duration", "error_code"},
                              flat),
                    "text/csv; charset=utf-8");
    return;
  }
  const orch::CaseSpec& cs = cases.at(std::size_t(ci));
  send_json(res, 200, {{"campaign", c.id},
                       {"case", ci},
                       {"radius_rm", cs.radius_rm},
                       {"thickness_rm", cs.thickness_rm},
                       {"alpha_cri", k.alpha_cri},
                       {"locations", rows}});
}

void Api::stats(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"metric", "reference", "confidence"});
  const CampaignRow c = require_campaign(campaign_param(req));
  const int ci = case_param(req, c);
  const std::string metric = param(req, "metric").value_or("max_f_boul");
  if (!common::is_metric(metric)) {
    std::string list;
    for (const auto& m : common::metric_names()) list += (list.empty() ? "" : ", ") + m;
    throw ApiError{400, "invalid_parameter", "query parameter 'metric': unknown metric '" + shown(metric) + "' (one of " + list + ")",
                   {{"parameter", "metric"}, {"allowed", common::metric_names()}}};
  }
  const double confidence = number_param(req, "confidence", options_.confidence, 0, 1, true, true);
  const std::vector<JobRow> jobs = store_.jobs(c.id, ci, true);
  const std::vector<double> values = orch::case_values(jobs, ci, metric);
  std::optional<std::vector<double>> ref_values;
  json ref_info = nullptr;
  if (const auto ref = param(req, "reference")) {
    // "<case>" (same campaign) or "<campaign>/<case>".
    std::string rc = c.id, rcase = *ref;
    if (const auto slash = ref->find('/'); slash != std::string::npos) {
      rc = ref->substr(0, slash);
      rcase = ref->substr(slash + 1);
    }
    if (!valid_campaign_id(rc))
      throw ApiError{400, "invalid_parameter", "query parameter 'reference': campaign id '" + shown(rc) + "' is malformed (use <case> or <campaign>/<case>, e.g. 3 or c2/3)",
                     {{"parameter", "reference"}}};
    int rci = -1;
    const auto [p, ec] = std::from_chars(rcase.data(), rcase.data() + rcase.size(), rci);
    if (ec != std::errc() || p != rcase.data() + rcase.size() || rci < 0 || rcase.size() > 9)
      throw ApiError{400, "invalid_parameter", "query parameter 'reference': case '" + shown(rcase) + "' is malformed (use <case> or <campaign>/<case>, e.g. 3 or c2/3)",
                     {{"parameter", "reference"}}};
    const auto rcamp = store_.campaign(rc);
    if (!rcamp) throw ApiError{404, "not_found", "reference campaign " + rc + " does not exist", {{"parameter", "reference"}}};
    if (rci >= rcamp->cases)
      throw ApiError{404, "not_found", "reference campaign " + rc + " has no case " + rcase, {{"parameter", "reference"}}};
    ref_values = orch::case_values(store_.jobs(rc, rci, true), rci, metric);
    ref_info = {{"campaign", rc}, {"case", rci}};
  }
  json body = orch::stats_json(values, ref_values ? &*ref_values : nullptr, confidence);
  body["campaign"] = c.id;
  body["case"] = ci;
  body["metric"] = metric;
  body["locations"] = c.locations;
  body["values"] = values;
  if (ref_values) {
    body["reference"]["campaign"] = ref_info["campaign"];
    body["reference"]["case"] = ref_info["case"];
  }
  send_json(res, 200, body);
}

void Api::campaign_jobs(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"state"});
  const CampaignRow c = require_campaign(campaign_param(req));
  std::optional<JobState> state;
  if (const auto s = param(req, "state")) {
    state = orch::parse_state(*s);
    if (!state)
      throw ApiError{400, "invalid_parameter",
                     "query parameter 'state' must be one of queued, running, done, failed, cancelled (got '" + shown(*s) + "')",
                     {{"parameter", "state"}}};
  }
  json a = json::array();
  for (const JobRow& j : store_.jobs(c.id, std::nullopt, false))
    if (!state || j.state == *state) a.push_back(job_summary(j));
  send_json(res, 200, {{"campaign", c.id}, {"jobs", a}});
}

void Api::get_job(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  const std::string id = req.matches[1].str();
  if (!valid_job_id(id))
    throw ApiError{400, "invalid_id", "job id '" + shown(id) + "' is malformed: job ids look like c12-3-0 (campaign-case-location)",
                   {{"parameter", "id"}}};
  const auto j = store_.job(id);
  if (!j) throw ApiError{404, "not_found", "no job " + id, {{"parameter", "id"}}};
  json body = job_summary(*j);
  body["metrics"] = j->metrics.is_null() ? json(nullptr) : j->metrics;
  body["run"] = j->run.is_null() ? json(nullptr) : j->run;
  body["scene"] = j->scene;
  json attempts = json::array();
  for (const orch::Attempt& a : store_.attempts(id))
    attempts.push_back({{"attempt", a.attempt}, {"started", number(a.started)}, {"finished", number(a.finished)},
                        {"worker", a.worker}, {"outcome", a.outcome}, {"code", a.code}, {"message", a.message}});
  body["history"] = attempts;
  json live = nullptr;
  if (pool_ && j->state == JobState::running) {
    const auto l = pool_->live();
    if (auto it = l.find(id); it != l.end())
      live = {{"phase", it->second.phase}, {"fraction", it->second.fraction}, {"time", it->second.time},
              {"particle_steps_per_s", it->second.rate}, {"wall", it->second.wall}};
  }
  body["progress"] = live;
  body["links"] = {{"series", "/v1/jobs/" + id + "/series"}, {"campaign", "/v1/campaigns/" + j->campaign}};
  send_json(res, 200, body);
}

void Api::series(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {"format"});
  const std::string id = req.matches[1].str();
  if (!valid_job_id(id))
    throw ApiError{400, "invalid_id", "job id '" + shown(id) + "' is malformed: job ids look like c12-3-0 (campaign-case-location)",
                   {{"parameter", "id"}}};
  const std::string format = enum_param(req, "format", {"json", "csv"});
  const auto j = store_.job(id);
  if (!j) throw ApiError{404, "not_found", "no job " + id, {{"parameter", "id"}}};
  const auto s = store_.series(id);
  if (!s)
    throw ApiError{404, "no_result", "job " + id + " has no result (state " + orch::state_name(j->state) + ")",
                   {{"state", orch::state_name(j->state)}}};
  if (format == "csv") {
    std::vector<std::string> cols;
    for (const json& c : (*s)["columns"]) cols.push_back(c.get<std::string>());
    res.set_content(csv_table(cols, (*s)["rows"]), "text/csv; charset=utf-8");
    return;
  }
  json body = *s;
  body["job"] = id;
  send_json(res, 200, body);
}

void Api::workers(const httplib::Request& req, httplib::Response& res) {
  check_params(req, {});
  json a = json::array();
  if (pool_)
    for (const orch::SlotStatus& s : pool_->status())
      a.push_back({{"slot", s.slot},
                   {"pid", s.pid > 0 ? json(s.pid) : json(nullptr)},
                   {"busy", s.busy},
                   {"sample", s.sample.empty() ? json(nullptr) : json(s.sample)},
                   {"engine", s.engine},
                   {"starts", s.restarts},
                   {"job", s.busy ? json(s.live.job) : json(nullptr)},
                   {"attempt", s.busy ? json(s.live.attempt) : json(nullptr)},
                   {"phase", s.busy ? json(s.live.phase) : json(nullptr)},
                   {"fraction", s.busy ? json(s.live.fraction) : json(nullptr)},
                   {"particle_steps_per_s", s.busy ? json(s.live.rate) : json(nullptr)}});
  send_json(res, 200, {{"workers", a}});
}

}  // namespace talus::api
