// The restitution coefficients of a case (orchestrator/aggregate.h case_restitution,
// restitution_json) and the confidence interval of a mean they use (orchestrator/stats.h
// mean_interval), on hand-made job rows against values worked out by hand and Student t
// quantiles from printed tables.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "aggregate.h"
#include "job_rows.h"
#include "stats.h"

using nlohmann::json;
using namespace talus::orch;

namespace {

// Student t quantiles t*(0.975, k) and t*(0.995, 2): the printed tables' 12.706, 4.303, 2.776 and
// 9.925 (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2), here to 6 decimals.
constexpr double kT975_1 = 12.706205, kT975_2 = 4.302653, kT975_4 = 2.776445, kT995_2 = 9.924843;

// A done location with these restitution coefficients (t' 0.01 when it rebounded, else the
// engine's -1 and all four 0).
json rebound(double r_n, double r_t = 0, double r_v = 0.5, double r_e = 0.25) {
  return {{"t_prime", 0.01}, {"r_n", r_n}, {"r_t", r_t}, {"r_v", r_v}, {"r_e", r_e}};
}
json no_rebound() { return {{"t_prime", -1.0}, {"r_n", 0.0}, {"r_t", 0.0}, {"r_v", 0.0}, {"r_e", 0.0}}; }

using talus::orch::test::job;

const char* const kNote = "the confidence interval of a mean needs at least 2 values";

}  // namespace

TEST(MeanInterval, TextbookValues) {
  // 0.2, 0.3, 0.4: mean 0.3, s 0.1, 0.3 -+ 4.302653 x 0.1 / sqrt(3) = 0.3 -+ 0.2484138.
  const MeanInterval a = mean_interval(summarize({0.2, 0.3, 0.4}), 0.95);
  EXPECT_EQ(a.dof, 2.0);
  EXPECT_NEAR(a.t_star, kT975_2, 1e-6);
  EXPECT_NEAR(a.half_width, 0.2484138, 1e-7);
  EXPECT_NEAR(a.low, 0.0515862, 1e-7);
  EXPECT_NEAR(a.high, 0.5484138, 1e-7);
  // 1..5: mean 3, s sqrt(2.5), 3 -+ 2.776445 x 1.5811388 / sqrt(5) = 3 -+ 1.9632432.
  const MeanInterval b = mean_interval(summarize({1, 2, 3, 4, 5}), 0.95);
  EXPECT_NEAR(b.t_star, kT975_4, 1e-6);
  EXPECT_NEAR(b.half_width, 1.9632432, 1e-7);
  EXPECT_NEAR(b.low, 1.0367568, 1e-7);
  // 99 %: 9.924843 x 0.1 / sqrt(3) = 0.5730111.
  const MeanInterval c = mean_interval(summarize({0.2, 0.3, 0.4}), 0.99);
  EXPECT_NEAR(c.t_star, kT995_2, 1e-6);
  EXPECT_NEAR(c.half_width, 0.5730111, 1e-7);
  // Equal values: s = 0, the interval is the point.
  const MeanInterval d = mean_interval(summarize({0.7, 0.7}), 0.95);
  EXPECT_EQ(d.half_width, 0.0);
  EXPECT_EQ(d.low, d.high);
}

TEST(MeanInterval, NeedsTwoValues) {
  EXPECT_THROW(mean_interval(summarize({0.3}), 0.95), std::invalid_argument);
  EXPECT_THROW(mean_interval(summarize({}), 0.95), std::invalid_argument);
}

// Which locations count: the done ones holding the coefficient, a location without rebound with
// its R = 0; failed, queued and other cases' jobs do not.
TEST(Restitution, OverTheDoneLocationsOfTheCase) {
  std::vector<JobRow> jobs = {
      job(0, 0, JobState::done, rebound(0.2, 0.1, 0.4, 0.16)), job(0, 1, JobState::done, rebound(0.3, 0.2, 0.5, 0.25)),
      job(0, 2, JobState::done, rebound(0.4, 0.3, 0.6, 0.36)), job(0, 3, JobState::failed),
      job(0, 4, JobState::queued),                                job(1, 0, JobState::done, rebound(9.0))};
  const Restitution r = case_restitution(jobs, 0);
  EXPECT_EQ(r.rebounded, 3);
  ASSERT_EQ(r.coefficients.size(), 4u);
  const Summary& rn = r.coefficients.at("r_n");
  EXPECT_EQ(rn.n, 3u);
  EXPECT_NEAR(rn.mean, 0.3, 1e-12);
  EXPECT_NEAR(rn.sd, 0.1, 1e-12);
  EXPECT_NEAR(r.coefficients.at("r_e").mean, (0.16 + 0.25 + 0.36) / 3, 1e-12);

  const json j = restitution_json(r, 0.95);
  EXPECT_EQ(j["rebounded"], 3);
  const json& n = j["r_n"];
  EXPECT_EQ(n["n"], 3);
  EXPECT_NEAR(n["mean"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(n["s"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(n["low"].get<double>(), 0.3 - 0.2484138, 1e-7);
  EXPECT_NEAR(n["high"].get<double>(), 0.3 + 0.2484138, 1e-7);
  EXPECT_EQ(n["confidence"]["level"], 0.95);
  EXPECT_EQ(n["confidence"]["dof"], 2.0);
  EXPECT_NEAR(n["confidence"]["t_star"].get<double>(), kT975_2, 1e-6);
  EXPECT_NEAR(n["confidence"]["half_width"].get<double>(), 0.2484138, 1e-7);
  EXPECT_TRUE(n["confidence"]["note"].is_null());
  // r_t 0.1, 0.2, 0.3: the same s, mean 0.2.
  EXPECT_NEAR(j["r_t"]["low"].get<double>(), 0.2 - 0.2484138, 1e-7);
  for (const char* name : kRestitutionMetrics) EXPECT_TRUE(j.contains(name)) << name;
}

// A location where the boulder stayed (no t') counts with R = 0 and not in `rebounded`; a result
// without the coefficient (null, or absent) is left out of that coefficient's n only.
TEST(Restitution, NoReboundCountsAsZero) {
  json partial = rebound(0.5);
  partial["r_e"] = nullptr;
  partial.erase("r_t");
  std::vector<JobRow> jobs = {job(0, 0, JobState::done, rebound(0.7)), job(0, 1, JobState::done, partial),
                              job(0, 2, JobState::done, no_rebound())};
  const Restitution r = case_restitution(jobs, 0);
  EXPECT_EQ(r.rebounded, 2);
  // 0.7, 0.5, 0: mean 0.4, s = sqrt((0.09 + 0.01 + 0.16) / 2) = sqrt(0.13) = 0.3605551,
  // 0.4 -+ 4.302653 x 0.3605551 / sqrt(3) = 0.4 -+ 0.8956686.
  const json j = restitution_json(r, 0.95);
  EXPECT_EQ(j["r_n"]["n"], 3);
  EXPECT_NEAR(j["r_n"]["mean"].get<double>(), 0.4, 1e-12);
  EXPECT_NEAR(j["r_n"]["s"].get<double>(), 0.3605551, 1e-7);
  EXPECT_NEAR(j["r_n"]["confidence"]["half_width"].get<double>(), 0.8956686, 1e-7);
  // Over the rebounds only: mean n / rebounded = 0.4 x 3 / 2 = 0.6, the mean of 0.7 and 0.5.
  EXPECT_NEAR(j["r_n"]["mean"].get<double>() * 3 / r.rebounded, 0.6, 1e-12);
  EXPECT_EQ(j["r_t"]["n"], 2);  // absent in one result
  EXPECT_EQ(j["r_e"]["n"], 2);  // null in one result: 0.25 and 0, t*(0.975, 1)
  EXPECT_NEAR(j["r_e"]["confidence"]["t_star"].get<double>(), kT975_1, 1e-6);
  // r_v 0.5, 0.5 and the stayed location's 0: mean 1/3.
  EXPECT_EQ(j["r_v"]["n"], 3);
  EXPECT_NEAR(j["r_v"]["mean"].get<double>(), 1.0 / 3, 1e-12);
}

TEST(Restitution, FewerThanTwoValuesGiveNullsWithTheReason) {
  std::vector<JobRow> jobs = {job(0, 0, JobState::done, rebound(0.3)), job(1, 0, JobState::failed)};
  const json one = restitution_json(case_restitution(jobs, 0), 0.95);
  const json none = restitution_json(case_restitution(jobs, 1), 0.95);
  EXPECT_EQ(one["r_n"], json({{"n", 1}, {"mean", 0.3}, {"s", nullptr}, {"low", nullptr}, {"high", nullptr},
                              {"confidence", {{"level", 0.95}, {"dof", nullptr}, {"t_star", nullptr},
                                              {"half_width", nullptr}, {"note", kNote}}}}));
  EXPECT_EQ(none["rebounded"], 0);
  EXPECT_EQ(none["r_e"]["n"], 0);
  EXPECT_TRUE(none["r_e"]["mean"].is_null());
  EXPECT_TRUE(none["r_e"]["low"].is_null());
  EXPECT_EQ(none["r_e"]["confidence"]["note"], kNote);
}
