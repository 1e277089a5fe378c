// talusd end to end: the built daemon (with the built talus-engine workers) on an ephemeral port
// with a temporary data directory. Tiny 2D campaigns; every test starts its own daemon.
//   - integration: submit, poll to completion, diagram (JSON, CSV, SVG), cases, locations,
//     stats, series, all checked against the jobs' own metrics;
//   - recovery: SIGKILL of talusd mid-campaign, restart, exactly one result per job; SIGKILL of a
//     worker mid-job and a hung (SIGSTOPped) worker: the job is retried and completes; an
//     unstable run fails at once with its reason;
//   - cancellation;
//   - bad requests: 4xx with a message naming the problem, store unchanged;
//   - load: 200 concurrent GETs and 20 concurrent POSTs while jobs run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include <httplib.h>

using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

fs::path test_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("talusd-" + name + "-" + std::to_string(::getpid()));
  return d;
}

// Samples are shared by every daemon of these tests, across runs (the engine's cache is
// versioned, checksummed and written atomically, so sharing it is safe; the samples are tiny).
fs::path shared_cache() {
  static const fs::path p = [] {
    fs::path d = fs::path(::testing::TempDir()) / "talusd-tests-sample-cache";
    fs::create_directories(d);
    return d;
  }();
  return p;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Reply {
  int status = 0;  // 0: no answer
  std::string body;
  std::string content_type;
  json doc() const {
    try {
      return json::parse(body);
    } catch (...) {
      return json();
    }
  }
};

class Daemon {
 public:
  // A daemon on `data` (created when missing); extra flags appended.
  Daemon(fs::path data, std::vector<std::string> extra = {}) : data_(std::move(data)), extra_(std::move(extra)) {
    fs::create_directories(data_);
    start();
  }
  ~Daemon() {
    stop(SIGTERM);
    // Kept for a look when the test failed.
    std::error_code ec;
    if (!keep_ && !::testing::Test::HasFailure()) fs::remove_all(data_, ec);
  }
  // The data directory outlives this object (another daemon takes it over).
  void keep_data() { keep_ = true; }

  void start() {
    fs::remove(data_ / "port");
    std::error_code ec;
    log_offset_ = fs::exists(data_ / "talusd.log") ? fs::file_size(data_ / "talusd.log", ec) : 0;
    std::vector<std::string> args = {TALUSD,
                                     "--listen", "127.0.0.1:0",
                                     "--port-file", (data_ / "port").string(),
                                     "--data-dir", data_.string(),
                                     "--cache-dir", shared_cache().string(),
                                     "--engine", TALUS_ENGINE,
                                     "--workers", "2",
                                     "--worker-threads", "1",
                                     "--retry-backoff", "0.2",
                                     "--log-level", "debug"};
    args.insert(args.end(), extra_.begin(), extra_.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = (data_ / "talusd.log").string();
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    const auto t0 = Clock::now();
    while (!fs::exists(data_ / "port")) {
      int status;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = 0;
        throw std::runtime_error("talusd exited at start:\n" + read_text(log));
      }
      if (Clock::now() - t0 > 20s) throw std::runtime_error("talusd did not start:\n" + read_text(log));
      std::this_thread::sleep_for(20ms);
    }
    port_ = std::stoi(read_text(data_ / "port"));
  }

  // Sends a signal and reaps the daemon.
  int stop(int sig) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = 0;
    return status;
  }

  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  // The log of this start of the daemon.
  std::string log() const {
    const std::string all = read_text(data_ / "talusd.log");
    return all.size() >= log_offset_ ? all.substr(log_offset_) : all;
  }
  const fs::path& data() const { return data_; }

  Reply get(const std::string& path) const { return request("GET", path, "", "", {}); }
  Reply post(const std::string& path, const std::string& body, const std::string& type = "application/json",
             const httplib::Headers& headers = {}) const {
    return request("POST", path, body, type, headers);
  }
  Reply request(const std::string& method, const std::string& path, const std::string& body,
                const std::string& type, const httplib::Headers& headers) const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(30);
    c.set_read_timeout(60);
    auto send = [&]() -> httplib::Result {
      if (method == "POST") return c.Post(path.c_str(), headers, body, type.c_str());
      if (method == "DELETE") return c.Delete(path.c_str(), headers);
      if (method == "PUT") return c.Put(path.c_str(), headers, body, type.c_str());
      return c.Get(path.c_str(), headers);
    };
    const httplib::Result r = send();
    Reply out;
    if (r) {
      out.status = r->status;
      out.body = r->body;
      out.content_type = r->get_header_value("Content-Type");
    } else {
      out.body = "no answer: " + httplib::to_string(r.error());
    }
    return out;
  }

  json campaign(const std::string& id) const { return get("/v1/campaigns/" + id).doc(); }

  // Polls until the campaign has no queued or running job.
  json wait_completed(const std::string& id, double seconds = 90) const {
    const auto t0 = Clock::now();
    json c;
    for (;;) {
      c = campaign(id);
      if (c.is_object() && c["state"] != "queued" && c["state"] != "running") return c;
      if (Clock::now() - t0 > std::chrono::duration<double>(seconds)) {
        ADD_FAILURE() << "campaign " << id << " did not complete: " << c.dump() << "\n" << log_tail();
        return c;
      }
      std::this_thread::sleep_for(100ms);
    }
  }

  std::string log_tail() const {
    const std::string l = log();
    return l.size() > 6000 ? l.substr(l.size() - 6000) : l;
  }

 private:
  fs::path data_;
  std::vector<std::string> extra_;
  pid_t pid_ = 0;
  int port_ = 0;
  std::size_t log_offset_ = 0;
  bool keep_ = false;
};

bool wait_until(const std::function<bool()>& pred, double seconds) {
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    if (pred()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return pred();
}

fs::path fresh(const std::string& name) {
  const fs::path d = test_dir(name);
  fs::remove_all(d);
  return d;
}

// 2 x 2 cases x 4 locations, 0.1 s impacts on a 4 m x 2 m (10 R_m) bed: seconds in all.
json tiny_campaign(const std::string& name = "tiny") {
  return {{"name", name},
          {"dimension", 2},
          {"medium", {{"length", 4}, {"seed", 1}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {8, 10}}}},
          {"locations", {{"area", 1.0}, {"per_side", 4}}},
          {"run", {{"duration", 0.1}, {"series_interval", 0.001}}},
          {"criteria", {{"alpha_cri", 0.2}, {"p_cri", 0.6}, {"window", 0.02}}}};
}

// Jobs of about a second each (no early stop), so that a kill lands mid-job.
json slow_campaign(const std::string& name, int per_side, double duration) {
  return {{"name", name},
          {"dimension", 2},
          {"medium", {{"length", 12}, {"seed", 3}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {12}}}},
          {"locations", {{"area", 2.0}, {"per_side", per_side}}},
          {"run", {{"duration", duration}, {"series_interval", 0.01}}},
          {"fidelity", {{"early_stop", false}}}};
}

std::string submit(const Daemon& d, const json& spec) {
  const Reply r = d.post("/v1/campaigns", spec.dump());
  EXPECT_EQ(r.status, 201) << r.body;
  return r.doc().value("id", "");
}

// The busy worker's pid once its job is in the impact phase (0 on timeout).
std::pair<pid_t, std::string> busy_worker(const Daemon& d, double seconds) {
  std::pair<pid_t, std::string> found{0, ""};
  wait_until(
      [&] {
        const json w = d.get("/v1/workers").doc();
        if (!w.is_object()) return false;
        for (const json& s : w["workers"])
          if (s["busy"] == true && s["phase"] == "impact" && s["pid"].is_number()) {
            found = {s["pid"].get<pid_t>(), s["job"].get<std::string>()};
            return true;
          }
        return false;
      },
      seconds);
  return found;
}

}  // namespace

TEST(Daemon, CampaignEndToEnd) {
  Daemon d(fresh("e2e"));
  ASSERT_EQ(d.get("/healthz").status, 200);
  const json spec = tiny_campaign();
  const Reply sub = d.post("/v1/campaigns", spec.dump(2));
  ASSERT_EQ(sub.status, 201) << sub.body;
  const json created = sub.doc();
  const std::string id = created["id"];
  EXPECT_EQ(created["jobs"], 16);
  EXPECT_EQ(created["cases"], 4);
  EXPECT_EQ(created["locations"], 4);
  EXPECT_EQ(created["normalized"]["contact"]["friction_deg"], 45);  // defaults filled in
  EXPECT_EQ(created["spec"], spec);                                 // verbatim

  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 16) << c.dump();
  EXPECT_EQ(c["progress"]["failed"], 0);
  EXPECT_EQ(c["eta_seconds"], 0.0);
  EXPECT_GT(c["rate"]["measured_particle_steps_per_s"].get<double>(), 0);

  // Every job's own metrics.
  std::map<std::string, json> metrics;
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc()["jobs"];
  ASSERT_EQ(jobs.size(), 16u);
  for (const json& j : jobs) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    ASSERT_EQ(full["state"], "done") << full.dump();
    EXPECT_EQ(full["attempts"], 1);
    for (const char* k : {"t_prime", "window_forces", "weight", "max_f_boul", "bounced"})
      EXPECT_TRUE(full["metrics"].contains(k)) << k;
    EXPECT_EQ(full["scene"]["boulder"]["x"], j["x"]);
    metrics[j["id"]] = full["metrics"];
  }
  auto local = [&](const json& m, double alpha) {
    if (m["t_prime"].get<double>() < 0 || m["window_forces"].empty()) return false;
    double fmin = 1e300;
    for (const json& f : m["window_forces"]) fmin = std::min(fmin, f.get<double>());
    return fmin <= alpha * m["weight"].get<double>();
  };

  // Diagram at the campaign's criteria: the local verdicts are the engine's own.
  const json diag = d.get("/v1/campaigns/" + id + "/diagram").doc();
  ASSERT_TRUE(diag.is_object());
  EXPECT_EQ(diag["complete"], true);
  ASSERT_EQ(diag["cases"].size(), 4u);
  for (const json& cs : diag["cases"]) {
    int bounced = 0;
    for (int l = 0; l < 4; ++l) {
      const json& m = metrics[id + "-" + std::to_string(cs["case"].get<int>()) + "-" + std::to_string(l)];
      EXPECT_EQ(local(m, 0.2), m["bounced"].get<bool>());
      bounced += m["bounced"].get<bool>();
    }
    EXPECT_EQ(cs["bounced"], bounced);
    EXPECT_EQ(cs["n"], 4);
    EXPECT_DOUBLE_EQ(cs["fraction"].get<double>(), bounced / 4.0);
    EXPECT_EQ(cs["verdict"], bounced / 4.0 >= 0.6 ? "bounce" : "no_bounce");
  }
  EXPECT_EQ(diag["boundary"].size(), 2u);
  // Any other criteria, no rerun.
  for (double alpha : {0.0, 0.05, 1.0})
    for (double p : {0.5, 0.8}) {
      const json o = d.get("/v1/campaigns/" + id + "/diagram?alpha_cri=" + std::to_string(alpha) +
                           "&p_cri=" + std::to_string(p)).doc();
      ASSERT_TRUE(o.is_object());
      for (const json& cs : o["cases"]) {
        int b = 0;
        for (int l = 0; l < 4; ++l) b += local(metrics[id + "-" + std::to_string(cs["case"].get<int>()) + "-" + std::to_string(l)], alpha);
        EXPECT_EQ(cs["bounced"], b) << alpha;
        EXPECT_EQ(cs["verdict"], b / 4.0 >= p ? "bounce" : "no_bounce") << alpha << " " << p;
      }
    }
  const Reply csv = d.get("/v1/campaigns/" + id + "/diagram?format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(csv.content_type.rfind("text/csv", 0), 0u);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 5);
  EXPECT_EQ(csv.body.rfind("case,radius_rm,thickness_rm,", 0), 0u);
  const Reply svg = d.get("/v1/campaigns/" + id + "/diagram?format=svg&alpha_cri=0.1&p_cri=0.5");
  EXPECT_EQ(svg.status, 200);
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_EQ(svg.body.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.body.find("alpha_cri = 0.1"), std::string::npos);
  EXPECT_NE(svg.body.find("p_cri = 0.5"), std::string::npos);
  EXPECT_NE(svg.body.find("complete: all 4 cases"), std::string::npos);

  // Cases: means and s of the jobs' metrics.
  const json cases = d.get("/v1/campaigns/" + id + "/cases").doc()["cases"];
  ASSERT_EQ(cases.size(), 4u);
  for (const json& cs : cases) {
    std::vector<double> v;
    for (int l = 0; l < 4; ++l)
      v.push_back(metrics[id + "-" + std::to_string(cs["case"].get<int>()) + "-" + std::to_string(l)]["max_f_boul"]);
    double mean = 0;
    for (double x : v) mean += x / 4;
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    EXPECT_NEAR(cs["metrics"]["max_f_boul"]["mean"].get<double>(), mean, 1e-9 * mean);
    EXPECT_NEAR(cs["metrics"]["max_f_boul"]["s"].get<double>(), std::sqrt(ss / 3), 1e-6 * mean);
    EXPECT_EQ(cs["metrics"]["max_f_boul"]["n"], 4);
  }
  EXPECT_EQ(cases[1]["radius_rm"], 1);
  EXPECT_EQ(cases[1]["thickness_rm"], 10);
  EXPECT_EQ(d.get("/v1/campaigns/" + id + "/cases?format=csv").status, 200);

  // Locations with coordinates.
  const json locs = d.get("/v1/campaigns/" + id + "/cases/3/locations").doc();
  ASSERT_EQ(locs["locations"].size(), 4u);
  EXPECT_DOUBLE_EQ(locs["locations"][0]["x"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(locs["locations"][3]["x"].get<double>(), 2.5);
  for (const json& l : locs["locations"]) {
    const json& m = metrics[l["id"].get<std::string>()];
    EXPECT_EQ(l["max_f_boul"], m["max_f_boul"]);
    EXPECT_EQ(l["bounced"], m["bounced"]);
    EXPECT_EQ(l["t_prime"], m["t_prime"]);
  }

  // Stats against another case.
  const json st = d.get("/v1/campaigns/" + id + "/cases/3/stats?metric=max_f_boul&reference=0").doc();
  ASSERT_TRUE(st.is_object());
  EXPECT_EQ(st["n"], 4);
  EXPECT_NEAR(st["mean"].get<double>(), cases[3]["metrics"]["max_f_boul"]["mean"].get<double>(), 1e-6);
  EXPECT_TRUE(st["shapiro_wilk"]["w"].is_number());
  EXPECT_TRUE(st["shapiro_wilk"]["p"].is_number());
  EXPECT_EQ(st["difference"]["dof"], 3.0);
  EXPECT_NEAR(st["difference"]["t_star"].get<double>(), 3.182446305284263, 1e-9);
  const double diff = st["mean"].get<double>() - st["reference"]["mean"].get<double>();
  EXPECT_NEAR(st["difference"]["difference"].get<double>(), diff, 1e-6 * std::fabs(diff) + 1e-9);
  EXPECT_EQ(st["difference"]["zero_inside"],
            st["difference"]["low"].get<double>() <= 0 && st["difference"]["high"].get<double>() >= 0);
  const json st90 = d.get("/v1/campaigns/" + id + "/cases/3/stats?metric=rebound_velocity&reference=" + id + "/1&confidence=0.9").doc();
  EXPECT_EQ(st90["metric"], "rebound_velocity");
  EXPECT_EQ(st90["difference"]["confidence"], 0.9);

  // Series, JSON and CSV.
  const std::string job = id + "-2-1";
  const json sj = d.get("/v1/jobs/" + job + "/series").doc();
  ASSERT_TRUE(sj.is_object());
  EXPECT_EQ(sj["columns"][0], "t");
  EXPECT_EQ(sj["columns"][1], "F_boul");
  ASSERT_GT(sj["rows"].size(), 10u);
  const Reply sc = d.get("/v1/jobs/" + job + "/series?format=csv");
  EXPECT_EQ(sc.status, 200);
  EXPECT_EQ(std::count(sc.body.begin(), sc.body.end(), '\n'), long(sj["rows"].size()) + 1);
  double fmax = 0;
  for (const json& r : sj["rows"])
    if (r[1].is_number()) fmax = std::max(fmax, r[1].get<double>());
  EXPECT_GT(fmax, 0);
  EXPECT_LE(fmax, metrics[job]["max_f_boul"].get<double>() * (1 + 1e-9));  // interval means <= the peak

  // Resubmitting the same spec returns the same campaign.
  const Reply again = d.post("/v1/campaigns", spec.dump());
  EXPECT_EQ(again.status, 200);
  EXPECT_EQ(again.doc()["id"], id);
  EXPECT_EQ(again.doc()["created"], false);

  const std::string prom = d.get("/metrics").body;
  EXPECT_NE(prom.find("talus_jobs{state=\"done\"} 16"), std::string::npos) << prom;
  EXPECT_NE(prom.find("talus_workers_total 2"), std::string::npos);
  EXPECT_NE(prom.find("talus_particle_steps_total"), std::string::npos);
  EXPECT_NE(prom.find("talus_http_request_duration_seconds_count{route=\"/v1/jobs/{id}\",method=\"GET\"} 16"), std::string::npos);
  EXPECT_EQ(d.get("/").status, 200);
  EXPECT_EQ(d.stop(SIGTERM), 0);
}

TEST(Daemon, KilledDaemonResumesWithOneResultPerJob) {
  const fs::path data = fresh("recover");
  auto d = std::make_unique<Daemon>(data);
  const std::string id = submit(*d, slow_campaign("recover", 4, 8.0));
  ASSERT_EQ(id, "c1");
  // Kill it with SIGKILL while jobs run and some are done.
  ASSERT_TRUE(wait_until([&] {
    const json c = d->campaign(id);
    return c["progress"]["done"].get<int>() >= 2 && c["progress"]["running"].get<int>() >= 1;
  }, 90)) << d->log_tail();
  std::vector<pid_t> workers;
  const Reply wr = d->get("/v1/workers");
  const json wdoc = wr.doc();  // (a named value: a range-for over a temporary's member dangles)
  for (const json& w : wdoc["workers"])
    if (w["pid"].is_number()) workers.push_back(w["pid"]);
  EXPECT_EQ(workers.size(), 2u) << wr.body;
  const int status = d->stop(SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(status));
  // The workers die with it (PR_SET_PDEATHSIG).
  EXPECT_TRUE(wait_until([&] {
    for (pid_t p : workers)
      if (::kill(p, 0) == 0) return false;
    return true;
  }, 10));

  d->keep_data();
  d = std::make_unique<Daemon>(data);
  EXPECT_NE(d->log().find("requeued"), std::string::npos);
  const json c = d->wait_completed(id, 120);
  EXPECT_EQ(c["state"], "completed");
  EXPECT_EQ(c["progress"]["done"], 8) << c.dump();
  const std::string prom = d->get("/metrics").body;
  EXPECT_NE(prom.find("talus_results 8\n"), std::string::npos) << prom;
  int interrupted = 0;
  const json jobs = d->get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d->get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(full["state"], "done");
    EXPECT_TRUE(full["metrics"].is_object());
    int done_attempts = 0;
    for (const json& h : full["history"]) {
      done_attempts += h["outcome"] == "done";
      interrupted += h["outcome"] == "interrupted";
    }
    EXPECT_EQ(done_attempts, 1) << full["history"].dump();
  }
  EXPECT_GE(interrupted, 1);
  // Nothing is running after a restart, so nothing requeues.
  EXPECT_EQ(d->stop(SIGTERM), 0);
  d->keep_data();
  d = std::make_unique<Daemon>(data);
  EXPECT_EQ(d->log().find("requeued"), std::string::npos);
  EXPECT_EQ(d->campaign(id)["progress"]["done"], 8);
}

TEST(Daemon, KilledWorkerJobIsRetried) {
  Daemon d(fresh("workerkill"));
  const std::string id = submit(d, slow_campaign("workerkill", 1, 20.0));
  const auto [pid, job] = busy_worker(d, 60);
  ASSERT_GT(pid, 0) << d.log_tail();
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const json c = d.wait_completed(id, 90);
  EXPECT_EQ(c["progress"]["done"], 2) << c.dump() << d.log_tail();
  const json j = d.get("/v1/jobs/" + job).doc();
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["attempts"], 2);
  ASSERT_GE(j["history"].size(), 2u);
  EXPECT_EQ(j["history"][0]["outcome"], "retry");
  EXPECT_EQ(j["history"][0]["code"], "worker_crashed");
  EXPECT_NE(j["history"][0]["message"].get<std::string>().find("signal 9"), std::string::npos) << j.dump();
  EXPECT_EQ(j["error"]["code"], "worker_crashed");  // the reason stays visible
  EXPECT_NE(d.get("/metrics").body.find("talus_worker_events_total{event=\"crashed\"} 1"), std::string::npos);
}

TEST(Daemon, HungWorkerIsKilledAndItsJobRetried) {
  Daemon d(fresh("hang"), {"--progress-timeout", "2"});
  const std::string id = submit(d, slow_campaign("hang", 1, 20.0));
  const auto [pid, job] = busy_worker(d, 60);
  ASSERT_GT(pid, 0) << d.log_tail();
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);  // no more progress lines
  const json c = d.wait_completed(id, 90);
  EXPECT_EQ(c["progress"]["done"], 2) << c.dump() << d.log_tail();
  const json j = d.get("/v1/jobs/" + job).doc();
  EXPECT_EQ(j["attempts"], 2);
  EXPECT_EQ(j["history"][0]["code"], "timeout");
  EXPECT_NE(d.get("/metrics").body.find("talus_worker_events_total{event=\"hung\"} 1"), std::string::npos);
  ::kill(pid, SIGKILL);  // already killed by talusd; harmless
}

TEST(Daemon, UnstableRunsFailAtOnceWithTheirReason) {
  Daemon d(fresh("unstable"));
  json spec = tiny_campaign("unstable");
  spec["grid"] = {{"boulder_radius_rm", {2}}, {"thickness_rm", {10}}};
  spec["locations"]["per_side"] = 2;
  spec["fidelity"] = {{"energy_tolerance", 1e-9}};
  const std::string id = submit(d, spec);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed");
  EXPECT_EQ(c["progress"]["failed"], 2) << c.dump();
  const json j = d.get("/v1/jobs/" + id + "-0-0").doc();
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["attempts"], 1);  // not retried
  EXPECT_EQ(j["error"]["code"], "unstable");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("energy"), std::string::npos) << j.dump();
  const json diag = d.get("/v1/campaigns/" + id + "/diagram").doc();
  EXPECT_EQ(diag["cases"][0]["failed"], 2);
  EXPECT_TRUE(diag["cases"][0]["verdict"].is_null());
  EXPECT_EQ(diag["complete"], false);
  const json loc = d.get("/v1/campaigns/" + id + "/cases/0/locations").doc();
  EXPECT_EQ(loc["locations"][0]["error"]["code"], "unstable");
}

TEST(Daemon, CancelStopsSchedulingAndEndsRunningJobs) {
  Daemon d(fresh("cancel"));
  const std::string id = submit(d, slow_campaign("cancel", 4, 60.0));
  const auto [pid, job] = busy_worker(d, 60);
  ASSERT_GT(pid, 0) << d.log_tail();
  const auto t0 = Clock::now();
  const Reply r = d.post("/v1/campaigns/" + id + "/cancel", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.doc()["state"], "cancelled");
  EXPECT_FALSE(r.doc()["stopping"].empty());
  ASSERT_TRUE(wait_until([&] { return d.campaign(id)["progress"]["running"] == 0; }, 20)) << d.log_tail();
  EXPECT_LT(Clock::now() - t0, 15s);  // a 30 s run ended early
  const json c = d.campaign(id);
  EXPECT_EQ(c["state"], "cancelled");
  EXPECT_EQ(c["progress"]["cancelled"].get<int>() + c["progress"]["done"].get<int>(), 8);
  EXPECT_EQ(d.get("/v1/jobs/" + job).doc()["state"], "cancelled");
  EXPECT_EQ(d.get("/v1/jobs/" + job).doc()["error"]["code"], "cancelled");
  // The workers are free again and the process is the same one (no kill needed).
  std::this_thread::sleep_for(300ms);
  bool same = false;
  const json workers = d.get("/v1/workers").doc();
  for (const json& w : workers["workers"]) {
    EXPECT_EQ(w["busy"], false);
    same = same || (w["pid"].is_number() && w["pid"].get<pid_t>() == pid);
  }
  EXPECT_TRUE(same);
  EXPECT_EQ(d.post("/v1/campaigns/c99/cancel", "").status, 404);
}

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

TEST(Daemon, ConcurrentRequestsWhileJobsRun) {
  Daemon d(fresh("load"), {"--http-threads", "16"});
  const std::string busy = submit(d, slow_campaign("load", 3, 10.0));
  ASSERT_TRUE(wait_until([&] { return d.campaign(busy)["progress"]["running"].get<int>() > 0; }, 60));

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
