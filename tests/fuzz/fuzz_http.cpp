// Fuzz target: the HTTP request path of talusd, against the API in process
// (tests/daemon/api_in_process.h) over a store holding a campaign with results and a study. Each
// input is raw HTTP (request lines, headers, bodies: one request or several) written on a fresh
// connection, whose write side is then shut; the server's answer is read until it closes. A
// status 5xx in the answer is a failure, and so is a server that then does not answer
// GET /healthz with 200. An input the server does not answer (an incomplete request) is fine.
// Most mutations of a body break its Content-Length: an input whose first request declares one
// that is not its body's length is sent a second time with the length made right, so that
// mutated bodies reach the handlers too.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <spdlog/spdlog.h>

#include "api_in_process.h"
#include "raw_http.h"
#include "target.h"

using namespace talus;
using nlohmann::json;

namespace {

// Wait for the next byte either way [ms]: beyond the server's own 10 s I/O timeout.
constexpr int kQuietMs = 15000;
// Jobs of one campaign at most (talusd's 20 000 by default): submits stay quick.
constexpr std::size_t kMaxJobs = 500;

std::string example(const std::string& path) {
  std::ifstream f(std::filesystem::path(TALUS_SOURCE_DIR) / "schemas" / "examples" / path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The API over a store with campaign c1 (the tiny 2D example, its first jobs done with made-up
// results) and a study: the routes over results have something to render.
class Served {
 public:
  Served() : api_("fuzz-http", options()) {
    spdlog::set_level(spdlog::level::warn);  // not a line per submitted campaign
    auto client = api_.client();
    const auto c = client.Post("/v1/campaigns", example("campaigns/campaign-2d-tiny.json"), "application/json");
    const auto s = client.Post("/v1/studies", example("studies/study-2d-small.json"), "application/json");
    if (!c || c->status != 201 || !s || s->status != 201) fuzz::fail("the fuzzed server could not be set up");
    const json series = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}, {0.001, 2.0}}}};
    orch::Store& store = api_.store();
    for (int k = 0; k < 6; ++k) {
      const auto claim = store.claim("w0", "", {}, orch::now_seconds());
      if (!claim) break;
      const json metrics = {{"t_prime", 0.01},         {"window_forces", {k % 2 ? 1.0 : 9.0}}, {"weight", 10.0},
                            {"max_f_boul", 100.0 * k}, {"rebound_velocity", 2.0},              {"impact_duration", 0.01},
                            {"max_penetration", 0.1},  {"r_n", 0.1 * k}};
      store.complete(claim->job, claim->attempt, metrics, {{"wall", 1.0}, {"steps", 10}, {"grains", 5}}, series,
                     orch::now_seconds());
    }
  }
  int port() const { return api_.port(); }

 private:
  static api::ApiOptions options() {
    api::ApiOptions o;
    o.limits.max_jobs = kMaxJobs;
    return o;
  }
  test::InProcess api_;
};

int connect_to(int port) {
  const int fd = test::connect_loopback(port);
  if (fd < 0) fuzz::fail(std::string("cannot connect to the server: ") + std::strerror(errno));
  return fd;
}

// What the server writes on a fresh connection given `request`, until it closes (or resets)
// the connection; nullopt when it goes quiet for kQuietMs without closing. The request is
// written as the server reads it: the server may answer and close before it has all of it.
std::optional<std::string> exchange(int port, const std::string& request) {
  const int fd = connect_to(port);
  std::size_t sent = 0;
  bool writing = true;
  std::string answer;
  for (;;) {
    if (writing && sent == request.size()) {
      ::shutdown(fd, SHUT_WR);
      writing = false;
    }
    pollfd p{fd, short(POLLIN | (writing ? POLLOUT : 0)), 0};
    const int n = ::poll(&p, 1, kQuietMs);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      fuzz::fail(std::string("poll: ") + std::strerror(errno));
    }
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      char buffer[1 << 16];
      const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
      if (got > 0) {
        answer.append(buffer, std::size_t(got));
        continue;
      }
      if (got == 0 || (errno != EAGAIN && errno != EINTR)) {
        ::close(fd);
        return answer;  // closed, or reset
      }
    }
    if (writing && (p.revents & POLLOUT)) {
      const ssize_t put = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (put > 0) sent += std::size_t(put);
      else if (errno != EAGAIN && errno != EINTR) writing = false;  // the server closed: read what it said
    }
  }
  ::close(fd);
  return std::nullopt;
}

// The status of every answer in the bytes: each line that starts "HTTP/1.x NNN ".
std::vector<int> statuses(const std::string& answer) {
  std::vector<int> out;
  for (std::size_t at = 0; at < answer.size();) {
    auto digit = [&](std::size_t i) { return std::isdigit(static_cast<unsigned char>(answer[at + i])) != 0; };
    if (answer.compare(at, 7, "HTTP/1.") == 0 && at + 13 <= answer.size() && answer[at + 8] == ' ' && digit(9) &&
        digit(10) && digit(11) && answer[at + 12] == ' ')
      out.push_back(std::stoi(answer.substr(at + 9, 3)));
    const std::size_t nl = answer.find('\n', at);
    at = nl == std::string::npos ? answer.size() : nl + 1;
  }
  return out;
}

// The request with its first Content-Length set to the length of what follows its headers, when
// it declares another one.
std::optional<std::string> reframed(const std::string& request) {
  const std::size_t end = request.find("\r\n\r\n");
  if (end == std::string::npos) return std::nullopt;
  std::string lower = request.substr(0, end);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const std::size_t header = lower.find("\r\ncontent-length:");
  if (header == std::string::npos) return std::nullopt;
  const std::size_t value = std::min(lower.find_first_not_of(" \t", header + 17), end);
  const std::size_t value_end = std::min(lower.find("\r\n", value), end);
  const std::string length = std::to_string(request.size() - end - 4);
  if (request.compare(value, value_end - value, length) == 0) return std::nullopt;
  return request.substr(0, value) + length + request.substr(value_end);
}

std::string shown(const std::string& bytes) {
  constexpr std::size_t kShown = 600;
  return bytes.size() > kShown ? bytes.substr(0, kShown) + "... (" + std::to_string(bytes.size()) + " bytes)" : bytes;
}

// The request on a fresh connection: no 5xx, then /healthz still 200.
void check(int port, const std::string& request) {
  const auto answer = exchange(port, request);
  if (!answer) {
    fuzz::count("no answer, connection left open");
  } else {
    const std::vector<int> s = statuses(*answer);
    if (s.empty()) fuzz::count("no answer");
    for (int status : s) {
      if (status >= 500) fuzz::fail("status " + std::to_string(status) + " for\n" + shown(request) + "\nanswer:\n" + shown(*answer));
      fuzz::count("status " + std::to_string(status));
    }
  }
  const auto health = exchange(port, "GET /healthz HTTP/1.1\r\nHost: fuzz\r\nConnection: close\r\n\r\n");
  if (!health || statuses(*health) != std::vector<int>{200})
    fuzz::fail("GET /healthz after the request answered " + (health ? shown(*health) : std::string("nothing")) +
               "\nrequest:\n" + shown(request));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Served served;
  const std::string request = fuzz::as_text(data, size);
  check(served.port(), request);
  if (const auto again = reframed(request)) check(served.port(), *again);
  return 0;
}
