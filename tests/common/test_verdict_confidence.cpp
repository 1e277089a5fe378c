// How sure a case's verdict is (common/verdict_confidence.h) against facts found without the code
// under test: published Clopper-Pearson values, the closed forms of its ends, its definition by
// binomial tails summed here, its coverage, and the family-wise error of the sequential looks
// computed exactly over every path of outcomes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include "common/verdict_confidence.h"

using namespace talus::common;

namespace {

// The binomial probability of k successes in n trials, by logs (no Boost: an independent sum).
double pmf(int k, int n, double p) {
  return std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                  (n - k) * std::log1p(-p));
}

double at_least(int x, int n, double p) {
  double s = 0;
  for (int k = x; k <= n; ++k) s += pmf(k, n, p);
  return s;
}

double at_most(int x, int n, double p) {
  double s = 0;
  for (int k = 0; k <= x; ++k) s += pmf(k, n, p);
  return s;
}

// A judgement of x bounces of n: +1 significant bounce, -1 significant no bounce, 0 undecided.
using Judge = std::function<int(int x, int n)>;

// The exact probability that a case of true bounce probability p shows, at any look from 1 to
// max_n, a significant verdict on the wrong side of p_cri: the outcomes of its locations as a
// walk, each path stopped (and counted) at its first wrong significant look.
double family_error(int max_n, double p, double p_cri, const Judge& judge) {
  std::vector<double> alive = {1.0};  // by successes so far, paths not yet wrong
  double wrong = 0;
  for (int n = 1; n <= max_n; ++n) {
    std::vector<double> next(std::size_t(n) + 1, 0.0);
    for (int x = 0; x < n; ++x) {
      next[std::size_t(x) + 1] += alive[std::size_t(x)] * p;
      next[std::size_t(x)] += alive[std::size_t(x)] * (1 - p);
    }
    for (int x = 0; x <= n; ++x) {
      const int j = judge(x, n);
      if ((j > 0 && p < p_cri) || (j < 0 && p >= p_cri)) {
        wrong += next[std::size_t(x)];
        next[std::size_t(x)] = 0;
      }
    }
    alive = std::move(next);
  }
  return wrong;
}

// The judgement of the code under test, tabulated once per (x, n).
Judge tabulated(int max_n, double p_cri, const std::function<VerdictConfidence(int, int)>& of) {
  std::vector<std::vector<int>> table(std::size_t(max_n) + 1);
  for (int n = 1; n <= max_n; ++n)
    for (int x = 0; x <= n; ++x) {
      const VerdictConfidence v = of(x, n);
      table[std::size_t(n)].push_back(v.significant.value_or(false) ? (v.interval.low >= p_cri ? 1 : -1) : 0);
    }
  return [table](int x, int n) { return table[std::size_t(n)][std::size_t(x)]; };
}

}  // namespace

// Textbook 95 % values (e.g. Agresti & Coull 1998, Brown, Cai & DasGupta 2001; 4 decimals).
TEST(ClopperPearson, PublishedValues) {
  struct Row {
    int x, n;
    double low, high;
  };
  for (const Row& r : {Row{7, 20, 0.1539, 0.5922}, Row{5, 10, 0.1871, 0.8129}, Row{1, 10, 0.0025, 0.4450},
                       Row{0, 10, 0.0, 0.3085}, Row{10, 10, 0.6915, 1.0}}) {
    const ProportionInterval i = clopper_pearson(r.x, r.n, 0.95);
    EXPECT_NEAR(i.low, r.low, 5e-5) << r.x << "/" << r.n;
    EXPECT_NEAR(i.high, r.high, 5e-5) << r.x << "/" << r.n;
  }
}

// No success: [0, 1 - (alpha/2)^(1/n)]; all successes: [(alpha/2)^(1/n), 1].
TEST(ClopperPearson, ClosedFormsAtTheEnds) {
  for (double c : {0.8, 0.95, 0.99, 1 - 0.05 / 49})
    for (int n = 1; n <= 60; ++n) {
      const double root = std::pow((1 - c) / 2, 1.0 / n);
      const ProportionInterval none = clopper_pearson(0, n, c), all = clopper_pearson(n, n, c);
      EXPECT_EQ(none.low, 0.0);
      EXPECT_NEAR(none.high, 1 - root, 1e-12) << n << " " << c;
      EXPECT_NEAR(all.low, root, 1e-12) << n << " " << c;
      EXPECT_EQ(all.high, 1.0);
    }
  const ProportionInterval nothing = clopper_pearson(0, 0, 0.95);
  EXPECT_EQ(nothing.low, 0.0);
  EXPECT_EQ(nothing.high, 1.0);
}

// The definition: the lower end is the p at which x or more successes have probability alpha/2,
// the upper end the p at which x or fewer have alpha/2.
TEST(ClopperPearson, EndsAreWhereTheBinomialTailsAreHalfAlpha) {
  for (double c : {0.9, 0.95, 0.999})
    for (int n : {3, 7, 20, 49})
      for (int x = 1; x < n; ++x) {
        const ProportionInterval i = clopper_pearson(x, n, c);
        EXPECT_NEAR(at_least(x, n, i.low), (1 - c) / 2, 1e-9 * (1 - c)) << x << "/" << n;
        EXPECT_NEAR(at_most(x, n, i.high), (1 - c) / 2, 1e-9 * (1 - c)) << x << "/" << n;
      }
}

// Exact means conservative: for every p the interval holds p with probability >= confidence.
TEST(ClopperPearson, CoverageIsAtLeastTheConfidence) {
  for (double c : {0.9, 0.95})
    for (int n : {1, 2, 5, 7, 10, 20, 49}) {
      std::vector<ProportionInterval> by_x;
      for (int x = 0; x <= n; ++x) by_x.push_back(clopper_pearson(x, n, c));
      for (int k = 1; k < 400; ++k) {
        const double p = k / 400.0;
        double covered = 0;
        for (int x = 0; x <= n; ++x)
          if (by_x[std::size_t(x)].low <= p && p <= by_x[std::size_t(x)].high) covered += pmf(x, n, p);
        EXPECT_GE(covered, c - 1e-12) << "n " << n << " p " << p;
      }
    }
}

TEST(ClopperPearson, OrderSymmetryAndNesting) {
  for (int n : {1, 4, 7, 20, 49})
    for (int x = 0; x <= n; ++x) {
      const ProportionInterval i = clopper_pearson(x, n, 0.95);
      EXPECT_LE(i.low, double(x) / n);  // the interval holds the observed fraction
      EXPECT_GE(i.high, double(x) / n);
      // x bounces of n mirror n - x non-bounces
      const ProportionInterval mirror = clopper_pearson(n - x, n, 0.95);
      EXPECT_NEAR(i.low, 1 - mirror.high, 1e-12);
      if (x > 0) {  // both ends rise with x
        const ProportionInterval before = clopper_pearson(x - 1, n, 0.95);
        EXPECT_LT(before.low, i.low);
        EXPECT_LT(before.high, i.high);
      }
      // a higher confidence widens the interval around the lower one
      const ProportionInterval wide = clopper_pearson(x, n, 0.99);
      EXPECT_LE(wide.low, i.low);
      EXPECT_GE(wide.high, i.high);
    }
  // the same fraction from more trials narrows it
  double width = 1;
  for (int n = 2; n <= 64; n *= 2) {
    const ProportionInterval i = clopper_pearson(n / 2, n, 0.95);
    EXPECT_LT(i.high - i.low, width) << n;
    width = i.high - i.low;
  }
}

TEST(ClopperPearson, RefusesImpossibleInputs) {
  EXPECT_THROW(clopper_pearson(3, 2, 0.95), std::invalid_argument);
  EXPECT_THROW(clopper_pearson(-1, 2, 0.95), std::invalid_argument);
  EXPECT_THROW(clopper_pearson(1, 2, 1.0), std::invalid_argument);
  EXPECT_THROW(clopper_pearson(1, 2, 0.0), std::invalid_argument);
}

// The looks' level against deploy/bench/adaptive_locations.py, which finds it by its own
// bisection on binomial tail sums in Python (`look_level`): 0.97541089 for 49 looks at p_cri 0.6,
// 0.91808 for 7 (where the level sits on a step: 1 - 2 P(X <= 1 | 6, 0.6)), 0.95861053 for 20 at
// 0.5, 0.97593271 for 49 at 0.8; one look, never significant at 0.6, takes the lower bracket
// 2 x 0.95 - 1. Exact, not a bound: a hair narrower errs more than 5 %, by this file's own walk.
TEST(VerdictConfidence, TheLookLevelIsTheExactOne) {
  EXPECT_EQ(look_count(49), 49);
  EXPECT_EQ(look_count(49, 10), 40);
  EXPECT_EQ(look_count(3, 10), 1);
  EXPECT_DOUBLE_EQ(bonferroni_confidence(0.95, 49), 1 - 0.05 / 49);
  struct Row {
    int n;
    double p_cri, level;
  };
  for (const Row& r : {Row{49, 0.6, 0.9754108928}, Row{7, 0.6, 0.91808}, Row{20, 0.5, 0.9586105347},
                       Row{49, 0.8, 0.9759327065}, Row{1, 0.6, 0.9}}) {
    const double level = look_confidence(r.n, 1, r.p_cri, 0.95);
    EXPECT_NEAR(level, r.level, 2e-9) << r.n << " " << r.p_cri;
    if (r.n == 1) continue;
    const auto judged_at = [&](double l) {
      return [&, l](int x, int n) {
        const ProportionInterval i = clopper_pearson(x, n, l);
        return i.low >= r.p_cri ? 1 : (i.high < r.p_cri ? -1 : 0);
      };
    };
    const double at = std::max(family_error(r.n, r.p_cri, r.p_cri, judged_at(level)),
                               family_error(r.n, r.p_cri - 1e-9, r.p_cri, judged_at(level)));
    EXPECT_LE(at, 0.05) << r.n << " " << r.p_cri;
    EXPECT_GT(at, 0.03) << r.n << " " << r.p_cri;  // spent, not left: Bonferroni's errs at most 0.0023 on 49
    const double narrower = std::max(family_error(r.n, r.p_cri, r.p_cri, judged_at(level - 1e-6)),
                                     family_error(r.n, r.p_cri - 1e-9, r.p_cri, judged_at(level - 1e-6)));
    EXPECT_GT(narrower, 0.05) << r.n << " " << r.p_cri;
    // The code's own error of its level agrees with this file's walk.
    EXPECT_NEAR(talus::common::family_error(r.n, 1, r.p_cri, level), at, 1e-9) << r.n << " " << r.p_cri;
  }
  const VerdictConfidence v = verdict_confidence(30, 40, 49, 0.6);
  EXPECT_EQ(v.level, kVerdictConfidence);
  EXPECT_EQ(v.looks, 49);
  EXPECT_EQ(v.look_level, look_confidence(49, 1, 0.6, 0.95));
  const ProportionInterval i = clopper_pearson(30, 40, v.look_level);
  EXPECT_EQ(v.interval.low, i.low);
  EXPECT_EQ(v.interval.high, i.high);
}

// A level is a probability below 1 even when the confidence asked is within the level's margin
// of 1: an interval at 1 would be [0, 1] and no verdict could ever be significant.
TEST(VerdictConfidence, TheLookLevelStaysBelowOne) {
  for (const double c : {1 - 1e-10, 1 - 1e-12}) {
    const double level = look_confidence(49, 1, 0.6, c);
    EXPECT_LT(level, 1.0) << c;
    EXPECT_GE(level, c) << c;
    EXPECT_TRUE(verdict_confidence(0, 49, 49, 0.6, c).significant.value_or(false)) << c;
  }
}

// Over every path of outcomes, the looks show a wrong significant verdict with probability <=
// alpha, whatever p; looking as often at the uncorrected level does not.
TEST(VerdictConfidence, FamilyWiseErrorOverAllLooksIsAtMostAlpha) {
  for (int max_n : {7, 20, 49})
    for (double p_cri : {0.5, 0.6, 0.8}) {
      const Judge corrected =
          tabulated(max_n, p_cri, [&](int x, int n) { return verdict_confidence(x, n, max_n, p_cri); });
      for (double p : {0.05, 0.3, 0.45, p_cri - 0.05, p_cri - 0.01, p_cri - 1e-6, p_cri, p_cri + 0.02, 0.9, 0.97})
        EXPECT_LE(family_error(max_n, p, p_cri, corrected), 0.05) << max_n << " " << p_cri << " " << p;
    }
  // 49 looks each at 95 %, p = p_cri = 0.6: about 8.5 % of the paths go wrong at some look.
  const Judge naive = [](int x, int n) {
    const ProportionInterval i = clopper_pearson(x, n, 0.95);
    return i.low >= 0.6 ? 1 : (i.high < 0.6 ? -1 : 0);
  };
  EXPECT_GT(family_error(49, 0.6, 0.6, naive), 0.05);
}

TEST(VerdictConfidence, SignificantOnlyWhenTheIntervalClearsPcri) {
  // 7 locations (2D), p_cri 0.6, each look at L = 0.91808 (above): with r = ((1 - L)/2)^(1/7) =
  // 0.634 the interval of 7 of 7 starts at r >= 0.6 (significant), that of 0 of 7 ends at 1 - r
  // = 0.366 < 0.6 (significant); 4 of 7 (0.571) is not.
  const double half7 = (1 - look_confidence(7, 1, 0.6, 0.95)) / 2, root = std::pow(half7, 1.0 / 7);
  EXPECT_NEAR(root, 0.634, 5e-4);
  const VerdictConfidence none = verdict_confidence(0, 7, 7, 0.6);
  EXPECT_NEAR(none.interval.high, 1 - root, 1e-12);
  EXPECT_EQ(none.significant, true);
  const VerdictConfidence all = verdict_confidence(7, 7, 7, 0.6);
  EXPECT_NEAR(all.interval.low, root, 1e-12);
  EXPECT_EQ(all.significant, true);
  EXPECT_EQ(verdict_confidence(4, 7, 7, 0.6).significant, false);
  // 49 locations (3D), 49 of 49: the interval starts at ((1 - L)/2)^(1/49) = 0.914 >= 0.6.
  const VerdictConfidence many = verdict_confidence(49, 49, 49, 0.6);
  EXPECT_NEAR(many.interval.low, std::pow((1 - 0.9754108928) / 2, 1.0 / 49), 1e-9);
  EXPECT_EQ(many.significant, true);
  // No location done: no verdict to judge, the whole [0, 1].
  const VerdictConfidence empty = verdict_confidence(0, 0, 49, 0.6);
  EXPECT_FALSE(empty.significant.has_value());
  EXPECT_EQ(empty.interval.low, 0.0);
  EXPECT_EQ(empty.interval.high, 1.0);
  // Before the first look nothing is significant, however clear.
  EXPECT_EQ(verdict_confidence(0, 9, 49, 0.6, 0.95, 10).significant, false);
  EXPECT_EQ(verdict_confidence(0, 10, 49, 0.6, 0.95, 10).significant, true);
}

TEST(VerdictConfidence, SignificantAgreesWithTheFraction) {
  for (int n = 1; n <= 49; ++n)
    for (int x = 0; x <= n; ++x)
      for (double p_cri : {0.0, 0.5, 0.6, 0.8, 1.0}) {
        const VerdictConfidence v = verdict_confidence(x, n, 49, p_cri);
        if (!*v.significant) continue;
        EXPECT_EQ(v.interval.low >= p_cri, double(x) / n >= p_cri) << x << "/" << n << " " << p_cri;
      }
}

// The fewest locations an adaptive case of 49 can stop at, at p_cri 0.6: the closed forms of the
// exact interval at n of n, (a/2)^(1/n) >= 0.6, and at 0 of n, 1 - (a/2)^(1/n) < 0.6, with the
// per-look a = 1 - 0.9754108928 (adaptive_locations.py): 9 and 5 (15 and 9 under Bonferroni's
// 0.05 / 49); of 7 (2D, a = 0.08192): a bounce at the 7th, none from the 4th.
TEST(VerdictConfidence, FewestDecisiveLocationsAreTheClosedForms) {
  auto fewest = [](double a, bool bounce) {
    int n = 1;
    while (bounce ? std::pow(a / 2, 1.0 / n) < 0.6 : !(1 - std::pow(a / 2, 1.0 / n) < 0.6)) ++n;
    return n;
  };
  EXPECT_EQ(fewest(1 - 0.9754108928, true), 9);
  EXPECT_EQ(fewest(1 - 0.9754108928, false), 5);
  EXPECT_EQ(fewest(0.05 / 49, true), 15);
  EXPECT_EQ(fewest(0.05 / 49, false), 9);
  EXPECT_EQ(fewest_decisive(49, 0.6, true), 9);
  EXPECT_EQ(fewest_decisive(49, 0.6, false), 5);
  EXPECT_EQ(fewest(0.08192, true), 7);
  EXPECT_EQ(fewest(0.08192, false), 4);
  EXPECT_EQ(fewest_decisive(7, 0.6, true), 7);
  EXPECT_EQ(fewest_decisive(7, 0.6, false), 4);
  // One location planned: no earlier count exists.
  EXPECT_EQ(fewest_decisive(1, 0.6, false), 1);
}
