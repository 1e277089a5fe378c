// talusd on the Slurm backend (orchestrator/slurm_backend.h), against a private single-node
// Slurm started for these tests (deploy/slurm/private-cluster.sh) and stopped after them: the
// tiny campaign gives the local backend's results; a talusd killed mid-campaign re-adopts its
// tasks (one result per job, nothing requeued); a campaign's cancel scancels its tasks; a task
// killed on its node, or scancelled behind talusd's back, is retried.
#include <cstdlib>

#include "daemon_harness.h"

using namespace talus::test;

namespace {

fs::path cluster_dir() { return fs::path(::testing::TempDir()) / ("talus-slurm-" + std::to_string(::getpid())); }

std::string run(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

class Slurm : public ::testing::Test {
 protected:
  // One cluster for the suite: its daemons start in seconds, but not in no time.
  static void SetUpTestSuite() {
    fs::remove_all(cluster_dir());
    fs::create_directories(cluster_dir());
    const std::string script = std::string(TALUS_SOURCE_DIR) + "/deploy/slurm/private-cluster.sh";
    std::string line = run(script + " start " + cluster_dir().string() + " 2>" + (cluster_dir() / "start.log").string());
    while (!line.empty() && line.back() == '\n') line.pop_back();
    const std::string prefix = "SLURM_CONF=";
    if (line.rfind(prefix, 0) == 0) {
      ::setenv("SLURM_CONF", line.substr(prefix.size()).c_str(), 1);  // talusd and its sbatch inherit it
      started_ = true;
    } else {
      start_error_ = line + read_text(cluster_dir() / "start.log");
    }
  }
  static void TearDownTestSuite() {
    run(std::string(TALUS_SOURCE_DIR) + "/deploy/slurm/private-cluster.sh stop " + cluster_dir().string() + " 2>&1");
  }
  void SetUp() override { ASSERT_TRUE(started_) << "the private Slurm did not start:\n" << start_error_; }

  // A talusd on the Slurm backend, polling every second.
  static std::vector<std::string> slurm_flags(const fs::path& data) {
    return {"--backend", "slurm", "--spool", (data / "spool").string(), "--poll-interval", "1"};
  }
  // What squeue lists of every job on the cluster.
  static std::string squeue() { return run("squeue --noheader --array --format='%i|%T|%j' 2>&1"); }

  static inline bool started_ = false;
  static inline std::string start_error_;
};

// The pid of a running task's engine under talusd's spool in `data` ("" if none came); not a
// sample's preparation job.
std::string running_engine(const fs::path& data) {
  std::string pid;
  wait_until([&] {
    // ([t]: the pattern does not match the shell that runs pgrep)
    pid = run("pgrep -af '[t]alus-engine task .*" + (data / "spool").string() +
              "' | grep -v -e --prepare | head -1 | cut -d' ' -f1");
    while (!pid.empty() && pid.back() == '\n') pid.pop_back();
    return !pid.empty();
  }, kCompleteDeadline);
  return pid;
}

std::map<std::string, json> metrics_by_job(const Daemon& d, const std::string& id) {
  std::map<std::string, json> out;
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    out[j["id"].get<std::string>()] = full["metrics"];
  }
  return out;
}

}  // namespace

// The tiny campaign, its case R_b = 2 R_m, H = 8 R_m also writing frames for ParaView (the
// analysis reads the run and changes none of its numbers).
json tiny_with_frames() {
  json spec = tiny_campaign("same");
  spec["analysis"] = {{"frames", {{"interval", 0.05}}}, {"cases", {{{"boulder_radius_rm", 2}, {"thickness_rm", 8}}}}};
  return spec;
}

TEST_F(Slurm, TinyCampaignGivesTheLocalBackendsResults) {
  std::map<std::string, json> local;
  json lj;  // a job of the local backend
  {
    Daemon d(fresh("slurm-local"));
    const std::string id = submit(d, tiny_with_frames());
    EXPECT_EQ(d.wait_completed(id)["state"], "completed");
    local = metrics_by_job(d, id);
    lj = d.get("/v1/jobs/" + local.begin()->first).doc();
  }
  const fs::path data = fresh("slurm-tiny");
  Daemon d(data, slurm_flags(data));
  // The dry run shares the work over what the cluster runs at once: its node's CPUs.
  const std::string conf = read_text(std::getenv("SLURM_CONF"));
  const std::size_t at = conf.find(" CPUs=");
  ASSERT_NE(at, std::string::npos) << conf;
  const json dry = d.post("/v1/campaigns?dry_run=true", tiny_with_frames().dump()).doc();
  EXPECT_EQ(dry["workers"], std::stoi(conf.substr(at + 6))) << dry.dump();
  const std::string id = submit(d, tiny_with_frames());
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 16);
  const std::map<std::string, json> slurm = metrics_by_job(d, id);
  ASSERT_EQ(slurm.size(), local.size());
  for (const auto& [job, m] : local) {
    ASSERT_TRUE(slurm.count(job)) << job;
    EXPECT_EQ(slurm.at(job), m) << job;  // the same engine on the same scene: the same numbers
  }
  // The analysed case's tasks wrote their frames under talusd's outputs directory (the tasks'
  // --outputs), served as a local job's are.
  int with_frames = 0;
  for (const auto& [job, m] : slurm) {
    const Reply r = d.get("/v1/jobs/" + job + "/frames");
    if (r.status == 404) continue;
    ++with_frames;
    ASSERT_EQ(r.status, 200) << r.body;
    const json fr = r.doc();
    ASSERT_GE(fr["frames"].size(), 2u) << r.body;
    const Reply file = d.get(fr["frames"][0]["href"].get<std::string>());
    EXPECT_EQ(file.status, 200);
    EXPECT_EQ(file.body.size(), fr["frames"][0]["bytes"].get<std::size_t>());
  }
  EXPECT_EQ(with_frames, 4);  // the case's 4 locations
  // The scheduler's gauges replace the worker slots in /metrics; nothing is left in flight.
  const std::string prom = d.get("/metrics").body;
  EXPECT_NE(prom.find("talus_scheduler_tasks{state=\"running\"} 0\n"), std::string::npos) << prom;
  EXPECT_NE(prom.find("talus_worker_events_total{event=\"done\"} 16\n"), std::string::npos) << prom;
  EXPECT_EQ(prom.find("talus_workers{"), std::string::npos) << prom;
  // The 2 samples (one per thickness) were each prepared by a job of its own first.
  EXPECT_NE(d.log().find("prepared by job"), std::string::npos) << d.log_tail();
  // Each job ran as a Slurm task, named in its history, on the cluster's one node; once squeue
  // shows the tasks ended, their state is Slurm's COMPLETED (it lists an ended task for minutes).
  const std::size_t name_at = conf.find("NodeName=");
  ASSERT_NE(name_at, std::string::npos) << conf;
  const std::string node = conf.substr(name_at + 9, conf.find_first_of(" \n", name_at) - name_at - 9);
  json j;
  EXPECT_TRUE(wait_until([&] {
    const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
    for (const json& row : jobs["jobs"])
      if (row["slurm"].is_null() || row["slurm"]["state"] != "COMPLETED") return false;
    return true;
  }, kCompleteDeadline)) << d.get("/v1/campaigns/" + id + "/jobs").body;
  j = d.get("/v1/jobs/" + local.begin()->first).doc();
  EXPECT_EQ(j["backend"], "slurm") << j.dump();
  EXPECT_EQ(j["slurm"]["node"], node) << j.dump();
  EXPECT_EQ(j["slurm"]["id"], j["slurm"]["job_id"].get<std::string>() + "_" + std::to_string(j["slurm"]["task"].get<int>()));
  EXPECT_LE(j["slurm"]["submitted_at"].get<double>(), j["slurm"]["seen_at"].get<double>()) << j.dump();
  ASSERT_EQ(j["history"].size(), 1u) << j.dump();
  // (" on <node>" follows once squeue saw it running: a task of milliseconds may end unseen)
  EXPECT_EQ(j["history"][0]["worker"].get<std::string>().rfind("slurm " + j["slurm"]["id"].get<std::string>(), 0), 0u)
      << j.dump();
  EXPECT_EQ(j["history"][0]["slurm"], j["slurm"]) << j.dump();
  // The local backend's jobs name theirs, and no Slurm task.
  EXPECT_EQ(lj["backend"], "local") << lj.dump();
  EXPECT_TRUE(lj["slurm"].is_null()) << lj.dump();
  EXPECT_EQ(lj["history"][0]["backend"], "local") << lj.dump();
}

TEST_F(Slurm, KilledDaemonReadoptsItsTasksWithOneResultPerJob) {
  const fs::path data = fresh("slurm-readopt");
  auto d = std::make_unique<Daemon>(data, slurm_flags(data));
  const std::string id = submit(*d, slow_campaign("readopt", 2, 4.0));
  // Killed once its tasks run in Slurm (a kill between a claim and its sbatch is the requeue of
  // Store::recover, tested with the local backend).
  ASSERT_TRUE(wait_until([&] { return squeue().find("RUNNING") != std::string::npos; }, kCompleteDeadline))
      << squeue() << d->log_tail();
  EXPECT_TRUE(WIFSIGNALED(d->stop(SIGKILL)));
  d->keep_data();
  d = std::make_unique<Daemon>(data, slurm_flags(data));
  // (logged by the backend's start, just after the port file the harness waits for)
  EXPECT_TRUE(wait_until([&] { return d->log().find("re-adopted") != std::string::npos; }, kStartDeadline))
      << d->log_tail();
  const json c = d->wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d->log_tail();
  EXPECT_EQ(c["progress"]["done"], 4);
  const json jobs = d->get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d->get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(outcomes(full, "done"), 1) << full["history"].dump();
    EXPECT_EQ(outcomes(full, "interrupted"), 0) << full["history"].dump();  // adopted, not requeued
  }
}

TEST_F(Slurm, CancelScancelsTheCampaignsTasks) {
  const fs::path data = fresh("slurm-cancel");
  Daemon d(data, slurm_flags(data));
  // 100 s simulated (the schema's most; no early stop): tens of seconds of wall per job.
  const std::string id = submit(d, slow_campaign("cancel", 4, 100.0));
  ASSERT_TRUE(wait_until([&] { return squeue().find("RUNNING") != std::string::npos; }, kCompleteDeadline))
      << squeue() << d.log_tail();
  const Reply r = d.post("/v1/campaigns/" + id + "/cancel", "");
  EXPECT_EQ(r.status, 200) << r.body;
  // Every task leaves Slurm, and every job ends cancelled.
  EXPECT_TRUE(wait_until([&] { return squeue().find("talus-") == std::string::npos; }, kCompleteDeadline)) << squeue();
  EXPECT_TRUE(wait_until([&] {
    const json c = d.campaign(id);
    return c["progress"]["running"] == 0 && c["progress"]["queued"] == 0;
  }, kCompleteDeadline)) << d.campaign(id).dump() << d.log_tail();
  const json c = d.campaign(id);
  EXPECT_EQ(c["state"], "cancelled");
  // A task that ended before the scancel keeps its result (nothing computed is lost); on a
  // loaded machine one may (seen once in a Release build beside the whole suite: 10.8 s per job
  // at 60 s simulated), at most those running when the cancel came (the node's two cores).
  EXPECT_EQ(c["progress"]["cancelled"].get<int>() + c["progress"]["done"].get<int>(), 8) << c.dump();
  EXPECT_GE(c["progress"]["cancelled"].get<int>(), 6) << c.dump();
  EXPECT_NE(d.log().find("scancel of"), std::string::npos);
}

TEST_F(Slurm, TaskKilledOnItsNodeOrScancelledElsewhereIsRetried) {
  const fs::path data = fresh("slurm-retry");
  Daemon d(data, slurm_flags(data));
  const std::string id = submit(d, slow_campaign("retry", 1, 20.0));
  // The engine of one running task dies (as on a failed node), and the other task is scancelled
  // by someone else than talusd.
  const std::string engine = running_engine(data);
  ASSERT_FALSE(engine.empty()) << squeue() << d.log_tail();
  run("kill -9 " + engine);
  std::string other;
  ASSERT_TRUE(wait_until([&] {
    const std::string q = squeue();
    for (std::size_t at = q.find("|RUNNING|talus-"); at != std::string::npos; at = q.find("|RUNNING|talus-", at + 1)) {
      const std::size_t start = q.rfind('\n', at) == std::string::npos ? 0 : q.rfind('\n', at) + 1;
      other = q.substr(start, at - start);
      return true;
    }
    return false;
  }, kCompleteDeadline)) << squeue();
  run("scancel " + other);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 2);
  int retried = 0;
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(outcomes(full, "done"), 1) << full["history"].dump();
    for (const json& h : full["history"])
      if (h["outcome"] == "retry") {
        ++retried;
        EXPECT_EQ(h["code"], "worker_crashed") << h.dump();
        EXPECT_NE(h["message"].get<std::string>().find("Slurm task"), std::string::npos) << h.dump();
      }
  }
  EXPECT_GE(retried, 1) << d.log_tail();
}

TEST_F(Slurm, TaskWithoutProgressIsScancelledAndRetried) {
  const fs::path data = fresh("slurm-hang");
  std::vector<std::string> flags = slurm_flags(data);
  flags.insert(flags.end(), {"--progress-timeout", "15"});  // the floor: 3 progress writes
  Daemon d(data, flags);
  const std::string id = submit(d, slow_campaign("hang", 1, 20.0));
  // One task's engine stops (SIGSTOP): Slurm still shows it RUNNING, its progress file stops.
  const std::string engine = running_engine(data);
  ASSERT_FALSE(engine.empty()) << squeue() << d.log_tail();
  run("kill -STOP " + engine);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 2);
  int hung = 0;
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(outcomes(full, "done"), 1) << full["history"].dump();
    // Each attempt ran seconds: squeue saw it running, on this machine's node.
    for (const json& h : full["history"])
      EXPECT_NE(h["worker"].get<std::string>().find(" on "), std::string::npos) << h.dump();
    for (const json& h : full["history"])
      if (h["outcome"] == "retry" && h["code"] == "timeout" &&
          h["message"].get<std::string>().find("no progress from Slurm task") != std::string::npos)
        ++hung;
  }
  EXPECT_EQ(hung, 1) << d.log_tail();
  EXPECT_NE(d.get("/metrics").body.find("talus_worker_events_total{event=\"hung\"} 1\n"), std::string::npos);
}

TEST_F(Slurm, ANewSampleIsPreparedOnceBeforeItsTasks) {
  const fs::path data = fresh("slurm-prepare");
  Daemon d(data, slurm_flags(data));
  json spec = slow_campaign("prepare", 4, 0.5);
  spec["medium"]["seed"] = 100000 + ::getpid();  // a bed no earlier run has cached
  spec["grid"]["boulder_radius_rm"] = {1};
  const std::string id = submit(d, spec);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 4);
  EXPECT_NE(d.log().find("prepared by job"), std::string::npos) << d.log_tail();
  // The tasks, two at a time on the node, all found the bed in the cache: its preparation job
  // deposited it, once, before any of them started.
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  for (const json& j : jobs["jobs"]) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(full["run"]["sample"]["reused"], true) << full["run"].dump();
  }
}

TEST_F(Slurm, ATimedOutTaskIsRetriedOnceAtTwiceTheLimit) {
  const fs::path data = fresh("slurm-timeout");
  std::vector<std::string> flags = slurm_flags(data);
  // Slurm's smallest limit, one minute; no hang rule before it.
  flags.insert(flags.end(), {"--time-limit", "1", "--progress-timeout", "3600"});
  Daemon d(data, flags);
  json spec = slow_campaign("timeout", 1, 20.0);
  spec["grid"]["boulder_radius_rm"] = {1};
  const std::string id = submit(d, spec);
  // Each attempt's engine is stopped (SIGSTOP), so that only the time limit ends it, whatever
  // the machine's speed: once at 1 minute, then, retried at twice the limit, at 2.
  const std::string first = running_engine(data);
  ASSERT_FALSE(first.empty()) << squeue() << d.log_tail();
  run("kill -STOP " + first);
  std::string limits;
  ASSERT_TRUE(wait_until([&] {
    limits = run("scontrol show job 2>/dev/null | grep -o 'TimeLimit=[0-9:]*' | sort -u | tr '\n' ' '");
    return limits.find("TimeLimit=00:02:00") != std::string::npos;
  }, kCompleteDeadline)) << limits << squeue() << d.log_tail();
  std::string second;
  ASSERT_TRUE(wait_until([&] {
    second = running_engine(data);
    return !second.empty() && second != first;
  }, kCompleteDeadline)) << squeue() << d.log_tail();
  run("kill -STOP " + second);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << c.dump() << d.log_tail();
  EXPECT_EQ(c["progress"]["failed"], 1) << c.dump();
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  ASSERT_EQ(jobs["jobs"].size(), 1u);
  const json full = d.get("/v1/jobs/" + jobs["jobs"][0]["id"].get<std::string>()).doc();
  ASSERT_EQ(full["history"].size(), 2u) << full["history"].dump();  // once at 1 min, once at 2, no more
  for (const json& h : full["history"]) {
    EXPECT_EQ(h["code"], "timeout") << h.dump();
    EXPECT_NE(h["message"].get<std::string>().find("TIMEOUT"), std::string::npos) << h.dump();
    EXPECT_EQ(h["slurm"]["state"], "TIMEOUT") << h.dump();  // the attempt's task, as Slurm ended it
  }
  EXPECT_EQ(full["history"][0]["outcome"], "retry");
  EXPECT_EQ(full["history"][1]["outcome"], "failed");
}
