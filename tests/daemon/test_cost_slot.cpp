// What a job costs its worker slot besides the engine's run, and how the slots share the work
// (cost_model.h): a model calibrated on done runs made by a known law (an engine rate, an
// overhead per job, a deposition time per grain) gives that law back for a job it has not seen;
// each sample not yet deposited is paid for once; list scheduling never promises less than any
// schedule can do; a new case's fraction comes from the campaign's nearest case.
#include <gtest/gtest.h>

#include "campaign.h"
#include "common/grain_count.h"
#include "cost_model.h"
#include "pilot.h"

using nlohmann::json;
using namespace talus::orch;

namespace {

// The law the made-up runs follow.
constexpr double kRate = 5e6;          // the engine's particle-steps per second of run.wall
constexpr double kInJob = 0.01;        // [s] claim to result beyond run.wall
constexpr double kGap = 0.03;          // [s] result to the slot's next claim
constexpr double kPerGrain = 2e-3;     // [s] of deposition per grain of the sample

json spec() {
  return {{"name", "law"},
          {"dimension", 2},
          {"medium", {{"length", 12}}},
          {"grid", {{"boulder_radius_rm", {1, 4}}, {"thickness_rm", {10, 20}}}},
          {"locations", {{"area", 1.0}, {"per_side", 3}}}};
}

// A done run of case `c` of campaign "c1" with `grains` x `steps`, simulating `fraction` of the
// duration; deposited: it made its sample (whose whole box holds `sample_grains`).
DoneRun run_of(const Plan& plan, const CaseSpec& c, int k, double fraction, bool deposited, double gap = kGap,
               double rate = kRate) {
  const json& n = plan.normalized;
  DoneRun r;
  r.job = "c1-" + std::to_string(c.index) + "-" + std::to_string(k);
  r.campaign = "c1";
  r.sample = c.sample;
  r.case_index = c.index;
  json medium = n["medium"];
  medium["thickness_rm"] = c.thickness_rm;
  r.scene = {{"dimension", 2},
             {"medium", medium},
             {"boulder", {{"radius_rm", c.radius_rm}}},
             {"run", {{"duration", 3.0}}},
             {"fidelity", {{"early_stop", true}}}};
  const double grains = 300, steps = 1e4 * fraction, wall = grains * steps / rate;
  r.run = {{"simulated", 3.0 * fraction}, {"steps", steps}, {"grains", grains}, {"wall", wall},
           {"sample", {{"reused", !deposited}}}};
  const double rm = n["medium"]["mean_radius"];
  const double sample_grains = talus::common::estimated_grains(2, n["medium"]["length"], n["medium"]["width"],
                                                               c.thickness_rm * rm, rm, n["medium"]["radius_spread"]);
  r.occupancy = wall + kInJob + (deposited ? kPerGrain * sample_grains : 0.0);
  r.gap = gap;
  return r;
}

}  // namespace

TEST(CostSlot, AModelCalibratedOnAKnownLawGivesItBack) {
  const Plan plan = plan_campaign(spec(), {});
  ASSERT_EQ(plan.cases.size(), 4u);
  const CaseSpec& small = plan.cases[0];  // R_b 1, H 10
  // Case 0 deposited its sample and ran twice more; a gap of kIdleGap or more (the slot waited for
  // work) is no overhead.
  const CostModel model({run_of(plan, small, 0, 0.1, true), run_of(plan, small, 1, 0.1, false),
                         run_of(plan, small, 2, 0.1, false, kIdleGap + 5)});
  // The engine's rate and the slot's overhead: the law's, whatever the deposition and the idle gap.
  EXPECT_NEAR(model.throughput("c1", plan.normalized).value, kRate, 1e-9 * kRate);
  EXPECT_EQ(model.throughput("c1", plan.normalized).basis, Basis::campaign_jobs);
  const double overhead = (2 * kInJob + kGap) / 2;  // the idle gap counts 0
  EXPECT_NEAR(model.overhead("c1").value, overhead, 1e-12);
  EXPECT_NEAR(model.overhead("").value, overhead, 1e-12);
  EXPECT_EQ(model.overhead("").basis, Basis::store_jobs);
  // A job of the case: its particle-steps at the engine's rate plus the overhead.
  const JobCost j = model.job(plan.normalized, small, "c1");
  EXPECT_NEAR(j.wall, j.particle_steps / kRate + overhead, 1e-12);
  // The deposition of another sample: the law's seconds per grain times its grains (the in-job
  // overhead taken out).
  const CaseSpec& thick = plan.cases[1];  // R_b 1, H 20: a sample nothing ran on
  ASSERT_NE(thick.sample, small.sample);
  EXPECT_TRUE(model.deposited(small.sample));
  EXPECT_FALSE(model.deposited(thick.sample));
  const json& m = plan.normalized["medium"];
  const double rm = m["mean_radius"];
  const double grains = talus::common::estimated_grains(2, m["length"], m["width"], 20 * rm, rm, m["radius_spread"]);
  const Estimate d = model.deposition(plan.normalized, thick);
  EXPECT_NEAR(d.value, kPerGrain * grains, 1e-9 * d.value);
  EXPECT_EQ(d.basis, Basis::store_jobs);

  // The plan deposits the one new sample (H 20) once; the H 10 one is behind.
  const PlanCost p = plan_cost(model, plan, "c1", 2, 1);
  ASSERT_EQ(p.depositions.samples.size(), 1u);
  EXPECT_EQ(p.depositions.samples[0].first, thick.sample);
  EXPECT_NEAR(p.depositions.slot_seconds, d.value, 1e-12);
  double jobs = 0;
  for (const CaseCost& c : p.cases) jobs += double(c.jobs) * c.job.wall;
  EXPECT_NEAR(p.slot_seconds, jobs + d.value, 1e-9 * p.slot_seconds);

  // On an empty store: the priors, and every sample to deposit.
  const CostModel none({});
  EXPECT_EQ(none.overhead("c1").value, kPriorOverhead);
  EXPECT_EQ(none.overhead("c1").basis, Basis::prior);
  EXPECT_NEAR(none.deposition(plan.normalized, thick).value, kPriorDepositionPerGrain2d * grains, 1e-9 * grains);
  EXPECT_EQ(plan_cost(none, plan, "", 2, 1).depositions.samples.size(), 2u);
}

// The engine runs a thick bed slower per particle-step than a thin one (7.1e6 against 8.0e6 over
// the bundled 2D diagram at H 50 R_m): a case prices its jobs at its own runs' rate, a case with
// none at the campaign's.
TEST(CostSlot, ACaseTakesItsOwnRunsRate) {
  const Plan plan = plan_campaign(spec(), {});
  const CaseSpec &thin = plan.cases[0], &slow = plan.cases[2], &none = plan.cases[1];
  const CostModel model({run_of(plan, thin, 0, 0.1, false), run_of(plan, slow, 0, 0.1, false, kGap, kRate / 2)});
  EXPECT_NEAR(model.case_throughput("c1", thin.index, plan.normalized).value, kRate, 1e-9 * kRate);
  EXPECT_NEAR(model.case_throughput("c1", slow.index, plan.normalized).value, kRate / 2, 1e-9 * kRate);
  EXPECT_EQ(model.case_throughput("c1", slow.index, plan.normalized).basis, Basis::case_jobs);
  // Equal work at kRate and kRate / 2: the campaign's rate is their harmonic mean, 2/3 kRate.
  EXPECT_NEAR(model.case_throughput("c1", none.index, plan.normalized).value, kRate * 2 / 3, 1e-9 * kRate);
  EXPECT_EQ(model.case_throughput("c1", none.index, plan.normalized).basis, Basis::campaign_jobs);
  const JobCost j = model.job(plan.normalized, slow, "c1");
  EXPECT_NEAR(j.wall, j.particle_steps / (kRate / 2) + model.overhead("c1").value, 1e-12);
  // The store's 2D runs price another 2D campaign, never a 3D one (its grains have more
  // neighbours: 3.5e6 against 8e6-9e6 in 2D on this machine kind): that takes the 3D prior.
  json deep = plan.normalized;
  deep["dimension"] = 3;
  EXPECT_NEAR(model.throughput("", plan.normalized).value, kRate * 2 / 3, 1e-9 * kRate);
  EXPECT_EQ(model.throughput("", plan.normalized).basis, Basis::store_jobs);
  EXPECT_EQ(model.throughput("", deep).value, kPriorThroughput3d);
  EXPECT_EQ(model.throughput("", deep).basis, Basis::prior);
}

// The engine runs slower per particle-step at a larger time-step factor (3D, H 30 R_m: 2.6e6 at
// f 0.4 against 3.1e6 at f 0.2): a new campaign takes the store's runs of the nearest factor.
TEST(CostSlot, ANewCampaignTakesTheRateOfTheNearestTimeStepFactor) {
  const Plan plan = plan_campaign(spec(), {});
  auto at = [&](double f, double rate, int k) {
    DoneRun r = run_of(plan, plan.cases[0], k, 0.1, false, kGap, rate);
    r.scene["fidelity"]["time_step_factor"] = f;
    r.campaign = "old";
    return r;
  };
  const CostModel model({at(0.2, kRate, 0), at(0.4, 0.8 * kRate, 1)});
  json s = plan.normalized;
  for (const auto& [f, rate] : std::vector<std::pair<double, double>>{
           {0.2, kRate}, {0.4, 0.8 * kRate}, {0.35, 0.8 * kRate}, {0.25, kRate}, {0.1, kRate}}) {
    s["fidelity"]["time_step_factor"] = f;
    const Estimate e = model.throughput("new", s);
    EXPECT_NEAR(e.value, rate, 1e-9 * kRate) << "f " << f;
    EXPECT_EQ(e.basis, Basis::store_jobs);
  }
}

TEST(CostSlot, RemainingWallPaysEachUndepositedSampleOnce) {
  const Plan plan = plan_campaign(spec(), {});
  const CaseSpec& small = plan.cases[0];
  const CostModel model({run_of(plan, small, 0, 0.1, true), run_of(plan, small, 1, 0.1, false)});
  CampaignRow c;
  c.id = "c1";
  c.normalized = plan.normalized;
  // Three queued jobs of case 1 (H 20, not deposited) on one slot: three job walls and one
  // deposition; the same with case 0's sample (deposited): three job walls.
  auto queued = [](int case_index) {
    std::vector<JobRow> jobs(3);
    for (int i = 0; i < 3; ++i) {
      jobs[i].case_index = case_index;
      jobs[i].location = i;
      jobs[i].state = JobState::queued;
    }
    return jobs;
  };
  const double wall1 = model.job(plan.normalized, plan.cases[1], "c1").wall;
  const double wall0 = model.job(plan.normalized, small, "c1").wall;
  const double deposition = model.deposition(plan.normalized, plan.cases[1]).value;
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, queued(1), 1, 0), 3 * wall1 + deposition, 1e-9);
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, queued(0), 1, 0), 3 * wall0, 1e-9);
  // A running job on the new sample is the one depositing it: its deposition less its time run.
  std::vector<JobRow> jobs = queued(1);
  jobs[2].state = JobState::running;
  jobs[2].started_at = 100;
  const double ran = 0.5 * deposition;
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, jobs, 1, 100 + ran), 3 * wall1 + deposition - ran, 1e-9);
}

// A case whose jobs took 1, 1, 1 and 5 s (an early stop at three locations, not at the fourth):
// a job of it still running after 3 s can only be a 5 s one, so 2 s remain, where its
// prediction less its time run says 0 (the last poll of a run read 0.1 s with 0.3 s left).
TEST(CostSlot, ARunningJobPastItsPredictionHasTheLongerRunsResidualLeft) {
  const Plan plan = plan_campaign(spec(), {});
  const CaseSpec& small = plan.cases[0];
  const CostModel model({run_of(plan, small, 0, 0.1, true), run_of(plan, small, 1, 0.1, false)});
  const double o = model.overhead("c1").value;  // each job's slot time beyond its run.wall
  CampaignRow c;
  c.id = "c1";
  c.normalized = plan.normalized;
  std::vector<JobRow> jobs(5);
  const double walls[] = {1, 1, 1, 5};
  for (int i = 0; i < 5; ++i) {
    jobs[i].case_index = small.index;
    jobs[i].location = i;
    jobs[i].state = i < 4 ? JobState::done : JobState::running;
    jobs[i].wall = i < 4 ? walls[i] : 0;
  }
  jobs[4].started_at = 100;
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, jobs, 1, 103), 5 + o - 3, 1e-9);
  // Before any done job's time: the mean of all four, less the time run.
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, jobs, 1, 100.5), (8 + 4 * o) / 4 - 0.5, 1e-9);
  // Longer than every done job: the prediction less the time run, at least 0.
  const double predicted = model.job(plan.normalized, small, "c1").wall;
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, jobs, 1, 106), std::max(0.0, predicted - 6), 1e-9);
  EXPECT_DOUBLE_EQ(residual_time({}, 1, 3), 2);
}

// A campaign in fidelity mode auto keeps the spec it was submitted with; once its pilot chose
// time_step_factor 0.4 its jobs run at that step, twice the fixed default 0.2 (MODEL.md 3: dt
// = f x the smallest sqrt(m / k)), so half the steps: their remaining engine time is half the
// default's, as a campaign submitted at fixed 0.4 (priors alone: the step is the only change).
TEST(CostSlot, AStartedAutoCampaignIsPricedAtItsPilotsChoice) {
  json automatic = spec();
  automatic["fidelity"] = {{"mode", "auto"}, {"auto", {{"time_step_factor", {0.2, 0.4}}, {"domain", {"fixed"}}}}};
  const Plan plan = plan_campaign(automatic, {});
  const CostModel model(std::vector<DoneRun>{});
  const double o = model.overhead("c1").value;
  std::vector<JobRow> jobs(3);
  for (int i = 0; i < 3; ++i) {
    jobs[i].case_index = 1;
    jobs[i].location = i;
    jobs[i].state = JobState::queued;
  }
  auto engine_time = [&](const CampaignRow& c) {
    const CaseSpec& cs = plan.cases[1];
    return remaining_wall(model, c, plan.cases, jobs, 1, 0) - 3 * o - model.deposition(plan.normalized, cs).value;
  };
  CampaignRow chosen;
  chosen.id = "c1";
  chosen.normalized = plan.normalized;
  chosen.fidelity = {{"mode", "auto"}, {"settings", {{"time_step_factor", 0.4}, {"domain", "fixed"}}}};
  json at_default = spec(), at_04 = spec();
  at_04["fidelity"] = {{"time_step_factor", 0.4}};
  CampaignRow fixed = chosen, fixed04 = chosen;
  fixed.fidelity = nullptr;
  fixed.normalized = plan_campaign(at_default, {}).normalized;
  fixed04.fidelity = nullptr;
  fixed04.normalized = plan_campaign(at_04, {}).normalized;
  EXPECT_NEAR(engine_time(chosen), 0.5 * engine_time(fixed), 1e-9 * engine_time(fixed));
  EXPECT_NEAR(engine_time(chosen), engine_time(fixed04), 1e-9 * engine_time(fixed));
}

// An adaptive case of 49 locations whose 8 done ones all bounced stops at its 9th if that one
// bounces too (9 bouncing make the verdict significant: test_verdict_confidence.cpp), which the
// 8 make very likely: about 1-2 of its 41 queued jobs are still to run, not 41. The same with 4
// done that did not bounce (5 make a no-bounce verdict significant). With a mean_tolerance its
// stop waits on the forces too: 8 equal forces leave the verdict's count, forces that spread as
// much as the prior of R_b 1 R_m (0.3) a count its mean needs, more than the verdict's and fewer
// than all. Without adaptive or with jobs read without their metrics, every queued job counts.
TEST(CostSlot, AnAdaptiveCaseIsPricedAtTheLocationsItIsExpectedToRun) {
  json sp = spec();
  sp["locations"] = {{"area", 1.0}, {"per_side", 7}, {"adaptive", true}};
  const Plan plan = plan_campaign(sp, {});
  const CaseSpec& small = plan.cases[0];
  const CostModel model({run_of(plan, small, 0, 0.1, true), run_of(plan, small, 1, 0.1, false)});
  CampaignRow c;
  c.id = "c1";
  c.normalized = plan.normalized;
  c.locations = 49;
  const double wall = model.job(plan.normalized, small, "c1").wall;
  auto jobs_of = [&](int done, bool bounced, bool with_metrics, double spread = -1) {
    std::vector<JobRow> jobs(49);
    for (int i = 0; i < 49; ++i) {
      jobs[i].case_index = small.index;
      jobs[i].location = i;
      jobs[i].state = i < done ? JobState::done : JobState::queued;
      jobs[i].wall = i < done ? wall : 0;
      if (i < done && with_metrics)
        jobs[i].metrics = {{"t_prime", 0.02}, {"window_forces", {5.0, bounced ? 1.0 : 3.0}}, {"weight", 10.0}};
      if (i < done && with_metrics && spread >= 0) jobs[i].metrics["max_f_boul"] = 1e6 * (1 + (i % 2 ? spread : -spread));
    }
    return jobs;
  };
  const double bouncing = remaining_wall(model, c, plan.cases, jobs_of(8, true, true), 1, 0);
  EXPECT_GE(bouncing, wall * 0.999);
  EXPECT_LE(bouncing, 3 * wall);
  const double sinking = remaining_wall(model, c, plan.cases, jobs_of(4, false, true), 1, 0);
  EXPECT_GE(sinking, wall * 0.999);
  EXPECT_LE(sinking, 3 * wall);
  EXPECT_NEAR(remaining_wall(model, c, plan.cases, jobs_of(8, true, false), 1, 0), 41 * wall, 1e-6);
  CampaignRow with_tolerance = c;
  with_tolerance.normalized["locations"]["mean_tolerance"] = 0.05;
  EXPECT_NEAR(remaining_wall(model, with_tolerance, plan.cases, jobs_of(8, true, true, 0.0), 1, 0), bouncing, 1e-6);
  const double spread = remaining_wall(model, with_tolerance, plan.cases, jobs_of(8, true, true, 0.3), 1, 0);
  EXPECT_GT(spread, bouncing + 10 * wall);
  EXPECT_LT(spread, 41 * wall);
  CampaignRow fixed = c;
  fixed.normalized["locations"]["adaptive"] = false;
  EXPECT_NEAR(remaining_wall(model, fixed, plan.cases, jobs_of(8, true, true), 1, 0), 41 * wall, 1e-6);
}

TEST(CostSlot, ListSchedulingNeverPromisesLessThanAnyScheduleCan) {
  // 3, 3 and 2 s on two slots: whatever the assignment, one slot runs two of them (>= 5 s).
  // Shared out evenly that is 4 s, which no schedule reaches.
  EXPECT_DOUBLE_EQ(schedule_wall({3, 3, 2}, 2), 5);
  EXPECT_DOUBLE_EQ(schedule_wall({3, 3, 2}, 1), 8);  // one slot: the sum
  EXPECT_DOUBLE_EQ(schedule_wall({3, 3, 2}, 5), 3);  // a slot each: the longest
  EXPECT_DOUBLE_EQ(schedule_wall({}, 2), 0);
  // Many equal jobs: the even share.
  EXPECT_DOUBLE_EQ(schedule_wall(std::vector<double>(100, 1.0), 2), 50);
}

TEST(CostSlot, ANewCaseTakesTheCampaignsNearestRadiusThenThickness) {
  const Plan plan = plan_campaign(spec(), {});
  // Cases: 0 (R_b 1, H 10), 1 (1, 20), 2 (4, 10), 3 (4, 20). Done: case 0 at 0.1, case 2 at 0.5,
  // case 3 at 0.7. Case 1 has none: R_b 1 is nearest (case 0), whatever H: 0.1, not the pooled 0.43.
  const CostModel model({run_of(plan, plan.cases[0], 0, 0.1, true), run_of(plan, plan.cases[2], 0, 0.5, true),
                         run_of(plan, plan.cases[3], 0, 0.7, true)});
  const Estimate f1 = model.job(plan.normalized, plan.cases[1], "c1").fraction;
  EXPECT_NEAR(f1.value, 0.1, 1e-12);
  EXPECT_EQ(f1.basis, Basis::campaign_jobs);
  // A case of its own keeps its own runs.
  EXPECT_NEAR(model.job(plan.normalized, plan.cases[3], "c1").fraction.value, 0.7, 1e-12);
  // Nearest radius first, then thickness: without case 0, case 1 (R_b 1, H 20) takes R_b 4's
  // H 20 (case 3: 0.7), not H 10 (case 2: 0.5).
  const CostModel far({run_of(plan, plan.cases[2], 0, 0.5, true), run_of(plan, plan.cases[3], 0, 0.7, true)});
  EXPECT_NEAR(far.job(plan.normalized, plan.cases[1], "c1").fraction.value, 0.7, 1e-12);
}

// The bounce prior is the store's once it holds ten impact cases: 12 cases of 9 locations each,
// all bouncing, make an adaptive campaign of 49 expected to stop near 9 (every case of such a
// store decided by its first 9), where Jeffreys's law, with 9 such cases only, expects 18.1; a
// run outside an impact campaign (no verdict) counts for none.
TEST(CostSlot, TheStoresDecidedCasesMakeAnAdaptiveCampaignExpectedToStopSooner) {
  json sp = spec();
  sp["grid"] = {{"boulder_radius_rm", {1, 2, 3, 4}}, {"thickness_rm", {10, 15, 20}}};
  sp["locations"] = {{"area", 1.0}, {"per_side", 49}, {"adaptive", true}};
  sp["criteria"] = {{"alpha_cri", 0.2}, {"p_cri", 0.6}};
  const Plan plan = plan_campaign(sp, {});
  ASSERT_EQ(plan.cases.size(), 12u);
  auto store_of = [&](std::size_t cases) {
    std::vector<DoneRun> runs;
    for (std::size_t i = 0; i < plan.cases.size(); ++i)
      for (int k = 0; k < 9; ++k) {
        DoneRun r = run_of(plan, plan.cases[i], k, 0.1, k == 0);
        if (i < cases) r.bounced = true;
        runs.push_back(r);
      }
    return runs;
  };
  const CostModel fitted(store_of(12)), jeffreys(store_of(9));
  EXPECT_EQ(fitted.bounce_prior(2).cases, 12);
  EXPECT_EQ(fitted.bounce_prior(3).cases, 0);  // no 3D case in the store
  EXPECT_EQ(jeffreys.bounce_prior(2).cases, 0);
  const PlanCost decided = plan_cost(fitted, plan, "", 2, 1), unknown = plan_cost(jeffreys, plan, "", 2, 1);
  ASSERT_TRUE(decided.adaptive && unknown.adaptive);
  EXPECT_NEAR(decided.adaptive->expected_locations, 9, 1.0);
  EXPECT_NEAR(unknown.adaptive->expected_locations, 18.1, 0.05);
}
