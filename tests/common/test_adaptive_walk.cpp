// How many locations an adaptive case runs (common/adaptive_walk.h) against facts found without
// the code under test: the table deploy/bench/adaptive_locations.py computes by its own exact walk
// (intervals by bisection on binomial tail sums, README "Adaptive locations"), the stops' closed
// counts, and a simulation of the prior the unknown-count version averages over.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/adaptive_walk.h"

using namespace talus::common;

// adaptive_locations.py, 49 locations at p_cri 0.6: the expected locations run by the bouncing
// count m of 49, printed to two decimals; and 7 locations (2D).
TEST(AdaptiveWalk, ExpectedLocationsMatchTheIndependentWalk) {
  const AdaptiveStop rule(49, 0.6);
  const std::vector<std::pair<int, double>> table = {{0, 5.00},   {5, 6.92},   {10, 10.03}, {15, 15.71},
                                                     {20, 26.14}, {25, 37.79}, {30, 47.52}, {35, 38.68},
                                                     {40, 24.23}, {45, 13.44}, {49, 9.00}};
  for (const auto& [m, expected] : table) EXPECT_NEAR(expected_locations(rule, m, 0, 0), expected, 0.005) << "m " << m;
  const AdaptiveStop seven(7, 0.6);
  const std::vector<std::pair<int, double>> table7 = {{0, 3.00}, {3, 4.80}, {5, 6.67}, {7, 5.00}};
  for (const auto& [m, expected] : table7) EXPECT_NEAR(expected_locations(seven, m, 0, 0), expected, 0.005) << "m " << m;
}

// Where the walk starts matters: a case already stopped runs no more; all 49 alike stop at 9 (a
// bounce significant) or 5 (none), the closed-form counts (test_verdict_confidence.cpp), from any
// earlier state.
TEST(AdaptiveWalk, FromAStateOnTheWay) {
  const AdaptiveStop rule(49, 0.6);
  EXPECT_TRUE(rule.stop(9, 9));
  EXPECT_FALSE(rule.stop(8, 8));
  EXPECT_TRUE(rule.stop(5, 0));
  EXPECT_FALSE(rule.stop(4, 0));
  EXPECT_TRUE(rule.stop(40, 30));  // settled: 30 of 49 bounce whatever the rest give
  EXPECT_DOUBLE_EQ(expected_locations(rule, 49, 9, 9), 9);
  EXPECT_DOUBLE_EQ(expected_locations(rule, 49, 7, 7), 9);
  EXPECT_DOUBLE_EQ(expected_locations(rule, 0, 3, 0), 5);
  EXPECT_DOUBLE_EQ(expected_locations(rule, 20, 49, 20), 49);
  EXPECT_THROW(expected_locations(rule, 10, 5, 6), std::invalid_argument);   // more bounced than done
  EXPECT_THROW(expected_locations(rule, 3, 10, 5), std::invalid_argument);   // fewer bouncing than bounced
  EXPECT_THROW(expected_locations(rule, 45, 10, 0), std::invalid_argument);  // 45 cannot be left in 39
}

// The queue's question after failed locations, fewer to come than the case's locations left:
// settled counts only those to come. 30 bounced of 40 with 9 to come: at least 30 of 49 (0.61)
// bounce, settled; with 5 to come (4 failed) at least 30 of 45 still (0.67); 29 of 40 with 9 to
// come can end at 29 of 49 (0.59) or 38 of 49 (0.78): open, and so with nothing to come, when
// no location is left to cancel. 0 of 5 and 9 of 9 are significant, 0 of 4 and 8 of 8 not
// (the counts above).
TEST(AdaptiveWalk, TheQueuesVerdictCountsTheLocationsStillToCome) {
  EXPECT_EQ(adaptive_verdict(30, 40, 9, 49, 0.6), AdaptiveVerdict::settled);
  EXPECT_EQ(adaptive_verdict(30, 40, 5, 49, 0.6), AdaptiveVerdict::settled);
  EXPECT_EQ(adaptive_verdict(29, 40, 9, 49, 0.6), AdaptiveVerdict::open);
  EXPECT_EQ(adaptive_verdict(30, 40, 0, 49, 0.6), AdaptiveVerdict::open);
  EXPECT_EQ(adaptive_verdict(0, 5, 44, 49, 0.6), AdaptiveVerdict::significant);
  EXPECT_EQ(adaptive_verdict(9, 9, 40, 49, 0.6), AdaptiveVerdict::significant);
  EXPECT_EQ(adaptive_verdict(0, 4, 45, 49, 0.6), AdaptiveVerdict::open);
  EXPECT_EQ(adaptive_verdict(8, 8, 41, 49, 0.6), AdaptiveVerdict::open);
}

// Unknown count: cases drawn as the prior says (bounce probability from the Beta prior, each of
// 49 locations bouncing with it, taken in a random order and stopped by the rule) run on average
// what the posterior average says, from the start and after a first bouncing location: with
// Jeffreys's Beta(1/2, 1/2) and with a law of a diagram's cells, mostly all bouncing or none
// (Beta(0.1, 0.15)).
TEST(AdaptiveWalk, TheUnknownCountAveragesOverItsPrior) {
  const AdaptiveStop rule(49, 0.6);
  std::mt19937_64 rng(11);
  for (const BetaPrior prior : {BetaPrior{}, BetaPrior{0.1, 0.15, 0}}) {
    std::gamma_distribution<double> ga(prior.a, 1.0), gb(prior.b, 1.0);
    auto simulate = [&](bool first_bounces) {
      double sum = 0, sum2 = 0;
      int cases = 0;
      while (cases < 40000) {
        const double x = ga(rng), y = gb(rng);
        if (!(x + y > 0)) continue;  // both draws underflowed: no probability drawn
        std::bernoulli_distribution b(x / (x + y));
        std::vector<int> outcomes(49);
        for (int& o : outcomes) o = b(rng);
        std::shuffle(outcomes.begin(), outcomes.end(), rng);
        if (first_bounces && outcomes[0] != 1) continue;  // condition on the first result
        int done = 0, bounced = 0;
        while (!rule.stop(done, bounced)) bounced += outcomes[std::size_t(done++)];
        sum += done;
        sum2 += double(done) * done;
        ++cases;
      }
      const double mean = sum / cases, se = std::sqrt((sum2 / cases - mean * mean) / cases);
      return std::pair(mean, se);
    };
    const auto [start, se0] = simulate(false);
    EXPECT_NEAR(expected_locations(rule, 0, 0, prior), start, 4 * se0) << start << " +- " << se0 << ", a " << prior.a;
    const auto [after, se1] = simulate(true);
    EXPECT_NEAR(expected_locations(rule, 1, 1, prior), after, 4 * se1) << after << " +- " << se1 << ", a " << prior.a;
  }
}
