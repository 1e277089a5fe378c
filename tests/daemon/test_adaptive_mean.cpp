// locations.mean_tolerance: an adaptive case keeps adding locations until its mean max F_boul is
// known, not its verdict alone. Checked against what the rule is for: the mean over the locations
// done against the mean over all of them, on seeded random cases, and the coverage of the
// interval the rule reads (orch::mean_relative_half_width) on samples drawn without replacement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "mean_stop.h"
#include "stats.h"
#include "store.h"
#include "temp_store.h"

using namespace talus::orch;

namespace {

const json kRun = {{"wall", 0.5}, {"steps", 100}, {"grains", 48}, {"sample", {{"porosity", 0.2}}}};
const json kSeries = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}}}};

double mean(const std::vector<double>& v, std::size_t n) {
  return std::accumulate(v.begin(), v.begin() + std::ptrdiff_t(n), 0.0) / double(n);
}

// One adaptive case of 49 locations (2D, along the central segment), every location bouncing, the
// k-th result claimed carrying forces[k]; returns how many ran.
int run_case(const std::string& name, const std::vector<double>& forces, const json& tolerance,
             std::string* message = nullptr) {
  Store s(talus::test::fresh_db("adaptive-mean-" + name));
  json sp = {{"name", "t"},
             {"dimension", 2},
             {"medium", {{"length", 4}}},
             {"grid", {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}}},
             {"locations", {{"area", 2.0}, {"per_side", 49}, {"adaptive", true}}},
             {"run", {{"duration", 0.1}}}};
  if (!tolerance.is_null()) sp["locations"]["mean_tolerance"] = tolerance;
  s.submit("x", plan_campaign(sp, {}));
  int done = 0;
  while (auto c = s.claim("w0", "", {}, now_seconds())) {
    const json metrics = {{"max_f_boul", forces[std::size_t(done)]},
                          {"t_prime", 0.02},
                          {"window_forces", {5.0, 1.0}},
                          {"weight", 10.0}};
    EXPECT_TRUE(s.complete(c->job, c->attempt, metrics, kRun, kSeries, now_seconds()));
    ++done;
  }
  EXPECT_EQ(s.campaign("c1")->state(), "completed");
  if (message)
    for (const JobRow& j : s.jobs("c1", 0, false))
      if (j.state == JobState::cancelled) *message = j.error_message.value_or("");
  return done;
}

}  // namespace

// 40 cases whose max F_boul spread as a normal law with s / mean 0.2 (the small boulders' spread
// over the 3D bed's locations, README "Adaptive locations"). Without the rule every case stops at
// 9, where its verdict is significant (all bouncing: test_verdict_confidence.cpp's closed form),
// and a good share of them show a mean more than 5 % off the mean over all 49; with
// mean_tolerance 0.05 they run on (never fewer than 9) and about one in twenty is that far off
// (the interval's 0.95).
TEST(AdaptiveMean, ACaseRunsUntilItsMeanIsWithinTheToleranceOfTheMeanOverAllItsLocations) {
  std::mt19937 rng(11);
  std::normal_distribution<double> law(1.0e6, 0.2e6);
  int off_with = 0, off_without = 0, longer = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<double> forces(49);
    for (double& f : forces) f = law(rng);
    const double all = mean(forces, 49);
    const int with = run_case("with" + std::to_string(k), forces, 0.05);
    const int without = run_case("without" + std::to_string(k), forces, nullptr);
    EXPECT_EQ(without, 9);
    EXPECT_GE(with, 9);
    longer += with > 9;
    off_with += std::abs(mean(forces, std::size_t(with)) - all) > 0.05 * all;
    off_without += std::abs(mean(forces, 9) - all) > 0.05 * all;
  }
  EXPECT_GE(longer, 35);
  EXPECT_LE(off_with, 5);
  EXPECT_GE(off_without, 5);
  EXPECT_LT(off_with, off_without);
}

// Locations that agree cost nothing more; a tolerance no sample mean can meet runs every location
// (only the mean over all of them is exact).
TEST(AdaptiveMean, AgreeingLocationsStopWithTheVerdictAndAnUnreachableToleranceRunsThemAll) {
  std::string why;
  EXPECT_EQ(run_case("same", std::vector<double>(49, 2.0e6), 0.05, &why), 9);
  EXPECT_NE(why.find("significant after 9 of 49"), std::string::npos) << why;
  EXPECT_NE(why.find("mean max F_boul over them within 0 %"), std::string::npos) << why;
  std::vector<double> spread(49);
  for (std::size_t i = 0; i < spread.size(); ++i) spread[i] = i % 2 ? 1.0e6 : 1.5e6;
  EXPECT_EQ(run_case("unreachable", spread, 1e-9), 49);
}

// The interval the rule reads covers the mean of the whole finite population at its confidence:
// 4000 samples of n of 49 fixed normal values, drawn without replacement. Without the factor
// sqrt((N - n) / (N - 1)) the interval would be too wide (0.985 at n = 20 of 49, 0.998 at 30).
TEST(AdaptiveMean, TheHalfWidthCoversThePopulationMeanAtItsConfidence) {
  std::mt19937 rng(3);
  std::normal_distribution<double> law(1.0, 0.2);
  std::vector<double> population(49);
  for (double& v : population) v = law(rng);
  const double mu = mean(population, 49);
  for (std::size_t n : {5u, 10u, 20u, 30u}) {
    int covered = 0;
    const int samples = 4000;
    for (int k = 0; k < samples; ++k) {
      std::vector<double> x = population;
      std::shuffle(x.begin(), x.end(), rng);
      x.resize(n);
      const Summary s = summarize(x);
      covered += std::abs(s.mean - mu) <= mean_relative_half_width(s, population.size(), 0.95) * std::abs(s.mean);
    }
    EXPECT_NEAR(double(covered) / samples, 0.95, 0.015) << "n = " << n;
  }
  EXPECT_EQ(mean_relative_half_width(summarize(population), population.size(), 0.95), 0.0);
  EXPECT_TRUE(std::isinf(mean_relative_half_width(summarize({1.0}), 49, 0.95)));
}

// What the cost model expects such a case to run (mean_stop.h, the ETA's and the dry run's count)
// against what the rule runs: 24 seeded cases of 49 normal forces at each spread, every location
// bouncing (the verdict alone would stop them at 9). The count is of the fewest n whose
// half-width at the law's own spread meets the tolerance; the rule reads each sample's spread, so
// it stops some cases sooner and some later: the mean of the runs within 15 % of the count.
TEST(AdaptiveMean, TheExpectedLocationsAreThoseTheRuleRunsOnAverage) {
  std::mt19937 rng(5);
  for (double spread : {0.1, 0.2, 0.3}) {
    std::normal_distribution<double> law(1.0e6, spread * 1.0e6);
    const int cases = 24;
    double ran = 0;
    for (int k = 0; k < cases; ++k) {
      std::vector<double> forces(49);
      for (double& f : forces) f = law(rng);
      ran += run_case("expect" + std::to_string(int(spread * 10)) + "-" + std::to_string(k), forces, 0.05);
    }
    const double expected = std::max(9, mean_stop_locations(spread, 49, 0.05, 0.95));
    EXPECT_NEAR(ran / cases, expected, 0.15 * expected) << "s / mean " << spread;
  }
  // A spread no sample needs more than two locations for, and one no sample short of all meets.
  EXPECT_EQ(mean_stop_locations(0.0, 49, 0.05, 0.95), 2);
  EXPECT_EQ(mean_stop_locations(10.0, 49, 0.05, 0.95), 49);
}

// The spread the ETA prices a case at: the prior alone before two forces are done, the forces'
// own spread once they are many, a pooled value between.
TEST(AdaptiveMean, ACaseSpreadMovesFromThePriorToItsOwnForces) {
  EXPECT_EQ(case_spread({}, 0.2), 0.2);
  EXPECT_EQ(case_spread({1.0}, 0.2), 0.2);
  std::vector<double> many;
  for (int i = 0; i < 4000; ++i) many.push_back(i % 2 ? 0.9 : 1.1);  // s / mean 0.1 (to 1e-4)
  EXPECT_NEAR(case_spread(many, 0.3), 0.1, 1e-3);
  const double few = case_spread({0.9, 1.1, 0.9, 1.1}, 0.3);
  EXPECT_GT(few, 0.1 * std::sqrt(4.0 / 3.0));
  EXPECT_LT(few, 0.3);
}
