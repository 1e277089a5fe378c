// Clopper-Pearson intervals and the verdict of a case over its repeated looks (verdict_confidence.h).
#include "common/verdict_confidence.h"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace talus::common {

ProportionInterval clopper_pearson(int successes, int trials, double confidence) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  if (successes < 0 || successes > trials) throw std::invalid_argument("successes must be in [0, trials]");
  using binomial = boost::math::binomial_distribution<double>;
  // Two-sided: each bound leaves half of 1 - confidence outside (Boost returns 0 for no success,
  // 1 for no failure: the closed ends of the exact interval).
  const double tail = (1 - confidence) / 2;
  return {binomial::find_lower_bound_on_p(trials, successes, tail, binomial::clopper_pearson_exact_interval),
          binomial::find_upper_bound_on_p(trials, successes, tail, binomial::clopper_pearson_exact_interval)};
}

int look_count(int max_trials, int first_look) { return std::max(1, max_trials - std::max(1, first_look) + 1); }

double bonferroni_confidence(double confidence, int looks) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  return 1 - (1 - confidence) / double(std::max(1, looks));
}

namespace {
constexpr double kLevelMargin = 1e-9;
// Paths of less chance than this at one x are dropped from the walk: all of them together weigh
// less than max_trials^2 x 1e-20, nothing beside an error compared with 1 - confidence.
constexpr double kNegligible = 1e-20;
}  // namespace

double family_error(int max_trials, int first_look, double p_cri, double look_level) {
  if (!(look_level > 0 && look_level < 1)) throw std::invalid_argument("look_level must be in (0, 1)");
  if (!(p_cri > 0 && p_cri < 1)) return 0;  // every case bounces (0) or a failure settles it (1): never wrong
  using binomial = boost::math::binomial_distribution<double>;
  const double tail = (1 - look_level) / 2;
  double worst = 0;
  // A look at n clears p_cri upwards (low >= p_cri) exactly when P(X >= x | n, p_cri) <= tail,
  // downwards (high < p_cri) when P(X <= x | n, p_cri) < tail (the ends' definitions, their tails
  // monotone in p). The first x of the one and the last of the other move by 0 or 1 a trial
  // (X_{n+1} = X_n + one Bernoulli), so each look costs one tail.
  for (const bool up : {true, false}) {  // wrongly bounces (p just below p_cri), wrongly does not (p = p_cri)
    std::vector<double> alive(std::size_t(max_trials) + 2, 0.0);  // paths not yet wrong, by x
    alive[0] = 1;
    int lo = 0, hi = 0;      // where alive holds mass; the far tails (below kNegligible) are let go
    int edge = up ? 1 : -1;  // up: the fewest x that clear; down: the most
    double wrong = 0;
    for (int n = 1; n <= max_trials; ++n) {
      hi = std::min(hi + 1, n);
      for (int x = hi; x > lo; --x) alive[std::size_t(x)] = alive[std::size_t(x)] * (1 - p_cri) + alive[std::size_t(x) - 1] * p_cri;
      alive[std::size_t(lo)] *= 1 - p_cri;
      const binomial law(n, p_cri);
      if (up) {
        if (!(boost::math::cdf(boost::math::complement(law, double(edge) - 1)) <= tail)) ++edge;
      } else if (edge + 1 <= n && boost::math::cdf(law, double(edge) + 1) < tail) {
        ++edge;
      }
      if (n >= first_look) {
        const int from = up ? std::max(edge, lo) : lo, to = up ? hi : std::min(edge, hi);
        for (int x = from; x <= to; ++x) {
          wrong += alive[std::size_t(x)];
          alive[std::size_t(x)] = 0;
        }
      }
      while (lo < hi && alive[std::size_t(lo)] < kNegligible) alive[std::size_t(lo++)] = 0;
      while (hi > lo && alive[std::size_t(hi)] < kNegligible) alive[std::size_t(hi--)] = 0;
    }
    worst = std::max(worst, wrong);
  }
  return worst;
}

double look_confidence(int max_trials, int first_look, double p_cri, double confidence) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  const int looks = look_count(max_trials, first_look);
  static std::mutex mutex;
  static std::map<std::tuple<int, int, double, double>, double> known;
  const auto key = std::tuple(std::max(max_trials, 1), std::max(first_look, 1), p_cri, confidence);
  {
    const std::lock_guard lock(mutex);
    if (const auto k = known.find(key); k != known.end()) return k->second;
  }
  const double alpha = 1 - confidence;
  double lo = std::max(2 * confidence - 1, 1e-9), hi = bonferroni_confidence(confidence, looks);
  const auto ok = [&](double level) { return family_error(std::get<0>(key), std::get<1>(key), p_cri, level) <= alpha; };
  if (ok(lo)) {
    hi = lo;
  } else {
    for (int i = 0; i < 60 && hi - lo > 1e-14; ++i) {
      const double mid = (lo + hi) / 2;
      (ok(mid) ? hi : lo) = mid;
    }
  }
  // The error is a step function of the level, and the narrowest level sits on a step's edge,
  // where some look's interval ends on p_cri itself: a hair wider keeps that look undecided in
  // the intervals Boost computes too, as the walk counted it. A level within the margin of 1
  // stays below it, halfway (an interval at level 1 would be [0, 1]).
  const double level = std::min(hi + kLevelMargin, (hi + 1) / 2);
  const std::lock_guard lock(mutex);
  if (known.size() > 4096) known.clear();  // a bound on what views asking many criteria can hold
  known.emplace(key, level);
  return level;
}

VerdictConfidence verdict_confidence(int bounced, int done, int locations, double p_cri, double confidence,
                                     int first_look) {
  VerdictConfidence v;
  v.level = confidence;
  // More done than planned cannot happen in a campaign; counting them keeps the bound honest.
  v.looks = look_count(std::max(locations, done), first_look);
  v.look_level = look_confidence(std::max(locations, done), first_look, p_cri, confidence);
  v.interval = clopper_pearson(bounced, done, v.look_level);
  if (done == 0) return v;
  // Before the first look no alpha is spent: nothing can be significant yet.
  v.significant = done >= first_look && (v.interval.low >= p_cri || v.interval.high < p_cri);
  return v;
}

int fewest_decisive(int locations, double p_cri, bool bounce, double confidence, int first_look) {
  for (int n = 1; n < locations; ++n)
    if (verdict_confidence(bounce ? n : 0, n, locations, p_cri, confidence, first_look).significant.value_or(false))
      return n;
  return std::max(locations, 1);
}

}  // namespace talus::common
