// The cost model on a real talusd (orchestrator/cost_model.h): POST /v1/campaigns?dry_run=true
// validates like a submit and stores nothing; on an empty store it answers from its priors,
// which the engine's own runs then bear out (the time step, the grain count); calibrated on one
// small finished 2D campaign it predicts the particle-steps of another, of another size, that is
// then run; and while a campaign runs its rate is never 0 and its ETA comes from the model.
// Every figure compared is deterministic (the engine is, early stop included): no wall clock.
#include <cmath>

#include "daemon_harness.h"

using namespace talus::test;

namespace {

Reply dry_run(const Daemon& d, const json& spec) { return d.post("/v1/campaigns?dry_run=true", spec.dump()); }

// The campaign the model is calibrated on: the harness's tiny one (2 x 2 cases, 4 locations, a
// 4 m bed, 0.1 s with early stop).
json calibration_campaign() { return tiny_campaign("calibration"); }

// Another campaign on the same bed law, of another size: 4 radii (two of them new) x 2
// thicknesses (one new: a sample the store has not seen), 3 locations over a narrower area.
json held_out_campaign() {
  json s = tiny_campaign("held-out");
  s["grid"] = {{"boulder_radius_rm", {1, 1.5, 2, 3}}, {"thickness_rm", {8, 12}}};
  s["locations"] = {{"area", 0.8}, {"per_side", 3}};
  return s;
}

// Sum over the campaign's done jobs of run.grains x run.steps (GET /v1/jobs/{id}: the engine's
// own counts).
double actual_particle_steps(const Daemon& d, const std::string& id) {
  double sum = 0;
  const json jobs = d.get("/v1/campaigns/" + id + "/jobs").doc();
  EXPECT_FALSE(jobs["jobs"].empty());
  for (const json& j : jobs["jobs"]) {
    const json full = d.get("/v1/jobs/" + j["id"].get<std::string>()).doc();
    EXPECT_EQ(full["state"], "done") << full.dump();
    sum += full["run"]["grains"].get<double>() * full["run"]["steps"].get<double>();
  }
  return sum;
}

}  // namespace

TEST(CostModel, DryRunValidatesLikeASubmitAndStoresNothing) {
  Daemon d(fresh("cost-dry"));
  const std::string before = d.get("/v1/campaigns").body;

  const Reply r = dry_run(d, calibration_campaign());
  ASSERT_EQ(r.status, 200) << r.body;
  const json p = r.doc();
  EXPECT_EQ(p["dry_run"], true);
  EXPECT_EQ(p["jobs"], 16);
  EXPECT_EQ(p["workers"], 2);  // the harness's talusd
  EXPECT_EQ(p["per_case"].size(), 4u);
  double cases_sum = 0;
  for (const json& c : p["per_case"]) {
    EXPECT_EQ(c["jobs"], 4);
    EXPECT_GT(c["particle_steps"].get<double>(), 0);
    cases_sum += c["particle_steps"].get<double>();
  }
  EXPECT_NEAR(p["total"]["particle_steps"].get<double>(), cases_sum, 1e-9 * cases_sum);
  EXPECT_GT(p["total"]["core_hours"].get<double>(), 0);
  EXPECT_GT(p["total"]["wall_seconds"].get<double>(), 0);
  // Nothing stored: the list is unchanged, and the same spec then submits as new.
  EXPECT_EQ(d.get("/v1/campaigns").body, before);
  EXPECT_EQ(d.stop(SIGTERM), 0);
  d.start();
  EXPECT_EQ(d.get("/v1/campaigns").body, before);
  const Reply sub = d.post("/v1/campaigns", calibration_campaign().dump());
  EXPECT_EQ(sub.status, 201) << sub.body;
  EXPECT_EQ(sub.doc()["created"], true);

  // A bad spec: the very 422 of a submit, every pointer and reason.
  json bad = calibration_campaign();
  bad["grid"]["thickness_rm"] = {8, 0.5};   // thinner than a grain
  bad["locations"]["area"] = 3.9;           // the boulder against a wall
  bad["criteria"]["p_cri"] = 7;             // out of range (schema)
  const Reply dry_bad = dry_run(d, bad), submit_bad = d.post("/v1/campaigns", bad.dump());
  EXPECT_EQ(dry_bad.status, 422) << dry_bad.body;
  EXPECT_EQ(submit_bad.status, 422);
  EXPECT_EQ(dry_bad.doc()["error"], submit_bad.doc()["error"]);
  EXPECT_FALSE(dry_bad.doc()["error"]["details"]["violations"].empty());
  bad["criteria"]["p_cri"] = 0.6;  // the semantic checks alone (the schema accepts it now)
  const Reply dry_semantic = dry_run(d, bad), submit_semantic = d.post("/v1/campaigns", bad.dump());
  EXPECT_EQ(dry_semantic.status, 422) << dry_semantic.body;
  EXPECT_EQ(dry_semantic.doc()["error"], submit_semantic.doc()["error"]);
  std::set<std::string> pointers;
  const json violations = dry_semantic.doc()["error"]["details"]["violations"];
  for (const json& v : violations) pointers.insert(v["pointer"].get<std::string>());
  EXPECT_TRUE(pointers.count("/grid/thickness_rm/1")) << dry_semantic.body;
  EXPECT_TRUE(pointers.count("/locations/area")) << dry_semantic.body;
  // The parameter itself is checked like any other.
  EXPECT_EQ(d.post("/v1/campaigns?dry_run=maybe", calibration_campaign().dump()).status, 400);
  // ?slots=N prices the jobs N at a time: one slot runs them one after the other (the sum of the
  // jobs' walls and of the samples' depositions), a thousand all at once (the longest of them).
  // (Each reply against its own per-case figures: the submitted campaign's jobs run meanwhile and
  // recalibrate the model.)
  auto sum_and_longest = [](const json& reply) {
    double sum = 0, longest = 0;
    for (const json& c : reply["per_case"]) {
      sum += c["jobs"].get<double>() * c["job_wall_seconds"].get<double>();
      longest = std::max(longest, c["job_wall_seconds"].get<double>());
    }
    for (const json& s : reply["total"]["depositions"]["samples"]) {
      sum += s["slot_seconds"].get<double>();
      longest = std::max(longest, s["slot_seconds"].get<double>());
    }
    return std::make_pair(sum, longest);
  };
  const json one = d.post("/v1/campaigns?dry_run=true&slots=1", calibration_campaign().dump()).doc();
  const json many = d.post("/v1/campaigns?dry_run=true&slots=1000", calibration_campaign().dump()).doc();
  EXPECT_EQ(one["workers"], 1);
  const double sum = sum_and_longest(one).first, longest = sum_and_longest(many).second;
  EXPECT_NEAR(one["total"]["wall_seconds"].get<double>(), sum, 1e-9 * sum) << one.dump();
  EXPECT_NEAR(many["total"]["wall_seconds"].get<double>(), longest, 1e-9 * longest) << many.dump();
  const Reply half = d.post("/v1/campaigns?dry_run=true&slots=2.5", calibration_campaign().dump());
  EXPECT_EQ(half.status, 400) << half.body;
  EXPECT_NE(half.body.find("whole number"), std::string::npos) << half.body;
  EXPECT_EQ(d.post("/v1/campaigns?dry_run=true&slots=0", calibration_campaign().dump()).status, 400);
  EXPECT_EQ(d.get("/v1/campaigns").doc()["campaigns"].size(), 1u);
}

TEST(CostModel, PriorsOnAnEmptyStoreAndWhatTheEngineThenMeasures) {
  Daemon d(fresh("cost-prior"));
  const json spec = calibration_campaign();
  const json p = dry_run(d, spec).doc();
  ASSERT_TRUE(p.is_object());
  EXPECT_EQ(p["model"]["source"], "prior");
  EXPECT_EQ(p["model"]["done_jobs"], 0);
  EXPECT_EQ(p["model"]["throughput"]["basis"], "prior");
  for (const json& c : p["per_case"]) {
    for (const char* factor : {"grains", "dt", "fraction", "throughput", "overhead"})
      EXPECT_EQ(c["basis"][factor], "prior") << factor;
    // The 2D prior (early stop on), not the 3D one: the runs of a bundled 2D campaign.
    EXPECT_EQ(c["fraction"], p["model"]["priors"]["fraction"]["2d"]);
    EXPECT_LT(c["fraction"].get<double>(), 1.0);
  }
  EXPECT_EQ(p["total"]["depositions"]["samples"].size(), 2u);  // H 8 and 10 R_m: two beds to deposit

  // Run it: the engine's step and grain count against the priors. MODEL.md 3's step on the radius
  // law's smallest grain is a lower bound of the engine's (which takes its sample's actual
  // smallest grain) and close to it; the grain estimate (a solid fraction of 0.8) is within a
  // few per cent of a deposited 2D layer.
  const std::string id = submit(d, spec);
  ASSERT_EQ(d.wait_completed(id)["state"], "completed");
  for (const json& c : p["per_case"]) {
    const std::string job = id + "-" + std::to_string(c["case"].get<int>()) + "-0";
    const json run = d.get("/v1/jobs/" + job).doc()["run"];
    const double dt = run["dt"], prior_dt = c["dt"];
    EXPECT_LE(prior_dt, dt * (1 + 1e-12)) << job;
    EXPECT_GT(prior_dt, 0.97 * dt) << job;
    EXPECT_NEAR(c["grains"].get<double>(), run["grains"].get<double>(), 0.1 * run["grains"].get<double>()) << job;
  }
  // Now calibrated on the store: its 16 runs; both beds are deposited.
  const json q = dry_run(d, spec).doc();
  EXPECT_EQ(q["model"]["source"], "store");
  EXPECT_EQ(q["model"]["done_jobs"], 16);
  EXPECT_TRUE(q["total"]["depositions"]["samples"].empty()) << q["total"].dump();
}

// On the automatic domain the grain prior is the engine's first box, not the whole bed: a 2 R_m
// boulder at the centre of a 30 m 2D bed runs in a box of a few metres (README "Automatic
// domain": 7.6 m), and the dry run on an empty store prices the grains the engine then steps.
// (Off the centre of this bed the first box fails the lateral check and grows: the prior is the
// first box's, the done runs then tell the rest.)
TEST(CostModel, AutoDomainPricesTheGrainsOfTheEnginesFirstBox) {
  Daemon d(fresh("cost-auto-domain"));
  json spec = tiny_campaign("auto-domain");
  spec["medium"] = {{"length", 30}, {"seed", 1}};
  spec["grid"] = {{"boulder_radius_rm", {2}}, {"thickness_rm", {10}}};
  spec["locations"] = {{"area", 0.5}, {"per_side", 1}};  // the centre
  // The whole impact (0.3 s, no early stop), so that the run measures the T_imp and t_a of its
  // lateral check.
  spec["run"] = {{"duration", 0.3}, {"series_interval", 5e-4}};
  spec.erase("criteria");
  spec["fidelity"] = {{"domain", "auto"}, {"early_stop", false}};
  json whole = spec;
  whole["fidelity"]["domain"] = "fixed";
  const json p = dry_run(d, spec).doc(), w = dry_run(d, whole).doc();
  ASSERT_TRUE(p.contains("per_case") && w.contains("per_case")) << p.dump() << w.dump();
  const double prior = p["per_case"][0]["grains"], bed = w["per_case"][0]["grains"];
  EXPECT_EQ(p["per_case"][0]["basis"]["grains"], "prior");
  EXPECT_LT(prior, 0.5 * bed);
  EXPECT_EQ(p["total"]["depositions"], w["total"]["depositions"]);  // the whole bed is deposited either way

  const std::string id = submit(d, spec);
  ASSERT_EQ(d.wait_completed(id)["state"], "completed") << d.log_tail();
  const json job = d.get("/v1/jobs/" + id + "-0-0").doc();
  const json& run = job["run"];
  EXPECT_EQ(run["auto_domain"], true);
  ASSERT_EQ(run["domain_attempts"], 1) << job["metrics"].dump();  // the first box passed the lateral check
  const double grains = run["grains"];
  EXPECT_NEAR(prior, grains, 0.15 * grains) << run.dump();
  std::printf("[ auto domain ] prior %.0f grains (bed %.0f), the engine's first box %.0f\n", prior, bed, grains);
}

TEST(CostModel, PredictsTheParticleStepsOfAHeldOutCampaign) {
  Daemon d(fresh("cost-held-out"));
  const std::string calibration = submit(d, calibration_campaign());
  ASSERT_EQ(d.wait_completed(calibration)["state"], "completed");

  const json spec = held_out_campaign();
  const json p = dry_run(d, spec).doc();
  ASSERT_TRUE(p.is_object());
  EXPECT_EQ(p["model"]["source"], "store");
  EXPECT_EQ(p["model"]["done_jobs"], 16);
  EXPECT_EQ(p["jobs"], 24);
  std::set<std::string> grain_bases;
  for (const json& c : p["per_case"]) {
    EXPECT_EQ(c["basis"]["fraction"], "store");  // the new campaign has no runs of its own
    EXPECT_EQ(c["basis"]["dt"], "store");        // the same law as the calibration's
    grain_bases.insert(c["basis"]["grains"]);
  }
  // H = 8 R_m is a sample the store knows, H = 12 R_m is not: estimated.
  EXPECT_EQ(grain_bases, (std::set<std::string>{"store", "prior"}));

  // While it runs: a rate whenever a job runs, an ETA from the model whenever one is left.
  const std::string id = submit(d, spec);
  json c;
  for (;;) {
    c = d.campaign(id);
    ASSERT_TRUE(c.is_object());
    if (c["progress"]["running"].get<int>() > 0) {
      EXPECT_GT(c["rate"]["particle_steps_per_s"].get<double>(), 0) << c.dump();
    }
    if (c["state"] != "queued" && c["state"] != "running") break;
    EXPECT_TRUE(c["eta_seconds"].is_number()) << c.dump();
    EXPECT_EQ(c["eta_model"]["source"], "store");
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(c["state"], "completed") << d.log_tail();
  EXPECT_EQ(c["eta_seconds"], 0.0);

  const double predicted = p["total"]["particle_steps"], actual = actual_particle_steps(d, id);
  EXPECT_NEAR(predicted, actual, 0.25 * actual) << "predicted " << predicted << ", actual " << actual;
  std::printf("[ held-out ] predicted %.4g particle-steps, actual %.4g (%+.1f %%)\n", predicted, actual,
              100 * (predicted / actual - 1));
}

// An adaptive campaign's dry run also says what it costs at best: every case stopped at the
// fewest locations its verdict can be significant at (49 planned, p_cri 0.6: 9 all bouncing, 5
// none; test_verdict_confidence.cpp's closed forms), so the lowest particle-steps are 5/49 of the total, each
// case's jobs costing alike in the model.
TEST(CostModel, AdaptiveDryRunGivesTheFewestLocationsBound) {
  Daemon d(fresh("cost-adaptive"));
  json spec = tiny_campaign("adaptive");
  spec["locations"] = {{"area", 1.0}, {"per_side", 49}, {"adaptive", true}};
  const Reply r = d.post("/v1/campaigns?dry_run=true", spec.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json dry = r.doc();
  EXPECT_EQ(dry["adaptive"]["fewest_locations_bounce"], 9);
  EXPECT_EQ(dry["adaptive"]["fewest_locations_no_bounce"], 5);
  EXPECT_NEAR(dry["adaptive"]["lowest"]["particle_steps"].get<double>(),
              dry["total"]["particle_steps"].get<double>() * 5 / 49, 1e-9 * dry["total"]["particle_steps"].get<double>());
  // And what it is expected to cost before any result: between the two, at the expected locations
  // (common::expected_locations from none done; AdaptiveWalk tests check it by simulation).
  const double expected = dry["adaptive"]["expected_locations"].get<double>();
  EXPECT_GT(expected, 9);
  EXPECT_LT(expected, 49);
  EXPECT_NEAR(dry["adaptive"]["expected"]["particle_steps"].get<double>(),
              dry["total"]["particle_steps"].get<double>() * expected / 49,
              1e-9 * dry["total"]["particle_steps"].get<double>());
  // With a mean_tolerance the stop also waits on the forces: each case is expected to run at
  // least as many, and more where its forces are expected to spread more (the smaller boulder).
  json tolerant = spec;
  tolerant["locations"]["mean_tolerance"] = 0.05;
  tolerant["grid"] = {{"boulder_radius_rm", {1, 4}}, {"thickness_rm", {8}}};
  tolerant["medium"]["length"] = 8;
  const json t = d.post("/v1/campaigns?dry_run=true", tolerant.dump()).doc();
  ASSERT_EQ(t["per_case"].size(), 2u) << t.dump();
  const double small = t["per_case"][0]["expected_locations"].get<double>();
  const double large = t["per_case"][1]["expected_locations"].get<double>();
  EXPECT_GE(large, expected);
  EXPECT_GT(small, large);
  EXPECT_LE(small, 49);
  EXPECT_NEAR(t["adaptive"]["expected_locations"].get<double>(), (small + large) / 2, 1e-9);
  spec["locations"]["adaptive"] = false;
  EXPECT_TRUE(d.post("/v1/campaigns?dry_run=true", spec.dump()).doc()["adaptive"].is_null());
}
