// talusd at its door: bad requests get a 4xx naming the problem and change nothing; bodies are
// cut at the limit however they are framed; 200 concurrent GETs and 20 concurrent POSTs while
// jobs run all get answers.
#include "daemon_harness.h"
#include "raw_http.h"

using namespace talus::test;

namespace {

// A raw HTTP exchange on the loopback: `head` sent, then `body_bytes` bytes of `fill` in chunks
// (stopping early once the server closed), then whatever comes back until the server closes or
// `wait` seconds pass, or one whole response came. The status line, or "" when nothing came.
struct RawReply {
  std::string status_line, text;
  std::size_t sent = 0;  // body bytes the server took before it answered or closed
};

RawReply raw_exchange(int port, const std::string& head, std::size_t body_bytes, bool chunked, double wait) {
  RawReply out;
  const int fd = connect_loopback(port);
  if (fd < 0) return out;
  send_text(fd, head);
  const std::string piece(64 * 1024, 'x');
  while (out.sent < body_bytes) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0) break;  // the server answered (or closed) before the end
    const std::size_t n = std::min(piece.size(), body_bytes - out.sent);
    std::string frame;
    if (chunked) {
      char hex[32];
      std::snprintf(hex, sizeof hex, "%zx\r\n", n);
      frame = hex;
    }
    frame += piece.substr(0, n);
    if (chunked) frame += "\r\n";
    if (!send_text(fd, frame)) break;
    out.sent += n;
  }
  out.text = read_answer(fd, wait);
  ::close(fd);
  out.status_line = status_line(out.text);
  return out;
}

}  // namespace

TEST(Daemon, BadRequestsAreRefusedAndChangeNothing) {
  const fs::path data = fresh("bad");
  fs::create_directories(data);
  // Options from a config file (CLI11), the token among them.
  { std::ofstream(data / "talusd.toml") << "token = \"s3cret\"\nmax-body = 20000\nmax-jobs = 500\n"; }
  Daemon d(data, {"--config", (data / "talusd.toml").string()});
  const httplib::Headers auth = {{"Authorization", "Bearer s3cret"}};
  const std::string good = tiny_campaign("bad").dump();
  // One valid campaign, so that ids exist.
  ASSERT_EQ(d.post("/v1/campaigns", good, "application/json", auth).status, 201);
  const std::string before = d.get("/v1/campaigns").body;
  auto prom_campaigns = [&] {
    const std::string m = d.get("/metrics").body;
    const auto p = m.find("\ntalus_campaigns ");
    return m.substr(p, m.find('\n', p + 1) - p);
  };
  const std::string campaigns_before = prom_campaigns();

  auto with = [&](const std::function<void(json&)>& edit) {
    json s = tiny_campaign("bad");
    edit(s);
    return s.dump();
  };
  struct Bad {
    const char* what;
    std::string method, path, body, type;
    bool token;
    int status;
    std::string fragment;  // in error.message
  };
  const std::vector<Bad> bad = {
      {"not JSON", "POST", "/v1/campaigns", "{\"grid\": [1, 2", "application/json", true, 400, "not JSON"},
      {"empty body", "POST", "/v1/campaigns", "", "application/json", true, 400, "empty"},
      {"JSON, not an object", "POST", "/v1/campaigns", "[1, 2, 3]", "application/json", true, 422, "must be an object"},
      {"wrong type", "POST", "/v1/campaigns", with([](json& s) { s["dimension"] = "two"; }), "application/json", true, 422, "/dimension"},
      {"negative radius", "POST", "/v1/campaigns", with([](json& s) { s["grid"]["boulder_radius_rm"] = {-1}; }), "application/json", true, 422, "/grid/boulder_radius_rm/0"},
      {"negative grain radius", "POST", "/v1/campaigns", with([](json& s) { s["medium"]["mean_radius"] = -0.2; }), "application/json", true, 422, "/medium/mean_radius"},
      {"empty grid", "POST", "/v1/campaigns", with([](json& s) { s["grid"]["thickness_rm"] = json::array(); }), "application/json", true, 422, "/grid/thickness_rm"},
      {"missing grid", "POST", "/v1/campaigns", with([](json& s) { s.erase("grid"); }), "application/json", true, 422, "/grid"},
      {"huge grid", "POST", "/v1/campaigns", with([](json& s) {
         json r = json::array(), h = json::array();
         for (int i = 1; i <= 40; ++i) { r.push_back(i * 0.01 + 1); h.push_back(8 + i * 0.01); }
         s["grid"] = {{"boulder_radius_rm", r}, {"thickness_rm", h}};
       }), "application/json", true, 422, "limit of 500"},
      {"number beyond the doubles", "POST", "/v1/campaigns", "{\"boulder\": {\"speed\": 1e400}}", "application/json", true, 400, "number overflow"},
      {"duplicate key", "POST", "/v1/campaigns", "{\"name\": \"a\", \"run\": {\"duration\": 0.1, \"duration\": 9}}", "application/json", true, 400, "duplicate key \"duration\" in /run"},
      {"speed beyond the physical range", "POST", "/v1/campaigns", with([](json& s) { s["boulder"]["speed"] = 1e308; }), "application/json", true, 422, "/boulder/speed"},
      {"subnormal speed", "POST", "/v1/campaigns", with([](json& s) { s["boulder"]["speed"] = 1e-320; }), "application/json", true, 422, "/boulder/speed"},
      {"rolling stiffness beyond the range", "POST", "/v1/campaigns", with([](json& s) { s["contact"]["rolling_stiffness"] = 1.8e19; }), "application/json", true, 422, "/contact/rolling_stiffness"},
      {"subnormal modulus", "POST", "/v1/campaigns", with([](json& s) { s["contact"]["normal_modulus"] = 1e-320; }), "application/json", true, 422, "/contact/normal_modulus"},
      {"unknown field", "POST", "/v1/campaigns", with([](json& s) { s["colour"] = "red"; }), "application/json", true, 422, "/colour"},
      {"unknown nested field", "POST", "/v1/campaigns", with([](json& s) { s["run"]["speed"] = 3; }), "application/json", true, 422, "/run/speed"},
      {"boulder outside the box", "POST", "/v1/campaigns", with([](json& s) { s["locations"]["area"] = 3.9; }), "application/json", true, 422, "/locations/area"},
      {"p_cri out of range", "POST", "/v1/campaigns", with([](json& s) { s["criteria"]["p_cri"] = 7; }), "application/json", true, 422, "/criteria/p_cri"},
      {"missing token", "POST", "/v1/campaigns", good, "application/json", false, 401, "bearer token"},
      {"missing token on cancel", "POST", "/v1/campaigns/c1/cancel", "", "application/json", false, 401, "bearer token"},
      {"wrong content type", "POST", "/v1/campaigns", good, "text/plain", true, 415, "application/json"},
      {"form content type", "POST", "/v1/campaigns", "grid=1", "application/x-www-form-urlencoded", true, 415, "application/json"},
      {"oversized body", "POST", "/v1/campaigns", std::string(30000, ' ') + good, "application/json", true, 413, "larger"},
      {"path injection in a campaign id", "GET", "/v1/campaigns/c1%27%20OR%201=1", "", "", false, 400, "malformed"},
      {"path traversal", "GET", "/v1/campaigns/..%2F..%2Fetc%2Fpasswd", "", "", false, 404, "no route"},
      {"bad job id", "GET", "/v1/jobs/c1;DROP%20TABLE%20jobs", "", "", false, 400, "malformed"},
      {"unknown campaign", "GET", "/v1/campaigns/c999", "", "", false, 404, "c999"},
      {"unknown job", "GET", "/v1/jobs/c1-99-0", "", "", false, 404, "c1-99-0"},
      {"unknown case", "GET", "/v1/campaigns/c1/cases/9/locations", "", "", false, 404, "no case 9"},
      {"bad case", "GET", "/v1/campaigns/c1/cases/-1/stats", "", "", false, 400, "case"},
      {"unknown route", "GET", "/v1/campaign", "", "", false, 404, "no route"},
      {"wrong method", "DELETE", "/v1/campaigns/c1", "", "", true, 405, "DELETE"},
      {"wrong method on a list", "PUT", "/v1/campaigns", good, "application/json", true, 405, "allowed: GET, POST"},
      {"bad alpha_cri", "GET", "/v1/campaigns/c1/diagram?alpha_cri=abc", "", "", false, 400, "alpha_cri"},
      {"alpha_cri out of range", "GET", "/v1/campaigns/c1/diagram?alpha_cri=-0.5", "", "", false, 400, "alpha_cri"},
      {"bad format", "GET", "/v1/campaigns/c1/diagram?format=pdf", "", "", false, 400, "format"},
      {"unknown parameter", "GET", "/v1/campaigns/c1/diagram?alpha=0.1", "", "", false, 400, "'alpha'"},
      {"unknown metric", "GET", "/v1/campaigns/c1/cases/0/stats?metric=colour", "", "", false, 400, "colour"},
      {"bad confidence", "GET", "/v1/campaigns/c1/cases/0/stats?confidence=1.5", "", "", false, 400, "confidence"},
      {"bad reference", "GET", "/v1/campaigns/c1/cases/0/stats?reference=x/y", "", "", false, 400, "reference"},
      {"series format", "GET", "/v1/jobs/c1-0-0/series?format=xml", "", "", false, 400, "format"},
  };
  EXPECT_GE(bad.size(), 20u);
  for (const Bad& b : bad) {
    const Reply r = d.request(b.method, b.path, b.body, b.type, b.token ? auth : httplib::Headers{});
    SCOPED_TRACE(b.what);
    EXPECT_EQ(r.status, b.status) << r.body;
    const json e = r.doc();
    ASSERT_TRUE(e.is_object() && e.contains("error")) << r.body;
    EXPECT_TRUE(e["error"]["code"].is_string());
    EXPECT_TRUE(e["error"]["details"].is_object());
    EXPECT_NE(e["error"]["message"].get<std::string>().find(b.fragment), std::string::npos) << r.body;
    EXPECT_EQ(r.content_type, "application/json");
  }
  // Every violation with its pointer.
  const Reply many = d.post("/v1/campaigns", with([](json& s) {
    s["colour"] = 1;
    s["medium"]["mean_radius"] = -1;
    s["grid"]["boulder_radius_rm"] = {0};
  }), "application/json", auth);
  std::set<std::string> ptrs;
  const json many_doc = many.doc();
  for (const json& v : many_doc["error"]["details"]["violations"]) ptrs.insert(v["pointer"]);
  EXPECT_EQ(ptrs, (std::set<std::string>{"/colour", "/medium/mean_radius", "/grid/boulder_radius_rm/0"}));

  // Still serving, nothing changed.
  EXPECT_EQ(d.get("/healthz").status, 200);
  d.wait_completed("c1");
  const json after = json::parse(d.get("/v1/campaigns").body);
  const json was = json::parse(before);
  ASSERT_EQ(after["campaigns"].size(), was["campaigns"].size());
  EXPECT_EQ(after["campaigns"][0]["id"], was["campaigns"][0]["id"]);
  EXPECT_EQ(prom_campaigns(), campaigns_before);
  EXPECT_EQ(d.campaign("c1")["state"], "completed");
}

// The probe's framings: a chunked body of 200 MiB (read whole before, answered 400 at the end), a
// negative Content-Length (no answer until the 30 s read timeout), a declared 10 GiB. Each is
// answered at once: 413 once the body passes --max-body, 400 for a length that is no number.
TEST(Daemon, BodiesAreCutAtTheLimitHoweverFramed) {
  Daemon d(fresh("framing"), {"--max-body", "100000"});
  const std::string post = "POST /v1/campaigns HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n";
  const RawReply chunked =
      raw_exchange(d.port(), post + "Transfer-Encoding: chunked\r\n\r\n", std::size_t(200) << 20, true, 10);
  EXPECT_EQ(chunked.status_line, "HTTP/1.1 413 Payload Too Large") << chunked.text;
  EXPECT_LT(chunked.sent, std::size_t(64) << 20) << "the server read far past the limit";
  EXPECT_NE(chunked.text.find("payload_too_large"), std::string::npos) << chunked.text;

  const RawReply negative = raw_exchange(d.port(), post + "Content-Length: -1\r\n\r\n", 0, false, 10);
  EXPECT_EQ(negative.status_line, "HTTP/1.1 400 Bad Request") << negative.text;
  EXPECT_NE(negative.text.find("Content-Length must be a whole number"), std::string::npos) << negative.text;

  const RawReply huge = raw_exchange(d.port(), post + "Content-Length: 10737418240\r\n\r\n", 0, false, 10);
  EXPECT_EQ(huge.status_line, "HTTP/1.1 413 Payload Too Large") << huge.text;

  // A chunked body within the limit is read whole and served like any other.
  const std::string spec = tiny_campaign("chunked").dump();
  char hex[32];
  std::snprintf(hex, sizeof hex, "%zx", spec.size());
  const RawReply fine = raw_exchange(
      d.port(), post + "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n" + hex + "\r\n" + spec + "\r\n0\r\n\r\n",
      0, false, 20);
  EXPECT_EQ(fine.status_line, "HTTP/1.1 201 Created") << fine.text;
  EXPECT_EQ(d.get("/healthz").status, 200);
}

// --auth all: the token guards the reads too, but not the liveness probe nor the dashboard page
// (no data: its requests carry the token); without a token to guard with, talusd refuses to start.
TEST(Daemon, AuthAllGuardsTheReadsToo) {
  const fs::path data = fresh("auth-all");
  fs::create_directories(data);
  { std::ofstream(data / "token") << "t0ps3cret\n"; }
  Daemon d(data, {"--auth", "all", "--token-file", (data / "token").string()});
  const httplib::Headers auth = {{"Authorization", "Bearer t0ps3cret"}};
  for (const char* path : {"/v1/campaigns", "/metrics", "/v1/workers", "/openapi.yaml", "/v1/samples"}) {
    SCOPED_TRACE(path);
    EXPECT_EQ(d.request("GET", path, "", "", {}).status, 401);
    EXPECT_EQ(d.request("GET", path, "", "", auth).status, 200);
  }
  for (const char* path : {"/healthz", "/"}) EXPECT_EQ(d.get(path).status, 200) << path;
  EXPECT_EQ(d.post("/v1/campaigns", tiny_campaign("auth").dump()).status, 401);
  EXPECT_EQ(d.post("/v1/campaigns", tiny_campaign("auth").dump(), "application/json", auth).status, 201);

  const fs::path lonely = fresh("auth-all-no-token");
  fs::create_directories(lonely);
  const std::string cmd = std::string(TALUSD) + " --auth all --listen 127.0.0.1:0 --data-dir " + lonely.string() +
                          " --engine " + TALUS_ENGINE + " > " + (lonely / "out.log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  EXPECT_NE(read_text(lonely / "out.log").find("--auth all needs a token"), std::string::npos)
      << read_text(lonely / "out.log");
}

// A data directory talusd cannot use is reported with the system's reason, not as one "in use
// by another talusd" (the probe's read-only directory got that message). Here the lock file
// cannot be opened (it is a directory); a read-only filesystem fails at the same open.
TEST(Daemon, AnUnusableDataDirectoryNamesItsRealCause) {
  const fs::path data = fresh("unusable");
  fs::create_directories(data / "talusd.lock");
  const std::string cmd = std::string(TALUSD) + " --listen 127.0.0.1:0 --data-dir " + data.string() + " --engine " +
                          TALUS_ENGINE + " > " + (data / "out.log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  const std::string out = read_text(data / "out.log");
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  EXPECT_NE(out.find("Is a directory"), std::string::npos) << out;
  EXPECT_EQ(out.find("in use by another talusd"), std::string::npos) << out;
}

// The probe's slow clients: 20 connections that send a request line and then a byte at a time,
// and 20 that send nothing, held open while another client asks. Before, each held one of the 16
// HTTP threads and /healthz waited for the read timeout; now each holds a thread of its own.
TEST(Daemon, SlowAndIdleClientsDoNotBlockTheOthers) {
  Daemon d(fresh("slow"));
  std::vector<int> slow, idle;
  for (int i = 0; i < 20; ++i) {
    slow.push_back(connect_loopback(d.port()));
    idle.push_back(connect_loopback(d.port()));
    ASSERT_GE(slow.back(), 0);
    ASSERT_GE(idle.back(), 0);
    const std::string line = "GET /healthz HTTP/1.1\r\n";
    ::send(slow.back(), line.data(), line.size(), MSG_NOSIGNAL);
  }
  std::atomic<bool> done{false};
  std::thread trickle([&] {  // a header byte per connection every half second: never a whole request
    while (!done) {
      for (int fd : slow) ::send(fd, "X", 1, MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  });
  // Stopped and joined however the test ends (a failed ASSERT returns early).
  struct Joiner {
    std::atomic<bool>& done;
    std::thread& t;
    ~Joiner() {
      done = true;
      if (t.joinable()) t.join();
    }
  } joiner{done, trickle};
  httplib::Client c("127.0.0.1", d.port());
  c.set_connection_timeout(5);
  c.set_read_timeout(5);  // well under the server's read timeout (10 s) that freed the old pool
  for (int i = 0; i < 5; ++i) {
    const auto r = c.Get("/healthz");
    ASSERT_TRUE(r) << "no answer while 40 slow and idle connections are open: " << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 200);
    const auto m = c.Get("/v1/campaigns");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->status, 200);
  }
  done = true;
  trickle.join();
  for (int fd : slow) ::close(fd);
  for (int fd : idle) ::close(fd);
}

TEST(Daemon, ConcurrentRequestsWhileJobsRun) {
  // 220 connections at once from one client: over the default per-client cap (64), which would
  // answer some 503 too_many_connections (test_http_server.cpp tests that).
  Daemon d(fresh("load"), {"--http-per-client", "256"});
  const std::string busy = submit(d, slow_campaign("load", 3, 10.0));
  ASSERT_TRUE(wait_until([&] { return d.campaign(busy)["progress"]["running"].get<int>() > 0; }, kCompleteDeadline));

  // 20 POSTs: 10 distinct specs, each sent twice at the same time.
  std::vector<std::string> specs;
  for (int i = 0; i < 10; ++i) {
    json s = tiny_campaign("load-" + std::to_string(i));
    s["grid"] = {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}};
    s["locations"]["per_side"] = 1;
    specs.push_back(s.dump());
  }
  const std::vector<std::string> gets = {"/v1/campaigns", "/v1/campaigns/" + busy, "/v1/campaigns/" + busy + "/diagram",
                                         "/v1/campaigns/" + busy + "/cases", "/metrics", "/healthz",
                                         "/v1/campaigns/" + busy + "/diagram?format=svg", "/v1/workers"};
  std::atomic<int> go{0};
  std::vector<Reply> get_replies(200), post_replies(20);
  std::vector<std::thread> threads;
  for (int i = 0; i < 200; ++i)
    threads.emplace_back([&, i] {
      while (!go) std::this_thread::yield();
      get_replies[std::size_t(i)] = d.get(gets[std::size_t(i) % gets.size()]);
    });
  for (int i = 0; i < 20; ++i)
    threads.emplace_back([&, i] {
      while (!go) std::this_thread::yield();
      post_replies[std::size_t(i)] = d.post("/v1/campaigns", specs[std::size_t(i) % 10]);
    });
  const auto t0 = Clock::now();
  go = 1;
  for (auto& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  int busy_errors = 0;
  for (std::size_t i = 0; i < get_replies.size(); ++i) {
    EXPECT_EQ(get_replies[i].status, 200) << gets[i % gets.size()] << ": " << get_replies[i].body.substr(0, 300);
    busy_errors += get_replies[i].body.find("SQLITE_BUSY") != std::string::npos ||
                   get_replies[i].body.find("database is locked") != std::string::npos;
  }
  std::map<int, std::set<std::string>> ids;  // spec -> ids answered
  std::map<int, int> created;
  for (std::size_t i = 0; i < post_replies.size(); ++i) {
    const Reply& r = post_replies[i];
    EXPECT_TRUE(r.status == 201 || r.status == 200) << r.status << " " << r.body.substr(0, 300);
    busy_errors += r.body.find("database is locked") != std::string::npos;
    const json b = r.doc();
    if (!b.is_object()) continue;
    ids[int(i % 10)].insert(b.value("id", ""));
    created[int(i % 10)] += b.value("created", false);
  }
  EXPECT_EQ(busy_errors, 0);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(ids[k].size(), 1u) << "spec " << k;  // both POSTs of a spec name one campaign
    EXPECT_EQ(created[k], 1) << "spec " << k;      // created once
  }
  const json all = d.get("/v1/campaigns").doc()["campaigns"];
  EXPECT_EQ(all.size(), 11u);
  std::set<std::string> hashes;
  for (const json& c : all) hashes.insert(c["hash"]);
  EXPECT_EQ(hashes.size(), 11u);  // no duplicate campaigns
  EXPECT_NE(d.log().find("listening"), std::string::npos);
  std::cout << "220 concurrent requests answered in " << seconds << " s\n";
  const std::string prom = d.get("/metrics").body;
  EXPECT_EQ(prom.find("status=\"503\""), std::string::npos);
  EXPECT_EQ(prom.find("status=\"500\""), std::string::npos);
  for (const json& c : all) d.post("/v1/campaigns/" + c["id"].get<std::string>() + "/cancel", "");
}

