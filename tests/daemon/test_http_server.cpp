// talusd's HTTP server (api/http_server.h) at its limits, in process with short limits: a request
// whose headers or body trickle in past their deadline gets 408 and its connection closes; a
// stalled one too; an idle kept-alive connection is closed; a connection over the per-client or
// the total cap is answered 503 too_many_connections at once while other clients are served;
// /metrics counts each. And what the limits must not break: pipelined requests on one
// connection, bodies larger than a read.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "api_in_process.h"
#include "raw_http.h"

using namespace talus::test;
using talus::api::HttpLimits;

namespace {

// Sends `text` a byte at a time, one every `every` seconds, until the server closes or it is all sent.
void trickle(int fd, const std::string& text, double every) {
  for (char c : text) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, int(every * 1000)) > 0) return;  // the server answered or closed
    if (::send(fd, &c, 1, MSG_NOSIGNAL) != 1) return;
  }
}

// The JSON body of a raw answer.
json body_of(const std::string& answer) {
  const std::size_t at = answer.find("\r\n\r\n");
  return at == std::string::npos ? json() : json::parse(answer.substr(at + 4), nullptr, false);
}

// A metric's value in a /metrics text, or -1.
long metric(const std::string& text, const std::string& name) {
  const std::size_t at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1 : std::stol(text.substr(at + name.size() + 2));
}

// Polls until `cond` holds or 10 s pass.
template <typename F>
bool eventually(F cond) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

// The answer to GET /healthz on a new connection (from `from` when given).
std::string healthz(int port, const char* from = nullptr) {
  const int fd = connect_loopback(port, from);
  if (fd < 0) return "";
  send_text(fd, "GET /healthz HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
  const std::string a = read_answer(fd, 10);
  ::close(fd);
  return a;
}

}  // namespace

TEST(HttpServer, HeadersTrickledPastTheirDeadlineGet408) {
  HttpLimits h;
  h.header_seconds = 1;  // a byte every 0.1 s is well within the read timeout (10 s): only the deadline cuts
  InProcess api("http-slow-headers", {}, h);
  const int fd = connect_loopback(api.port());
  ASSERT_GE(fd, 0);
  std::string headers = "GET /healthz HTTP/1.1\r\nHost: t\r\n";
  for (int i = 0; i < 100; ++i) headers += "X-Slow-" + std::to_string(i) + ": 1\r\n";  // 10+ s of headers
  trickle(fd, headers, 0.1);
  bool closed = false;
  const std::string a = read_answer(fd, 10, &closed);
  EXPECT_EQ(status_line(a), "HTTP/1.1 408 request timeout");
  const json b = body_of(a);
  EXPECT_EQ(b["error"]["code"], "request_timeout") << a;
  EXPECT_EQ(b["error"]["message"], "the request line and headers did not arrive within 1 s") << a;
  EXPECT_TRUE(closed || closed_within(fd, 5)) << "the connection stays open after the 408";
  ::close(fd);
  EXPECT_EQ(api.counters().timed_out.load(), 1);
  EXPECT_EQ(status_line(healthz(api.port())), "HTTP/1.1 200 OK");
}

TEST(HttpServer, BodyTrickledPastItsDeadlineGets408) {
  HttpLimits h;
  h.body_seconds = 1;
  InProcess api("http-slow-body", {}, h);
  const int fd = connect_loopback(api.port());
  ASSERT_GE(fd, 0);
  const std::string body(200, ' ');  // 20 s at a byte every 0.1 s
  send_text(fd, "POST /v1/campaigns HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\n\r\n");
  trickle(fd, body, 0.1);
  const std::string a = read_answer(fd, 10);
  EXPECT_EQ(status_line(a), "HTTP/1.1 408 request timeout");
  EXPECT_EQ(body_of(a)["error"]["message"], "the body did not arrive within 1 s of the headers") << a;
  ::close(fd);
  EXPECT_EQ(api.store().campaigns().size(), 0u);
}

TEST(HttpServer, StalledRequestGets408AfterTheReadTimeout) {
  HttpLimits h;
  h.io_seconds = 0.5;
  InProcess api("http-stalled", {}, h);
  const int fd = connect_loopback(api.port());
  ASSERT_GE(fd, 0);
  send_text(fd, "GET /heal");  // and nothing more
  const std::string a = read_answer(fd, 10);
  EXPECT_EQ(status_line(a), "HTTP/1.1 408 request timeout");
  EXPECT_EQ(body_of(a)["error"]["message"], "no byte of the request for 0.5 s") << a;
  ::close(fd);
}

TEST(HttpServer, IdleConnectionsAreClosed) {
  HttpLimits h;
  h.idle_seconds = 0.5;
  InProcess api("http-idle", {}, h);
  // Kept alive after an answer, then idle.
  const int used = connect_loopback(api.port());
  ASSERT_GE(used, 0);
  send_text(used, "GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n");
  EXPECT_EQ(status_line(read_answer(used, 10)), "HTTP/1.1 200 OK");
  // Never a request.
  const int silent = connect_loopback(api.port());
  ASSERT_GE(silent, 0);
  EXPECT_TRUE(closed_within(used, 10)) << "an idle kept-alive connection stays open";
  EXPECT_TRUE(closed_within(silent, 10)) << "a connection that never sends stays open";
  ::close(used);
  ::close(silent);
  EXPECT_TRUE(eventually([&] { return api.counters().open.load() == 0; }));
  EXPECT_EQ(api.counters().timed_out.load(), 0);  // idle is no request: closed, not answered 408
}

TEST(HttpServer, PipelinedRequestsOnOneConnectionAreAllAnswered) {
  InProcess api("http-pipelined");
  const int fd = connect_loopback(api.port());
  ASSERT_GE(fd, 0);
  send_text(fd,
            "GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n"
            "GET /v1/campaigns HTTP/1.1\r\nHost: t\r\n\r\n"
            "GET /nowhere HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
  std::string all;
  bool closed = false;
  while (!closed) {
    const std::string part = read_answer(fd, 10, &closed);
    if (part.empty() && !closed) break;
    all += part;
  }
  ::close(fd);
  std::vector<std::string> statuses;
  for (std::size_t at = all.find("HTTP/1.1 "); at != std::string::npos; at = all.find("HTTP/1.1 ", at + 1))
    statuses.push_back(all.substr(at + 9, 3));
  EXPECT_EQ(statuses, (std::vector<std::string>{"200", "200", "404"})) << all.substr(0, 600);
}

TEST(HttpServer, ABodyLargerThanAReadArrivesWhole) {
  InProcess api("http-large-body");
  // A campaign spec padded with 50 000 spaces (insignificant JSON whitespace) past the stream's
  // 4 KiB reads: accepted means every byte came through, in order.
  const std::string spec = "{" + std::string(50000, ' ') +
                           R"("name": "padded", "dimension": 2, "grid": {"boulder_radius_rm": [1], "thickness_rm": [8]},
                               "locations": {"per_side": 1}})";
  auto c = api.client();
  const auto r = c.Post("/v1/campaigns", spec, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << r->body.substr(0, 400);
}

TEST(HttpServer, AClientOverItsCapIsRefusedAtOnceAndOthersAreServed) {
  HttpLimits h;
  h.per_client = 3;
  h.idle_seconds = 60;  // the held connections stay open through the test
  InProcess api("http-per-client", {}, h);
  std::vector<int> held;
  for (int i = 0; i < 3; ++i) held.push_back(connect_loopback(api.port()));
  for (int fd : held) ASSERT_GE(fd, 0);
  ASSERT_TRUE(eventually([&] { return api.counters().open.load() == 3; }));
  // The fourth from 127.0.0.1 is answered without sending a byte.
  const int fourth = connect_loopback(api.port());
  ASSERT_GE(fourth, 0);
  bool closed = false;
  const std::string a = read_answer(fourth, 10, &closed);
  ::close(fourth);
  EXPECT_EQ(status_line(a), "HTTP/1.1 503 service unavailable");
  EXPECT_NE(a.find("Retry-After: 1\r\n"), std::string::npos) << a;
  const json b = body_of(a);
  EXPECT_EQ(b["error"]["code"], "too_many_connections") << a;
  EXPECT_EQ(b["error"]["message"], "3 connections are open from 127.0.0.1, the most one client may have; retry when one ends");
  // Another client is served meanwhile.
  const std::string other = healthz(api.port(), "127.0.0.2");
  EXPECT_EQ(status_line(other), "HTTP/1.1 200 OK") << other;
  // One held connection closes: 127.0.0.1 is served again.
  ::close(held.back());
  held.pop_back();
  EXPECT_TRUE(eventually([&] { return status_line(healthz(api.port())) == "HTTP/1.1 200 OK"; }));
  // Once the served connections closed, the two held ones are what is open.
  EXPECT_TRUE(eventually([&] { return api.counters().open.load() == 2; }));
  const std::string m = api.api().metrics_text();
  EXPECT_GE(metric(m, "talus_http_connections_refused_total{limit=\"client\"}"), 1) << m;
  EXPECT_EQ(metric(m, "talus_http_connections_refused_total{limit=\"total\"}"), 0) << m;
  EXPECT_EQ(metric(m, "talus_http_connections_open"), 2) << m;
  for (int fd : held) ::close(fd);
}

TEST(HttpServer, ConnectionsOverTheTotalCapAreRefused) {
  HttpLimits h;
  h.connections = 4;
  h.idle_seconds = 60;
  InProcess api("http-total", {}, h);
  std::vector<int> held;
  const char* from[] = {"127.0.0.1", "127.0.0.2", "127.0.0.3", "127.0.0.4"};
  for (const char* f : from) held.push_back(connect_loopback(api.port(), f));
  for (int fd : held) ASSERT_GE(fd, 0);
  ASSERT_TRUE(eventually([&] { return api.counters().open.load() == 4; }));
  const std::string a = healthz(api.port(), "127.0.0.5");
  EXPECT_EQ(status_line(a), "HTTP/1.1 503 service unavailable") << a;
  EXPECT_EQ(body_of(a)["error"]["message"], "4 connections are open, the most talusd serves at once; retry when one ends");
  EXPECT_EQ(api.counters().refused_total.load(), 1);
  for (int fd : held) ::close(fd);
  EXPECT_TRUE(eventually([&] { return status_line(healthz(api.port(), "127.0.0.5")) == "HTTP/1.1 200 OK"; }));
}
