// Automatic fidelity through talusd (README "Automatic fidelity"): a tiny 2D campaign in mode
// auto runs its pilot studies with the real engine, then its jobs at the choice; the choice and
// its evidence are served and agree with the pilot studies' own reports; a daemon SIGKILLed
// while the pilot runs resumes it and chooses once.
#include "daemon_harness.h"

using namespace talus::test;

namespace {

// The tiny campaign with time_step_factor tuned over {0.2, 0.4} on 2 pilot locations (the
// domain has one candidate: the fixed box).
json auto_campaign(const std::string& name) {
  json spec = tiny_campaign(name);
  spec["fidelity"] = {{"mode", "auto"},
                      {"auto", {{"time_step_factor", {0.2, 0.4}}, {"domain", {"fixed"}}, {"locations", 2}}}};
  return spec;
}

// The chosen candidate's evidence in the answer of .../fidelity.
const json* chosen(const json& f) {
  for (const json& c : f["candidates"])
    if (c["id"] == f["candidate"]) return &c;
  return nullptr;
}

// Checks a finished auto campaign: its jobs ran at the choice, the evidence is the pilot studies'.
void check_chosen(const Daemon& d, const std::string& id) {
  const json f = d.get("/v1/campaigns/" + id + "/fidelity").doc();
  ASSERT_EQ(f["state"], "chosen") << f.dump(1);
  const double factor = f["settings"]["time_step_factor"].get<double>();
  EXPECT_TRUE(factor == 0.2 || factor == 0.4) << f.dump(1);
  EXPECT_EQ(f["settings"]["domain"], "fixed");
  const json* c = chosen(f);
  ASSERT_TRUE(c) << f.dump(1);
  EXPECT_TRUE((*c)["accepted"].get<bool>());
  EXPECT_LE((*c)["cost_ratio"].get<double>(), 1.0);  // never dearer than the reference
  ASSERT_EQ(f["pilot_cases"].size(), 4u);
  ASSERT_EQ((*c)["cases"].size(), 4u);
  for (const json& pc : (*c)["cases"]) {
    EXPECT_LE(pc["max_f_boul_error"].get<double>(), f["tolerance"].get<double>());
    EXPECT_EQ(pc["verdicts_agree"], true);
    // The same error as the pilot study's own report of that variant.
    const json report = d.get("/v1/studies/" + pc["study"].get<std::string>() + "/variants").doc();
    bool found = false;
    for (const json& v : report["variants"])
      if (v["id"] == f["candidate"]) {
        found = true;
        EXPECT_EQ(v["errors"]["max_f_boul"]["of_mean"], pc["max_f_boul_error"]);
      }
    EXPECT_TRUE(found);
  }
  // Every job ran at the chosen knobs.
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc()["jobs"];
  ASSERT_EQ(jobs.size(), 16u);
  for (const json& j : jobs) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(full["state"], "done") << full.dump();
    EXPECT_EQ(full["scene"]["fidelity"]["time_step_factor"], factor);
  }
  const json row = d.campaign(id);
  EXPECT_EQ(row["fidelity"]["state"], "chosen");
  EXPECT_EQ(row["fidelity"]["settings"]["time_step_factor"], factor);
}

}  // namespace

TEST(DaemonPilot, AutoCampaignRunsItsPilotThenItsJobsAtTheChoice) {
  Daemon d(fresh("pilot"));
  const json spec = auto_campaign("pilot");
  // The dry run names the pilot and prices the jobs at its reference.
  const Reply dry = d.post("/v1/campaigns?dry_run=true", spec.dump());
  ASSERT_EQ(dry.status, 200) << dry.body;
  EXPECT_EQ(dry.doc()["fidelity"]["tuned"], json({"time_step_factor"}));
  EXPECT_EQ(dry.doc()["fidelity"]["pilot"]["cases"].size(), 4u);
  EXPECT_GT(dry.doc()["fidelity"]["pilot"]["runs"].get<double>(), 0);

  const Reply sub = d.post("/v1/campaigns", spec.dump());
  ASSERT_EQ(sub.status, 201) << sub.body;
  const std::string id = sub.doc()["id"];
  EXPECT_EQ(sub.doc()["state"], "piloting");
  EXPECT_EQ(sub.doc()["jobs"], 0);
  // No job is planned yet: no fraction done nor ETA (with the reason), the pilot's runs counted
  // instead, as many as the dry run said.
  const json progress = sub.doc()["progress"];
  EXPECT_TRUE(progress["fraction"].is_null()) << progress.dump();
  EXPECT_EQ(progress["pilot"]["total"].get<double>(), dry.doc()["fidelity"]["pilot"]["runs"].get<double>());
  EXPECT_TRUE(sub.doc()["eta_seconds"].is_null()) << sub.doc().dump();
  EXPECT_NE(sub.doc()["eta_reason"].get<std::string>().find("piloting"), std::string::npos);
  const json piloting = d.get("/v1/campaigns/" + id + "/fidelity").doc();
  EXPECT_EQ(piloting["mode"], "auto");
  ASSERT_EQ(piloting["pilot"].size(), 4u) << piloting.dump(1);
  EXPECT_TRUE(piloting["settings"].is_null() || piloting["state"] == "chosen");
  EXPECT_EQ(d.get("/v1/campaigns?state=piloting").status, 200);

  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << d.log_tail();
  EXPECT_EQ(c["progress"]["fraction"], 1.0);
  EXPECT_FALSE(c["progress"].contains("pilot"));
  EXPECT_EQ(c["eta_seconds"], 0.0);
  EXPECT_TRUE(c["eta_reason"].is_null());
  check_chosen(d, id);

  // A campaign at fixed fidelity says so.
  const json fixed = d.get("/v1/campaigns/" + submit(d, tiny_campaign("fixed")) + "/fidelity").doc();
  EXPECT_EQ(fixed["mode"], "fixed");
  EXPECT_EQ(fixed["state"], "fixed");
  EXPECT_EQ(fixed["settings"]["time_step_factor"], 0.2);
  // A bad pilot is a 422 naming the field.
  json bad = auto_campaign("bad");
  bad["fidelity"]["auto"]["locations"] = 9;
  const Reply r = d.post("/v1/campaigns", bad.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.body.find("/fidelity/auto/locations"), std::string::npos) << r.body;
}

TEST(DaemonPilot, KilledWhilePilotingResumesAndChoosesOnce) {
  const fs::path data = fresh("pilotkill");
  std::string id;
  {
    Daemon d(data);
    d.keep_data();
    id = submit(d, auto_campaign("pilotkill"));
    // Some pilot runs done, the campaign still piloting.
    ASSERT_TRUE(wait_until(
        [&] {
          const json f = d.get("/v1/campaigns/" + id + "/fidelity").doc();
          int done = 0;
          for (const json& p : f["pilot"]) done += p["progress"]["done"].get<int>();
          return done > 0 || f["state"] == "chosen";
        },
        kCompleteDeadline));
    d.stop(SIGKILL);
  }
  Daemon d(data);
  const json c = d.wait_completed(id);
  EXPECT_EQ(c["state"], "completed") << d.log_tail();
  EXPECT_EQ(c["progress"]["done"], 16);
  check_chosen(d, id);
}
