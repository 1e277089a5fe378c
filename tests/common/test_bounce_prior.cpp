// The prior of a case's bounce probability fitted to a store's cases (common/bounce_prior.h),
// against the law the cases were drawn from.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "common/adaptive_walk.h"
#include "common/bounce_prior.h"

using namespace talus::common;

namespace {

// `n` cases of 49 locations, each case's bounce probability drawn from Beta(a, b), its locations
// run until the adaptive rule stops it (the counts a store of adaptive campaigns holds).
std::vector<std::pair<int, int>> adaptive_cases(double a, double b, int n, std::mt19937_64& rng) {
  const AdaptiveStop rule(49, 0.6);
  std::gamma_distribution<double> ga(a, 1.0), gb(b, 1.0);
  std::vector<std::pair<int, int>> cases;
  while (int(cases.size()) < n) {
    const double x = ga(rng), y = gb(rng);
    if (!(x + y > 0)) continue;
    std::bernoulli_distribution bounces(x / (x + y));
    int done = 0, bounced = 0;
    while (!rule.stop(done, bounced)) bounced += bounces(rng), ++done;
    cases.emplace_back(bounced, done);
  }
  return cases;
}

}  // namespace

// 400 adaptive cases drawn from a diagram-like law (mostly all bouncing or none) and 400 from a
// law of mixed cells: the fitted law's mean is within 0.06 of the drawing law's, and the
// locations the walk expects under it within 10 % of those it expects under the drawing law
// (Jeffreys's is 18.1 of 49, far from either).
TEST(BouncePrior, TheFitRecoversTheLawTheCasesWereDrawnFrom) {
  std::mt19937_64 rng(7);
  const AdaptiveStop rule(49, 0.6);
  for (const auto& [a, b] : {std::pair(0.1, 0.15), std::pair(3.0, 2.0)}) {
    const BetaPrior fit = fit_bounce_prior(adaptive_cases(a, b, 400, rng));
    EXPECT_EQ(fit.cases, 400);
    EXPECT_NEAR(fit.a / (fit.a + fit.b), a / (a + b), 0.06) << "a " << a;
    const double truth = expected_locations(rule, 0, 0, BetaPrior{a, b, 0});
    EXPECT_NEAR(expected_locations(rule, 0, 0, fit), truth, 0.1 * truth) << "a " << a << ", fit " << fit.a << ", " << fit.b;
  }
}

// Too few cases fit nothing: Jeffreys's law stays.
TEST(BouncePrior, FewerThanTenCasesKeepJeffreys) {
  std::mt19937_64 rng(3);
  const BetaPrior fit = fit_bounce_prior(adaptive_cases(0.1, 0.15, kBouncePriorCases - 1, rng));
  EXPECT_EQ(fit.a, 0.5);
  EXPECT_EQ(fit.b, 0.5);
  EXPECT_EQ(fit.cases, 0);
}

// Counts of one location a case tell the mean, not how far the cases spread about it: 30 cases
// of 1 location, 20 bouncing, leave a + b at Jeffreys's 1 with the mean near 2/3.
TEST(BouncePrior, OneLocationACaseLeavesTheSpreadAtJeffreys) {
  std::vector<std::pair<int, int>> cases(30, {0, 1});
  for (int i = 0; i < 20; ++i) cases[std::size_t(i)] = {1, 1};
  const BetaPrior fit = fit_bounce_prior(cases);
  EXPECT_NEAR(fit.a + fit.b, 1.0, 1e-9);
  EXPECT_NEAR(fit.a / (fit.a + fit.b), 2.0 / 3.0, 0.02);
}
