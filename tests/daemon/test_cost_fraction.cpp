// The cost model's fraction of the duration a job of a new campaign simulates (cost_model.h):
// the store's early-stopped runs of the nearest boulder radius, not their pooled mean. Small
// boulders stop at once and large ones rebound and settle late (3D: 0.04 of 3 s for R_b 2 R_m,
// about 0.6 for 11 R_m), so a pooled mean of a store full of small boulders prices a large one
// at a fraction of its cost.
#include <gtest/gtest.h>

#include "campaign.h"
#include "cost_model.h"

using nlohmann::json;
using namespace talus::orch;

namespace {

// A done run of a boulder of `radius_rm` that simulated `fraction` of its 3 s.
DoneRun run_of(double radius_rm, double fraction, int k) {
  DoneRun r;
  r.job = "c1-0-" + std::to_string(k);
  r.campaign = "c1";
  r.sample = "s1";
  r.case_index = int(radius_rm);
  r.occupancy = 1;
  r.scene = {{"dimension", 2},
             {"boulder", {{"radius_rm", radius_rm}}},
             {"run", {{"duration", 3.0}}},
             {"fidelity", {{"early_stop", true}}}};
  r.run = {{"simulated", 3.0 * fraction}, {"steps", 100}, {"grains", 1000}};
  return r;
}

}  // namespace

TEST(CostFraction, NewCasesTakeTheStoreRunsOfTheNearestBoulderRadius) {
  const CostModel model({run_of(1, 0.1, 0), run_of(1, 0.1, 1), run_of(4, 0.5, 2), run_of(4, 0.7, 3)});
  const json spec = {{"name", "new"},
                     {"dimension", 2},
                     {"medium", {{"length", 12}}},
                     {"grid", {{"boulder_radius_rm", {1.5, 2, 3, 4, 8}}, {"thickness_rm", {10}}}},
                     {"locations", {{"area", 1.0}, {"per_side", 2}}}};
  const Plan plan = plan_campaign(spec, {});
  // R_b 1.5 -> 1 (ratio 1.5 against 2.7); 2 -> 1 and 4 at the same ratio: the smaller; 3 -> 4;
  // 4 -> its own (0.5 and 0.7); 8 -> 4. Never the pooled 0.35.
  const double expected[] = {0.1, 0.1, 0.6, 0.6, 0.6};
  ASSERT_EQ(plan.cases.size(), 5u);
  for (std::size_t i = 0; i < plan.cases.size(); ++i) {
    const JobCost j = model.job(plan.normalized, plan.cases[i], "");
    EXPECT_NEAR(j.fraction.value, expected[i], 1e-12) << "R_b " << plan.cases[i].radius_rm;
    EXPECT_EQ(j.fraction.basis, Basis::store_jobs);
  }
  // Without early stop the whole duration, whatever the store says.
  json off = spec;
  off["fidelity"] = {{"early_stop", false}};
  const Plan p2 = plan_campaign(off, {});
  EXPECT_EQ(model.job(p2.normalized, p2.cases[0], "").fraction.value, 1.0);
  // A 3D campaign takes none of these 2D runs: the 3D prior.
  json deep = spec;
  deep["dimension"] = 3;
  const Plan p3 = plan_campaign(deep, {});
  const Estimate f3 = model.job(p3.normalized, p3.cases[0], "").fraction;
  EXPECT_EQ(f3.value, kPriorFraction3d);
  EXPECT_EQ(f3.basis, Basis::prior);
}
