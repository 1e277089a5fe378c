// The fitted prior of a case's bounce probability (bounce_prior.h).
#include "bounce_prior.h"

#include <cmath>
#include <limits>
#include <map>

namespace talus::common {

BetaPrior fit_bounce_prior(const std::vector<std::pair<int, int>>& cases) {
  if (int(cases.size()) < kBouncePriorCases) return {};
  std::map<std::pair<int, int>, int> counts;  // (bounced, done) -> cases: a diagram's cells share a few
  for (const auto& [bounced, done] : cases)
    if (done > 0 && bounced >= 0 && bounced <= done) ++counts[{bounced, done}];
  BetaPrior best;
  double most = -std::numeric_limits<double>::infinity();
  for (int m = 1; m <= 49; m += 2) {  // the mean 0.02, 0.06, ... 0.98
    const double mean = m / 50.0;
    for (int k = -10; k <= 14; ++k) {  // a + b = 2^(k / 2)
      const double sum = std::exp2(k / 2.0), a = mean * sum, b = (1 - mean) * sum;
      const double beta_ab = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
      double log_likelihood = -double(k * k) / 32;  // the prior on log2(a + b) = k / 2: N(0, 2^2)
      // ... and the counts' likelihood, without the binomial coefficients (the same at every (a, b))
      for (const auto& [count, n] : counts) {
        const auto [bounced, done] = count;
        log_likelihood += n * (std::lgamma(bounced + a) + std::lgamma(done - bounced + b) - std::lgamma(done + a + b) -
                               beta_ab);
      }
      if (log_likelihood > most) most = log_likelihood, best = {a, b, int(cases.size())};
    }
  }
  return best;
}

}  // namespace talus::common
