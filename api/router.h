// The route table of talusd and what every request goes through before and after its handler:
// path matching with {param} captures, 405 with `Allow` for a known path and another method,
// the bearer-token check (of mutating routes, or of every route but the open ones with
// --auth all), the JSON error envelope
// {"error": {"code", "message", "details"}} for every failure (a handler's ApiError, the store's
// 503, cpp-httplib's own 404 / 413 / 400 / 414), and the request log (counts by status and a
// latency histogram per route) that /metrics reports.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <utility>
#include <vector>

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace talus::api {

using nlohmann::json;

// An error answered as {"error": {code, message, details}} with `status`.
struct ApiError {
  int status;
  std::string code;
  std::string message;
  json details = json::object();
};

// The body as indented JSON (invalid UTF-8 replaced), with `status`.
void send_json(httplib::Response& res, int status, const json& body);
// Writes the error as JSON on the response.
void send_error(httplib::Response& res, const ApiError& e);
// The error's body, as send_error writes it (for answers written without a Response).
std::string error_body(const ApiError& e);
// The reason phrase of an HTTP status ("request timeout").
const char* reason_phrase(int status);

// Requests answered, per (route, method): counts by status and the latency histogram.
class RequestLog {
 public:
  // Upper bounds [s] of the latency histogram's buckets (Prometheus' default spread).
  static constexpr std::array<double, 13> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                                      0.25,  0.5,    1,     2.5,  5,     10};
  struct Route {
    std::map<int, std::uint64_t> by_status;
    std::array<std::uint64_t, kBuckets.size()> buckets{};  // cumulative: requests <= each bound
    double sum = 0;                                         // [s] of the timed requests
    std::uint64_t count = 0;                                // timed requests
  };
  using Table = std::map<std::pair<std::string, std::string>, Route>;  // (route, method)

  // seconds < 0: not timed (counted by status only).
  void record(const std::string& route, const std::string& method, int status, double seconds);
  Table snapshot() const;

 private:
  mutable std::mutex mutex_;
  Table routes_;
};

// Who may call a route when a token is configured.
enum class Access {
  open,      // anyone, always (the liveness probe, the dashboard page and its script: no data)
  reading,   // anyone with --auth writes (the default); the token with --auth all
  mutating,  // the token
};

class Router {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
  struct Route {
    std::string method;       // GET, POST
    std::string path;         // OpenAPI form, e.g. /v1/campaigns/{id}
    Access access = Access::reading;
    std::regex pattern;       // path with each {param} as ([^/]+)
    std::string pattern_text;
    Handler handler;
  };

  // token "": no authentication; auth_all: reading routes need the token too; bodies over
  // max_body bytes get 413.
  Router(std::string token, bool auth_all, std::size_t max_body)
      : token_(std::move(token)), auth_all_(auth_all), max_body_(max_body) {}

  void add(const std::string& method, const std::string& path, Access access, Handler handler);
  const std::vector<Route>& routes() const { return routes_; }
  // Registers every route and the pre-routing, error, exception and logging handlers. The router
  // must outlive the server.
  void install(httplib::Server& server);
  const RequestLog& requests() const { return requests_; }

 private:
  // The route of (method, path); the methods the path allows otherwise (HEAD is GET).
  const Route* match(const std::string& method, const std::string& path, std::vector<std::string>* allowed) const;
  // Whether the request may go on to its handler; when not, the answer (405, 401) is written.
  bool admit(const httplib::Request& req, httplib::Response& res) const;
  bool authorized(const httplib::Request& req) const;

  std::string token_;
  bool auth_all_;
  std::size_t max_body_;
  std::vector<Route> routes_;
  RequestLog requests_;
};

}  // namespace talus::api
