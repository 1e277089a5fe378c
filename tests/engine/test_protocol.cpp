// The worker protocol (SERVICE.md, schemas/messages/): `talus-engine worker` driven through
// pipes, every line it writes checked against its message schema.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "common/schemas.h"
#include "common/series.h"

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// A fresh, empty directory named by the running test.
std::string fresh_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return talus::test::fresh_dir("talus-" + std::string(info->name()), name);
}

// talus-engine worker as a child process with its stdin and stdout on pipes (stderr inherited:
// its log shows with the test output).
class Worker {
 public:
  explicit Worker(const std::string& cache) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork");
    if (pid_ == 0) {
      ::dup2(in[0], STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      ::close(in[0]); ::close(in[1]); ::close(out[0]); ::close(out[1]);
      ::execl(TALUS_ENGINE, TALUS_ENGINE, "worker", "--cache", cache.c_str(), "--threads", "1",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
    ::signal(SIGPIPE, SIG_IGN);
  }
  ~Worker() {
    close_input();
    if (from_ >= 0) ::close(from_);
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  void send_line(const std::string& line) {
    const std::string s = line + "\n";
    ASSERT_EQ(::write(to_, s.data(), s.size()), ssize_t(s.size()));
  }
  void send(const json& message) { send_line(message.dump()); }
  void close_input() {
    if (to_ >= 0) ::close(to_);
    to_ = -1;
  }
  void signal(int sig) { ::kill(pid_, sig); }

  // The next protocol line (validated against its message schema); null on timeout or EOF.
  json next(double timeout_s = 120) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        const std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        json m;
        try {
          m = json::parse(line);
        } catch (const json::exception& e) {
          ADD_FAILURE() << "worker wrote a line that is not JSON: " << line;
          return nullptr;
        }
        check_schema(m);
        return m;
      }
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (left <= 0) return nullptr;
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, int(left * 1000) + 1) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) return nullptr;
      buffer_.append(chunk, std::size_t(n));
    }
  }

  // The next message that is not a progress report of `job` (nor the receipt of any run: the
  // worker says "received" for each run as soon as it has it, queued ones included).
  json next_reply(const std::string& job, double timeout_s = 120) {
    for (;;) {
      json m = next(timeout_s);
      if (m.is_null()) return m;
      if (m["type"] == "progress" && m["phase"] == "received") continue;
      if (m["type"] == "progress") {
        EXPECT_EQ(m["job"], job);
        ++progress_seen_;
        continue;
      }
      return m;
    }
  }
  // Waits for a progress report of `job` in `phase` ("" for any).
  bool wait_progress(const std::string& job, const std::string& phase, double timeout_s = 120) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      json m = next(std::chrono::duration<double>(deadline - Clock::now()).count());
      if (m.is_null()) return false;
      if (m["type"] != "progress") {
        ADD_FAILURE() << "expected progress, got " << m.dump();
        return false;
      }
      if (m["phase"] == "received" && m["job"] != job) continue;  // another run's receipt
      EXPECT_EQ(m["job"], job);
      if (phase.empty() || m["phase"] == phase) return true;
    }
    return false;
  }

  // Exit status, or -1 when the worker has not exited in time (then it is killed).
  int wait_exit(double timeout_s = 60) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (Clock::now() < deadline) {
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      ::usleep(20000);
    }
    return -1;
  }

  int progress_seen() const { return progress_seen_; }

 private:
  static void check_schema(const json& m) {
    ASSERT_TRUE(m.is_object() && m.contains("type") && m["type"].is_string()) << m.dump();
    const talus::common::JsonSchema* schema = talus::common::message_schema(m["type"].get<std::string>());
    ASSERT_NE(schema, nullptr) << "unknown message type: " << m.dump();
    const auto v = schema->validate(m);
    EXPECT_TRUE(v.empty()) << talus::common::violations_text(v) << "\n  in " << m.dump().substr(0, 2000);
  }

  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  bool exited_ = false;
  std::string buffer_;
  int progress_seen_ = 0;
};

// A tiny 2D scene: a 4 m box, H = 8 R_m, R_b = 2 R_m; prepares in a second or two.
json tiny_scene(double duration = 0.08) {
  return {{"kind", "impact"},
          {"dimension", 2},
          {"medium", {{"mean_radius", 0.2}, {"length", 4}, {"thickness_rm", 8}, {"seed", 3}}},
          {"boulder", {{"radius_rm", 2}, {"speed", 10}}},
          {"run", {{"duration", duration}, {"series_interval", 0.001}, {"threads", 1}}}};
}

json run_message(const std::string& job, const json& scene) {
  return {{"type", "run"}, {"job", job}, {"scene", scene}};
}

bool names(const json& error, const std::string& pointer) {
  if (error.value("message", "").find(pointer) == std::string::npos) return false;
  if (!error.contains("details")) return false;
  for (const json& v : error["details"]["violations"])
    if (v["pointer"] == pointer) return true;
  return false;
}

void expect_hello(Worker& w) {
  const json hello = w.next(30);
  ASSERT_FALSE(hello.is_null()) << "no hello";
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["protocol"], 1);
  EXPECT_NE(hello["engine"].get<std::string>().find("talus-engine"), std::string::npos);
  EXPECT_EQ(hello["threads"], 1);
}

}  // namespace

TEST(WorkerProtocol, TwoRunsOnOneSampleReuseIt) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  w.send(run_message("job-1", tiny_scene()));
  const json r1 = w.next_reply("job-1");
  ASSERT_EQ(r1["type"], "result") << r1.dump();
  EXPECT_EQ(r1["job"], "job-1");
  EXPECT_EQ(r1["kind"], "impact");
  EXPECT_GT(r1["metrics"]["max_f_boul"].get<double>(), 0);
  EXPECT_GT(r1["metrics"]["weight"].get<double>(), 0);
  EXPECT_EQ(r1["series"]["columns"], json(talus::common::series_columns()));
  ASSERT_FALSE(r1["series"]["rows"].empty());
  EXPECT_EQ(r1["series"]["rows"][0].size(), talus::common::series_columns().size());
  EXPECT_GT(r1["run"]["grains"].get<int>(), 10);
  EXPECT_GT(r1["run"]["dt"].get<double>(), 0);
  EXPECT_FALSE(r1["run"]["sample"]["reused"].get<bool>()) << "a fresh cache holds no sample";
  EXPECT_GT(r1["run"]["sample"]["porosity"].get<double>(), 0);

  w.send(run_message("job-2", tiny_scene()));
  const json r2 = w.next_reply("job-2");
  ASSERT_EQ(r2["type"], "result") << r2.dump();
  EXPECT_EQ(r2["job"], "job-2");
  EXPECT_TRUE(r2["run"]["sample"]["reused"].get<bool>()) << "the second run must reuse the sample";
  EXPECT_EQ(r1["metrics"], r2["metrics"]) << "same scene, same sample: same metrics";
  EXPECT_EQ(r1["series"], r2["series"]);

  w.send({{"type", "shutdown"}});
  EXPECT_EQ(w.wait_exit(), 0);
}

TEST(WorkerProtocol, MalformedMessagesGetErrorsAndTheWorkerKeepsServing) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  w.send_line("this is not JSON");
  json e = w.next(30);
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["code"], "invalid_message");
  EXPECT_TRUE(e["job"].is_null());

  w.send_line("[1, 2, 3]");
  e = w.next(30);
  EXPECT_EQ(e["code"], "invalid_message") << e.dump();

  w.send({{"type", "frobnicate"}, {"job", "j"}});
  e = w.next(30);
  EXPECT_EQ(e["code"], "invalid_message") << e.dump();
  EXPECT_EQ(e["job"], "j");
  EXPECT_TRUE(names(e, "/type")) << e.dump();

  w.send({{"type", "run"}, {"scene", tiny_scene()}});  // no job id
  e = w.next(30);
  EXPECT_EQ(e["code"], "invalid_message") << e.dump();
  EXPECT_TRUE(names(e, "/job")) << e.dump();

  w.send({{"type", "cancel"}, {"job", "nobody"}});  // no such job: ignored, no reply
  w.send_line("");                                   // blank line: ignored

  // Still serving: a quick scene.
  const json collision = {{"kind", "collision"}, {"boulder", {{"radius_rm", 2}}}};
  w.send(run_message("after", collision));
  const json r = w.next_reply("after");
  ASSERT_EQ(r["type"], "result") << r.dump();
  EXPECT_EQ(r["job"], "after");
  EXPECT_EQ(r["kind"], "collision");
  EXPECT_GT(r["metrics"]["measured"].get<double>(), 0);
  EXPECT_NEAR(r["metrics"]["measured"].get<double>(), r["metrics"]["analytic"].get<double>(),
              0.05 * r["metrics"]["analytic"].get<double>());

  w.close_input();  // end of input: exit 0
  EXPECT_EQ(w.wait_exit(), 0);
}

TEST(WorkerProtocol, SchemaViolationsAreNamedByPointer) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  json scene = tiny_scene();
  scene["medium"]["mean_radius"] = -0.2;
  scene["run"]["duration"] = -1;
  scene["medium"]["colour"] = "grey";
  w.send(run_message("bad", scene));
  const json e = w.next_reply("bad", 30);
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["code"], "invalid_scene");
  EXPECT_EQ(e["job"], "bad");
  EXPECT_TRUE(names(e, "/medium/mean_radius")) << e.dump();
  EXPECT_TRUE(names(e, "/run/duration")) << "every violation, not just the first: " << e.dump();
  EXPECT_TRUE(names(e, "/medium/colour")) << e.dump();

  w.send({{"type", "shutdown"}});
  EXPECT_EQ(w.wait_exit(), 0);
}

TEST(WorkerProtocol, AbsurdSceneIsRefusedAtOnce) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  // 200 m x 200 m x 5 m of 5 cm grains: ~6e9 grains.
  json scene = {{"medium", {{"mean_radius", 0.05}, {"length", 200}, {"width", 200}, {"thickness", 5}}}};
  w.send(run_message("absurd", scene));
  const json got = w.next(30);  // the worker has the run
  EXPECT_EQ(got["phase"], "received") << got.dump();
  const json e = w.next(30);  // then the very next line: no progress, no deposition started
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["code"], "invalid_scene");
  EXPECT_TRUE(names(e, "/medium")) << e.dump();
  EXPECT_NE(e["message"].get<std::string>().find("grains"), std::string::npos) << e.dump();

  w.send({{"type", "shutdown"}});
  EXPECT_EQ(w.wait_exit(), 0);
}

// Values the schema's types accept but the physics cannot run (the probe's: the worker threw
// bad_alloc, or found no contact possible, and each was retried as `internal`) are refused by
// the scene's physical ranges, at once, as invalid_scene; a key given twice is no message.
TEST(WorkerProtocol, ValuesOutsideThePhysicalRangesAreInvalidScenes) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);
  const std::vector<std::pair<std::string, double>> cases = {{"/boulder/speed", 1e308},
                                                             {"/boulder/speed", 1e-320},
                                                             {"/contact/rolling_stiffness", 1.8e19},
                                                             {"/contact/normal_modulus", 1e-320}};
  int k = 0;
  for (const auto& [pointer, value] : cases) {
    json scene = tiny_scene();
    scene[json::json_pointer(pointer)] = value;
    const std::string id = "range" + std::to_string(k++);
    w.send(run_message(id, scene));
    const json e = w.next_reply(id, 30);
    ASSERT_EQ(e["type"], "error") << e.dump();
    EXPECT_EQ(e["code"], "invalid_scene") << e.dump();
    EXPECT_EQ(e["job"], id);
    EXPECT_TRUE(names(e, pointer)) << e.dump();
  }
  w.send_line(R"({"type": "run", "type": "shutdown"})");
  const json dup = w.next(30);
  EXPECT_EQ(dup["code"], "invalid_message") << dup.dump();
  EXPECT_NE(dup["message"].get<std::string>().find("duplicate key \"type\""), std::string::npos) << dup.dump();

  w.send({{"type", "shutdown"}});
  EXPECT_EQ(w.wait_exit(), 0);
}

TEST(WorkerProtocol, CancelStopsTheRunningJob) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  // Prepare the sample first, so the long run is in its impact phase when cancelled.
  w.send(run_message("warm", tiny_scene(0.02)));
  ASSERT_EQ(w.next_reply("warm")["type"], "result");

  json long_scene = tiny_scene(60);
  long_scene["fidelity"] = {{"early_stop", false}};
  w.send(run_message("long", long_scene));
  w.send(run_message("queued", long_scene));
  ASSERT_TRUE(w.wait_progress("long", "impact")) << "no progress within the time";
  const json p = w.next(30);  // progress keeps coming (every 2 s of wall time at most)
  ASSERT_EQ(p["type"], "progress") << p.dump();
  EXPECT_GT(p["time"].get<double>(), 0);

  w.send({{"type", "cancel"}, {"job", "queued"}});  // a queued job is dropped
  json e = w.next_reply("long", 30);
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["job"], "queued");
  EXPECT_EQ(e["code"], "cancelled");

  w.send({{"type", "cancel"}, {"job", "long"}});  // 60 s simulated: minutes of work left
  e = w.next_reply("long", 30);
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["job"], "long");
  EXPECT_EQ(e["code"], "cancelled");

  // Still serving after a cancel.
  w.send(run_message("again", tiny_scene(0.02)));
  const json r = w.next_reply("again");
  ASSERT_EQ(r["type"], "result") << r.dump();
  EXPECT_TRUE(r["run"]["sample"]["reused"].get<bool>());

  w.send({{"type", "shutdown"}});
  EXPECT_EQ(w.wait_exit(), 0);
}

TEST(WorkerProtocol, SigtermEndsTheRunCleanly) {
  Worker w(fresh_dir("cache"));
  expect_hello(w);

  json long_scene = tiny_scene(60);
  long_scene["fidelity"] = {{"early_stop", false}};
  w.send(run_message("long", long_scene));
  ASSERT_TRUE(w.wait_progress("long", "")) << "no progress within the time";
  w.signal(SIGTERM);
  const json e = w.next_reply("long", 30);
  ASSERT_EQ(e["type"], "error") << e.dump();
  EXPECT_EQ(e["job"], "long");
  EXPECT_EQ(e["code"], "cancelled");
  EXPECT_EQ(w.wait_exit(), 0);
}
