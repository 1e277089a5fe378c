// The HTTP API of SERVICE.md (cpp-httplib): routes, validation of requests, JSON / CSV / SVG
// rendering, bearer-token check for mutating requests, JSON errors
// {"error": {"code", "message", "details"}}, request metrics.
#pragma once
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "campaign.h"
#include "scheduler.h"
#include "store.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace talus::api {

using nlohmann::json;

struct ApiOptions {
  std::string token;                  // "" : no authentication
  std::size_t max_body = 1u << 20;    // [bytes] larger request bodies get 413
  orch::Limits limits;
  double confidence = 0.95;           // default C of the stats CI
  std::string version = "0.1.0";
};

// An error answered as {"error": {code, message, details}} with `status`.
struct ApiError {
  int status;
  std::string code;
  std::string message;
  json details = json::object();
};

class Api {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
  struct Route {
    std::string method;       // GET, POST
    std::string path;         // OpenAPI form, e.g. /v1/campaigns/{id}
    bool mutating = false;    // needs the token when one is configured
    std::regex pattern;       // path with each {param} as ([^/]+)
    Handler handler;
  };

  Api(orch::Store& store, orch::WorkerPool* pool, ApiOptions options);

  // Registers every route and the pre-routing, error and logging handlers.
  void install(httplib::Server& server);
  const std::vector<Route>& routes() const { return routes_; }
  std::string metrics_text();

 private:
  void add(const std::string& method, const std::string& path, bool mutating, Handler h);
  const Route* match(const std::string& method, const std::string& path, std::vector<std::string>* allowed) const;
  void record(const std::string& route, const std::string& method, int status, double seconds);

  // Handlers.
  void dashboard(const httplib::Request&, httplib::Response&);
  void chart_script(const httplib::Request&, httplib::Response&);
  void healthz(const httplib::Request&, httplib::Response&);
  void metrics(const httplib::Request&, httplib::Response&);
  void openapi(const httplib::Request&, httplib::Response&);
  void submit(const httplib::Request&, httplib::Response&);
  void list(const httplib::Request&, httplib::Response&);
  void get_campaign(const httplib::Request&, httplib::Response&);
  void cancel(const httplib::Request&, httplib::Response&);
  void diagram(const httplib::Request&, httplib::Response&);
  void cases(const httplib::Request&, httplib::Response&);
  void locations(const httplib::Request&, httplib::Response&);
  void stats(const httplib::Request&, httplib::Response&);
  void campaign_jobs(const httplib::Request&, httplib::Response&);
  void get_job(const httplib::Request&, httplib::Response&);
  void series(const httplib::Request&, httplib::Response&);
  void workers(const httplib::Request&, httplib::Response&);

  json campaign_json(const orch::CampaignRow& c, bool full);
  orch::CampaignRow require_campaign(const std::string& id);

  orch::Store& store_;
  orch::WorkerPool* pool_;
  ApiOptions options_;
  std::vector<Route> routes_;

  struct RouteStats {
    std::map<int, std::uint64_t> by_status;
    std::vector<std::uint64_t> buckets;  // cumulative counts per kLatencyBuckets
    double sum = 0;
    std::uint64_t count = 0;
  };
  std::mutex metrics_mutex_;
  std::map<std::pair<std::string, std::string>, RouteStats> requests_;  // (route, method)
};

// Writes the error as JSON on the response.
void send_error(httplib::Response& res, const ApiError& e);

}  // namespace talus::api
