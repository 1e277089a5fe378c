// talusd under failure: SIGKILL of the daemon mid-campaign and restart with exactly one result
// per job; SIGKILL and SIGSTOP of a worker mid-job (retried); an unstable run (failed at once with
// its reason); cancellation of a running campaign.
#include "daemon_harness.h"

using namespace talus::test;

TEST(Daemon, KilledDaemonResumesWithOneResultPerJob) {
  const fs::path data = fresh("recover");
  auto d = std::make_unique<Daemon>(data);
  const std::string id = submit(*d, slow_campaign("recover", 4, 8.0));
  ASSERT_EQ(id, "c1");
  // Kill it with SIGKILL while jobs run and some are done.
  ASSERT_TRUE(wait_until([&] {
    const json c = d->campaign(id);
    return c["progress"]["done"].get<int>() >= 2 && c["progress"]["running"].get<int>() >= 1;
  }, kCompleteDeadline)) << d->log_tail();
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
  }, kStartDeadline));

  d->keep_data();
  d = std::make_unique<Daemon>(data);
  EXPECT_NE(d->log().find("requeued"), std::string::npos);
  const json c = d->wait_completed(id);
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
    interrupted += outcomes(full, "interrupted");
    EXPECT_EQ(outcomes(full, "done"), 1) << full["history"].dump();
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
  const auto [pid, job] = busy_worker(d, kCompleteDeadline);
  ASSERT_GT(pid, 0) << d.log_tail();
  ASSERT_EQ(::kill(pid, SIGKILL), 0);  // mid-job: the worker reported the impact phase
  const json c = d.wait_completed(id);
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

// A stopped worker is hung: killed, counted, its attempt retried. Under load a retry can itself
// exceed the (short) test timeout, which is the same rule applied again, so the test checks the
// rule's accounting (every timeout in the histories is one `hung` event, each followed by a retry)
// rather than an exact number of attempts.
TEST(Daemon, HungWorkerIsKilledAndItsJobRetried) {
  Daemon d(fresh("hang"), {"--progress-timeout", "5"});
  const std::string id = submit(d, slow_campaign("hang", 1, 20.0));
  const auto [pid, job] = busy_worker(d, kCompleteDeadline);
  ASSERT_GT(pid, 0) << d.log_tail();
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);  // no more progress lines
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["progress"]["done"], 2) << c.dump() << d.log_tail();
  const json j = d.get("/v1/jobs/" + job).doc();
  EXPECT_EQ(j["state"], "done");
  ASSERT_GE(j["history"].size(), 2u) << j.dump();
  EXPECT_EQ(j["history"][0]["code"], "timeout") << j.dump();
  EXPECT_EQ(j["attempts"].get<int>(), outcomes(j, "retry") + 1) << j.dump();
  int timeouts = 0;
  const json rows = d.get("/v1/campaigns/" + id + "/jobs").doc();  // (named: see above)
  for (const json& row : rows["jobs"]) {
    const json full = d.get("/v1/jobs/" + row["id"].get<std::string>()).doc();
    for (const json& h : full["history"]) timeouts += h["code"] == "timeout";
  }
  const std::string prom = d.get("/metrics").body;
  const std::string key = "talus_worker_events_total{event=\"hung\"} ";
  const auto at = prom.find(key);
  ASSERT_NE(at, std::string::npos) << prom;
  EXPECT_EQ(std::stoi(prom.substr(at + key.size())), timeouts) << prom;
  EXPECT_GE(timeouts, 1);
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
  EXPECT_EQ(diag["cases"][0]["outside_validity"]["jobs"], 0);  // a blow-up is no validity limit
  EXPECT_EQ(diag["complete"], true);  // nothing pending: failed, not still running
  const json loc = d.get("/v1/campaigns/" + id + "/cases/0/locations").doc();
  EXPECT_EQ(loc["locations"][0]["error"]["code"], "unstable");
}

TEST(Daemon, CancelStopsSchedulingAndEndsRunningJobs) {
  Daemon d(fresh("cancel"));
  const std::string id = submit(d, slow_campaign("cancel", 4, 60.0));
  const auto [pid, job] = busy_worker(d, kCompleteDeadline);
  ASSERT_GT(pid, 0) << d.log_tail();
  const Reply r = d.post("/v1/campaigns/" + id + "/cancel", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.doc()["state"], "cancelled");
  EXPECT_FALSE(r.doc()["stopping"].empty());
  ASSERT_TRUE(wait_until([&] { return d.campaign(id)["progress"]["running"] == 0; }, kCompleteDeadline))
      << d.log_tail();
  const json c = d.campaign(id);
  EXPECT_EQ(c["state"], "cancelled");
  EXPECT_EQ(c["progress"]["cancelled"].get<int>() + c["progress"]["done"].get<int>(), 8);
  EXPECT_EQ(d.get("/v1/jobs/" + job).doc()["state"], "cancelled");
  EXPECT_EQ(d.get("/v1/jobs/" + job).doc()["error"]["code"], "cancelled");
  // The workers are free again and the process is the same one (no kill needed).
  ASSERT_TRUE(wait_until([&] {
    const json w = d.get("/v1/workers").doc();
    if (!w.is_object()) return false;
    for (const json& s : w["workers"])
      if (s["busy"] != false) return false;
    return true;
  }, kCompleteDeadline));
  bool same = false;
  const json workers = d.get("/v1/workers").doc();
  for (const json& w : workers["workers"]) {
    EXPECT_EQ(w["busy"], false);
    same = same || (w["pid"].is_number() && w["pid"].get<pid_t>() == pid);
  }
  EXPECT_TRUE(same);
  EXPECT_EQ(d.post("/v1/campaigns/c99/cancel", "").status, 404);
}


// The probe's full disk, as a store capped at 0.3 MiB (--max-store-mb: SQLite refuses to grow the
// file past it, as a full disk does): the store's failure is logged once, not at every claim;
// /healthz answers 503 and /metrics says the store cannot write, while reads still serve; the
// results workers computed meanwhile are held, not dropped nor charged to their jobs. Once space
// comes back (the next talusd without the cap), every accepted campaign completes with one
// result per job.
TEST(Daemon, AFullStoreIsReportedOnceAndNothingIsLost) {
  const fs::path data = fresh("full");
  std::vector<std::string> accepted;
  {
    Daemon d(data, {"--max-store-mb", "0.3"});
    d.keep_data();
    for (int i = 0; i < 100; ++i) {
      const Reply r = d.post("/v1/campaigns", tiny_campaign("full-" + std::to_string(i)).dump());
      if (r.status == 503) {
        EXPECT_NE(r.body.find("database or disk is full"), std::string::npos) << r.body;
        break;
      }
      ASSERT_EQ(r.status, 201) << r.body;
      accepted.push_back(r.doc()["id"]);
    }
    ASSERT_LT(accepted.size(), 100u) << "the capped store never filled";
    ASSERT_FALSE(accepted.empty());
    const auto failures = [&] {
      const std::string m = d.get("/metrics").body;
      const std::size_t at = m.find("\ntalus_store_write_failures_total ");
      return at == std::string::npos ? 0 : std::stoi(m.substr(at + 34));
    };
    ASSERT_TRUE(wait_until([&] { return failures() >= 5; }, kCompleteDeadline)) << d.log_tail();
    const Reply h = d.get("/healthz");
    EXPECT_EQ(h.status, 503) << h.body;
    EXPECT_EQ(h.doc()["status"], "store_unwritable") << h.body;
    EXPECT_EQ(h.doc()["store"]["writable"], false);
    EXPECT_NE(d.get("/metrics").body.find("\ntalus_store_writable 0\n"), std::string::npos);
    EXPECT_EQ(d.get("/v1/campaigns").status, 200);  // reads still serve
    const std::string log = d.log();
    std::size_t lines = 0;
    for (std::size_t at = log.find("a write failed"); at != std::string::npos; at = log.find("a write failed", at + 1))
      ++lines;
    EXPECT_EQ(lines, 1u) << "logged at every failure, not once: " << d.log_tail();
  }
  Daemon d(data);
  int jobs = 0;
  for (const std::string& id : accepted) {
    const json c = d.wait_completed(id);
    EXPECT_EQ(c["state"], "completed") << c.dump();
    EXPECT_EQ(c["progress"]["done"], 16) << c.dump();
    jobs += 16;
  }
  EXPECT_EQ(d.get("/healthz").status, 200);
  const std::string m = d.get("/metrics").body;
  EXPECT_NE(m.find("\ntalus_results " + std::to_string(jobs) + "\n"), std::string::npos) << m;
  EXPECT_NE(m.find("\ntalus_store_writable 1\n"), std::string::npos);
}
