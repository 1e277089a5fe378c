// The local worker pool with a shell script standing in for talus-engine (it speaks just enough
// of the protocol: hello, a result for every run, exit on shutdown): a queued job runs to a
// stored result through the pool's steps (start a worker, claim, run, result, finish, stop).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/protocol.h"
#include "temp_store.h"
#include "worker_pool.h"

using nlohmann::json;
using namespace talus::orch;
namespace fs = std::filesystem;

namespace {

constexpr double kPatience = 60;  // [s] upper bound of every wait below (they end on a condition)

fs::path fresh_dir(const std::string& name) { return talus::test::scratch_dir("talus-pool-" + name); }

// A fake engine: hello, then a result for each run. The run's job id is its first key (nlohmann
// sorts keys).
std::string fake_engine(const fs::path& dir) {
  const fs::path script = dir / "fake-engine";
  std::ofstream out(script);
  out << "#!/bin/sh\n"
      << "echo '{\"type\":\"hello\",\"protocol\":" << talus::protocol::kVersion << ",\"engine\":\"fake\"}'\n";
  out << "while read -r line; do\n"
      << "  case \"$line\" in\n"
      << "    *'\"type\":\"run\"'*)\n"
      << "      job=$(printf '%s\\n' \"$line\" | sed 's/^{\"job\":\"\\([^\"]*\\)\".*/\\1/')\n"
      << "      echo \"{\\\"type\\\":\\\"result\\\",\\\"job\\\":\\\"$job\\\",\\\"metrics\\\":{\\\"max_f_boul\\\":1.0},"
         "\\\"run\\\":{\\\"wall\\\":0.1,\\\"steps\\\":10,\\\"grains\\\":2},\\\"series\\\":{\\\"columns\\\":[],\\\"rows\\\":[]}}\";;\n"
      << "    *'\"type\":\"shutdown\"'*) exit 0;;\n"
      << "  esac\n"
      << "done\n";
  out.close();
  fs::permissions(script, fs::perms::owner_all);
  return script.string();
}

json one_job_spec(int thickness) {
  return {{"dimension", 2},
          {"medium", {{"length", 4}}},
          {"grid", {{"boulder_radius_rm", {1}}, {"thickness_rm", {thickness}}}},
          {"locations", {{"area", 1.0}, {"per_side", 1}}},
          {"run", {{"duration", 0.1}}}};
}

template <class F>
bool wait_until(F done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kPatience);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

PoolOptions options(const std::string& engine) {
  PoolOptions o;
  o.engine = engine;
  o.workers = 1;
  o.idle_poll = 600;  // the pool sleeps until notified: nothing happens behind the test's back
  o.backoff = 0.01;
  return o;
}

}  // namespace

TEST(WorkerPool, RunsAJobToAStoredResult) {
  ::signal(SIGPIPE, SIG_IGN);  // as talusd: a dead worker's pipe is an error, not a signal
  const fs::path dir = fresh_dir("run");
  Store store((dir / "talus.db").string());
  store.submit("x", plan_campaign(one_job_spec(8), {}));
  WorkerPool pool(store, options(fake_engine(dir)));
  pool.start();
  ASSERT_TRUE(wait_until([&] { return store.job("c1-0-0")->state == JobState::done; }));
  pool.stop();
  const auto j = store.job("c1-0-0");
  EXPECT_EQ(j->attempts, 1);
  EXPECT_EQ(j->metrics["max_f_boul"], 1.0);
  EXPECT_DOUBLE_EQ(j->particle_steps, 20);
  EXPECT_EQ(pool.counters().done, 1u);
  EXPECT_EQ(pool.counters().spawned, 1u);
  EXPECT_EQ(store.campaign("c1")->state(), "completed");
}

// Workers that die idle, right after their hello, before any job reaches them: whether the pool
// finds one dead before the claim or its job's message finds the pipe closed, no run of the job
// happened, so none of its attempts is used (the probe found each such death charged one).
TEST(WorkerPool, AWorkerDyingIdleNeverUsesAnAttemptOfTheJob) {
  ::signal(SIGPIPE, SIG_IGN);
  const fs::path dir = fresh_dir("idle-death");
  const fs::path script = dir / "dying-engine";
  {
    std::ofstream out(script);
    out << "#!/bin/sh\n"
        << "echo '{\"type\":\"hello\",\"protocol\":" << talus::protocol::kVersion << ",\"engine\":\"fake\"}'\n"
        << "exit 0\n";
  }
  fs::permissions(script, fs::perms::owner_all);
  Store store((dir / "talus.db").string());
  store.submit("x", plan_campaign(one_job_spec(8), {}));
  PoolOptions o = options(script.string());
  o.max_attempts = 2;
  WorkerPool pool(store, o);
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.counters().crashed >= 6; }))
      << pool.counters().crashed << " crashed, " << pool.counters().spawned << " spawned, job " << store.job("c1-0-0")->attempts;
  pool.stop();
  const auto j = store.job("c1-0-0");
  EXPECT_EQ(j->state, JobState::queued);  // not failed after --max-attempts deaths
  EXPECT_EQ(j->attempts, 0);
  for (const auto& a : store.attempts("c1-0-0")) EXPECT_NE(a.outcome, "retry") << a.message;
}

// Two workers, three jobs on one bed that no job has used yet: the second worker waits while
// the first deposits it, then loads it (here: finds the marker the first left), where claiming
// at once would deposit the same bed twice side by side (the H 50 R_m pilot spent ~12 min of a
// core so). The fake engine says `deposition` for half a second when the marker is missing.
TEST(WorkerPool, ASecondWorkerWaitsForTheBedTheFirstDeposits) {
  ::signal(SIGPIPE, SIG_IGN);
  const fs::path dir = fresh_dir("one-deposition");
  const fs::path script = dir / "depositing-engine", mark = dir / "deposited";
  {
    auto progress = [](const char* phase) {
      return std::string("      echo \"{\\\"type\\\":\\\"progress\\\",\\\"job\\\":\\\"$job\\\",\\\"phase\\\":\\\"") + phase +
             "\\\",\\\"time\\\":0,\\\"fraction\\\":0,\\\"particle_steps_per_s\\\":0,\\\"wall\\\":0}\"\n";
    };
    std::ofstream out(script);
    out << "#!/bin/sh\n"
        << "echo '{\"type\":\"hello\",\"protocol\":" << talus::protocol::kVersion << ",\"engine\":\"fake\"}'\n"
        << "while read -r line; do\n"
        << "  case \"$line\" in\n"
        << "    *'\"type\":\"run\"'*)\n"
        << "      job=$(printf '%s\\n' \"$line\" | sed 's/^{\"job\":\"\\([^\"]*\\)\".*/\\1/')\n"
        << progress(talus::protocol::kPhaseReceived) << "      reused=true\n"
        << "      if [ ! -e '" << mark.string() << "' ]; then\n"
        << progress(talus::protocol::kPhaseDeposition) << "        sleep 0.5; touch '" << mark.string()
        << "'; reused=false\n"
        << "      fi\n"
        << progress(talus::protocol::kPhaseImpact)
        << "      echo \"{\\\"type\\\":\\\"result\\\",\\\"job\\\":\\\"$job\\\",\\\"metrics\\\":{\\\"max_f_boul\\\":1.0},"
           "\\\"run\\\":{\\\"wall\\\":0.1,\\\"steps\\\":10,\\\"grains\\\":2,\\\"sample\\\":{\\\"reused\\\":$reused}},"
           "\\\"series\\\":{\\\"columns\\\":[],\\\"rows\\\":[]}}\";;\n"
        << "    *'\"type\":\"shutdown\"'*) exit 0;;\n"
        << "  esac\n"
        << "done\n";
  }
  fs::permissions(script, fs::perms::owner_all);
  Store store((dir / "talus.db").string());
  json spec = one_job_spec(8);
  spec["grid"]["boulder_radius_rm"] = {1, 2, 3};  // three cases on the one bed
  store.submit("x", plan_campaign(spec, {}));
  PoolOptions o = options(script.string());
  o.workers = 2;
  WorkerPool pool(store, o);
  pool.start();
  const std::vector<std::string> jobs = {"c1-0-0", "c1-1-0", "c1-2-0"};
  ASSERT_TRUE(wait_until([&] {
    for (const std::string& j : jobs)
      if (store.job(j)->state != JobState::done) return false;
    return true;
  }));
  pool.stop();
  int deposited = 0;
  for (const std::string& j : jobs) deposited += store.job(j)->run["sample"]["reused"] == false;
  EXPECT_EQ(deposited, 1);
  EXPECT_EQ(pool.counters().done, 3u);
}
