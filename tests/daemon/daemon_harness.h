// The harness of talusd's integration tests: the built daemon (with the built talus-engine
// workers) on an ephemeral port with a temporary data directory, an HTTP client, condition waits
// with generous deadlines (a loaded machine is slow, never wrong), and the tiny campaigns.
#pragma once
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

#include "temp_store.h"

namespace talus::test {

using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Deadlines of the condition waits: far beyond what an idle machine needs (a tiny campaign
// completes in seconds), so that only a real hang fails a test, never a slow machine.
inline constexpr double kStartDeadline = 120;   // [s] for talusd to write its port file
inline constexpr double kCompleteDeadline = 400;  // [s] for a campaign to complete

// Samples are shared by every daemon of these tests, across runs (the engine's cache is
// versioned, checksummed and written atomically, so sharing it is safe; the samples are tiny).
inline fs::path shared_cache() {
  static const fs::path p = [] {
    fs::path d = fs::path(::testing::TempDir()) / "talusd-tests-sample-cache";
    fs::create_directories(d);
    return d;
  }();
  return p;
}

inline std::string read_text(const fs::path& p) {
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
      if (Clock::now() - t0 > std::chrono::duration<double>(kStartDeadline))
        throw std::runtime_error("talusd did not start:\n" + read_text(log));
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
  json wait_completed(const std::string& id, double seconds = kCompleteDeadline) const {
    return wait_finished("/v1/campaigns/" + id, seconds);
  }
  // Polls until the study has no queued or running run.
  json wait_study(const std::string& id, double seconds = kCompleteDeadline) const {
    return wait_finished("/v1/studies/" + id, seconds);
  }

  // Polls `path` (a campaign or a study) until its state is neither queued, running nor piloting.
  json wait_finished(const std::string& path, double seconds) const {
    const auto t0 = Clock::now();
    json c;
    for (;;) {
      c = get(path).doc();
      if (c.is_object() && c["state"] != "queued" && c["state"] != "running" && c["state"] != "piloting") return c;
      if (Clock::now() - t0 > std::chrono::duration<double>(seconds)) {
        ADD_FAILURE() << path << " did not complete: " << c.dump() << "\n" << log_tail();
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

inline bool wait_until(const std::function<bool()>& pred, double seconds) {
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    if (pred()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return pred();
}

inline fs::path fresh(const std::string& name) { return scratch_dir("talusd-" + name, false); }

// 2 x 2 cases x 4 locations, 0.1 s impacts on a 4 m x 2 m (10 R_m) bed: seconds in all.
inline json tiny_campaign(const std::string& name = "tiny") {
  return {{"name", name},
          {"dimension", 2},
          {"medium", {{"length", 4}, {"seed", 1}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {8, 10}}}},
          {"locations", {{"area", 1.0}, {"per_side", 4}}},
          {"run", {{"duration", 0.1}, {"series_interval", 0.001}}},
          {"criteria", {{"alpha_cri", 0.2}, {"p_cri", 0.6}, {"window", 0.02}}}};
}

// Jobs of about a second each (no early stop), so that a kill lands mid-job.
inline json slow_campaign(const std::string& name, int per_side, double duration) {
  return {{"name", name},
          {"dimension", 2},
          {"medium", {{"length", 12}, {"seed", 3}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {12}}}},
          {"locations", {{"area", 2.0}, {"per_side", per_side}}},
          {"run", {{"duration", duration}, {"series_interval", 0.01}}},
          {"fidelity", {{"early_stop", false}}}};
}

// How many attempts of a job's history (GET /v1/jobs/{id}) ended with `outcome`.
inline int outcomes(const json& job, const char* outcome) {
  int n = 0;
  for (const json& h : job["history"]) n += h["outcome"] == outcome;
  return n;
}

inline std::string submit(const Daemon& d, const json& spec) {
  const Reply r = d.post("/v1/campaigns", spec.dump());
  EXPECT_EQ(r.status, 201) << r.body;
  return r.doc().value("id", "");
}

// The busy worker's pid once its job is in the impact phase (0 on timeout).
inline std::pair<pid_t, std::string> busy_worker(const Daemon& d, double seconds) {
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

}  // namespace talus::test
