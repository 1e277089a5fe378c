// Fidelity studies through talusd: the bundled small 2D study submitted over HTTP, run by the
// ordinary workers, served as variants (JSON, CSV) and as the cost-error chart (SVG, JSON, CSV);
// identical scenes never run twice; 422 with the JSON pointer of each bad field; a study survives
// a SIGKILL of the daemon with one result per run.
#include "daemon_harness.h"

using namespace talus::test;

namespace {

json small_study() {
  std::ifstream f(fs::path(TALUS_SOURCE_DIR) / "schemas" / "examples" / "studies" / "study-2d-small.json");
  return json::parse(f);
}

// A study whose runs take a second or more (4 s of a 12 m bed, no early stop): 6 distinct runs.
json slow_study() {
  return {{"name", "slow"},
          {"base",
           {{"dimension", 2},
            {"medium", {{"length", 12}, {"seed", 3}}},
            {"boulder_radius_rm", 2},
            {"thickness_rm", 12},
            {"locations", {{"area", 2.0}, {"per_side", 3}}},
            {"run", {{"duration", 4.0}, {"series_interval", 0.01}}},
            {"fidelity", {{"early_stop", false}}}}},
          {"axes", {{"time_step_factor", {0.1, 0.2}}}}};
}

std::string submit_study(const Daemon& d, const json& spec, int expect = 201) {
  const Reply r = d.post("/v1/studies", spec.dump());
  EXPECT_EQ(r.status, expect) << r.body;
  return r.doc().value("id", "");
}

const json* variant(const json& report, const std::string& id) {
  for (const json& v : report["variants"])
    if (v["id"] == id) return &v;
  return nullptr;
}

// The pointers of a 422's violations.
std::set<std::string> pointers(const Reply& r) {
  std::set<std::string> out;
  const json d = r.doc();
  if (d.is_object() && d.contains("error"))
    for (const json& v : d["error"]["details"]["violations"]) out.insert(v["pointer"].get<std::string>());
  return out;
}

}  // namespace

TEST(DaemonStudy, SmallStudyRunsAsJobsAndIsServed) {
  Daemon d(fresh("study"));
  const json spec = small_study();
  const std::string id = submit_study(d, spec);
  ASSERT_EQ(id, "st1");
  const json s = d.wait_study(id);
  ASSERT_EQ(s["state"], "completed") << s.dump();
  const int runs = s["runs"]["total"];
  EXPECT_EQ(s["runs"]["done"].get<int>() + s["runs"]["failed"].get<int>(), runs);
  EXPECT_EQ(s["variants"], 11);
  // A study is not a campaign.
  EXPECT_EQ(d.get("/v1/campaigns/" + id).status, 400);  // not a campaign id
  EXPECT_TRUE(d.get("/v1/campaigns").doc()["campaigns"].empty());

  const json report = d.get("/v1/studies/" + id + "/variants").doc();
  ASSERT_EQ(report["variants"].size(), 11u) << report.dump();
  const json* ref = variant(report, "reference");
  ASSERT_TRUE(ref);
  EXPECT_EQ((*ref)["status"], "done");
  EXPECT_EQ((*ref)["errors"]["max_f_boul"]["mean"], 0.0);  // the reference against itself
  // Time-step factor 1 is past the leapfrog's stability for this bed: it fails, named.
  const json* past = variant(report, "time_step_factor=1");
  ASSERT_TRUE(past);
  EXPECT_EQ((*past)["status"], "failed");
  EXPECT_EQ((*past)["failure"]["code"], "unstable") << past->dump();
  // Each variant names the jobs of its scenes, and they are ordinary jobs.
  const std::string job = (*ref)["jobs"][0];
  const json j = d.get("/v1/jobs/" + job).doc();
  EXPECT_EQ(j["state"], "done") << j.dump();
  EXPECT_EQ(j["campaign"], id);
  // The stability boundary of the time-step axis lies between its last pass and first failure.
  const json full = d.get("/v1/studies/" + id).doc();
  const json& b = full["boundaries"]["time_step_factor"];
  EXPECT_LT(b["largest_passing"].get<double>(), b["smallest_failing"].get<double>()) << full.dump();
  EXPECT_EQ(b["smallest_failing"], 1.0);

  const Reply csv = d.get("/v1/studies/" + id + "/variants?format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 12) << csv.body;  // header + 11

  const Reply svg = d.get("/v1/studies/" + id + "/chart?format=svg&metric=impact_duration");
  EXPECT_EQ(svg.status, 200);
  EXPECT_NE(svg.content_type.find("image/svg+xml"), std::string::npos);
  EXPECT_NE(svg.body.find("<svg"), std::string::npos);
  EXPECT_NE(svg.body.find("unstable"), std::string::npos);  // the failed variant, named
  const json chart = d.get("/v1/studies/" + id + "/chart?format=json&metric=rebound_velocity&cost=wall").doc();
  EXPECT_EQ(chart["metric"], "rebound_velocity");
  EXPECT_EQ(chart["cost"], "wall");
  EXPECT_EQ(chart["failed"].size(), 1u) << chart.dump();
  EXPECT_FALSE(chart["front"].empty());
  EXPECT_EQ(d.get("/v1/studies/" + id + "/chart?metric=speed").status, 400);

  // The same study again is the same one; another over the same scenes runs nothing new.
  EXPECT_EQ(submit_study(d, spec, 200), id);
  json other = spec;
  other["max_variants"] = 40;
  const Reply r = d.post("/v1/studies", other.dump());
  ASSERT_EQ(r.status, 201) << r.body;
  const json o = r.doc();
  EXPECT_EQ(o["runs"]["reused"], s["runs"]["done"]) << o.dump();
  const json o_done = d.wait_study(o["id"]);
  EXPECT_EQ(o_done["runs"]["done"], s["runs"]["done"]);
  // Its failed runs (not reused: only done results are) ran again, to the same end.
  EXPECT_EQ(o_done["runs"]["failed"], s["runs"]["failed"]);
}

TEST(DaemonStudy, BadStudiesAre422WithPointers) {
  Daemon d(fresh("study-bad"));
  auto post = [&](const json& spec) { return d.post("/v1/studies", spec.dump()); };
  json unknown = small_study();
  unknown["axes"]["thread_count"] = {1, 2};
  json empty = small_study();
  empty["axes"]["time_step_factor"] = json::array();
  json range = small_study();
  range["axes"]["time_step_factor"] = {0.1, -0.2};
  json idle = small_study();
  idle["axes"]["series_interval"] = {0.001};  // the base's own value
  json many = small_study();
  many["design"] = "grid";
  many["max_variants"] = 5;
  const std::vector<std::pair<json, std::string>> cases = {{unknown, "/axes/thread_count"},
                                                           {empty, "/axes/time_step_factor"},
                                                           {range, "/axes/time_step_factor/1"},
                                                           {idle, "/axes/series_interval"},
                                                           {many, "/axes"}};
  for (const auto& [spec, pointer] : cases) {
    const Reply r = post(spec);
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_EQ(r.doc()["error"]["code"], "invalid_study") << r.body;
    EXPECT_TRUE(pointers(r).count(pointer)) << pointer << " not in " << r.body;
  }
  EXPECT_EQ(d.post("/v1/studies", "{").status, 400);
  EXPECT_EQ(d.post("/v1/studies", small_study().dump(), "text/plain").status, 415);
  EXPECT_EQ(d.get("/v1/studies/st9").status, 404);
  EXPECT_EQ(d.get("/v1/studies/c1").status, 400);
  EXPECT_TRUE(d.get("/v1/studies").doc()["studies"].empty());  // nothing was stored
}

TEST(DaemonStudy, KilledDaemonResumesAStudyWithOneResultPerRun) {
  const fs::path data = fresh("study-recover");
  auto d = std::make_unique<Daemon>(data);
  const std::string id = submit_study(*d, slow_study());
  ASSERT_EQ(id, "st1");
  ASSERT_TRUE(wait_until([&] {
    const json s = d->get("/v1/studies/" + id).doc();
    return s.is_object() && s["runs"]["done"].get<int>() >= 1 && s["runs"]["running"].get<int>() >= 1;
  }, kCompleteDeadline)) << d->log_tail();
  EXPECT_TRUE(WIFSIGNALED(d->stop(SIGKILL)));
  d->keep_data();
  d = std::make_unique<Daemon>(data);
  const json s = d->wait_study(id);
  ASSERT_EQ(s["state"], "completed") << s.dump();
  EXPECT_EQ(s["runs"]["done"], 6) << s.dump();
  const json report = d->get("/v1/studies/" + id + "/variants").doc();
  std::set<std::string> jobs;
  for (const json& v : report["variants"]) {
    EXPECT_EQ(v["status"], "done") << v.dump();
    for (const json& j : v["jobs"]) jobs.insert(j.get<std::string>());
  }
  EXPECT_EQ(jobs.size(), 6u);
  int interrupted = 0;
  for (const std::string& job : jobs) {
    const json full = d->get("/v1/jobs/" + job).doc();
    interrupted += outcomes(full, "interrupted");
    EXPECT_EQ(outcomes(full, "done"), 1) << full["history"].dump();
  }
  EXPECT_GE(interrupted, 1);
  const std::string prom = d->get("/metrics").body;
  EXPECT_NE(prom.find("talus_results 6\n"), std::string::npos) << prom;
}
