// Clopper-Pearson intervals and the Bonferroni-corrected verdict of a case (verdict_confidence.h).
#include "common/verdict_confidence.h"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <stdexcept>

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

double look_confidence(double confidence, int looks) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  return 1 - (1 - confidence) / double(std::max(1, looks));
}

VerdictConfidence verdict_confidence(int bounced, int done, int locations, double p_cri, double confidence,
                                     int first_look) {
  VerdictConfidence v;
  v.level = confidence;
  // More done than planned cannot happen in a campaign; counting them keeps the bound honest.
  v.looks = look_count(std::max(locations, done), first_look);
  v.look_level = look_confidence(confidence, v.looks);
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
