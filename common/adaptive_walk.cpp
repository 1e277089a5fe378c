// The exact walk of an adaptive case over (done, bounced) (adaptive_walk.h).
#include "adaptive_walk.h"

#include <cmath>
#include <stdexcept>

#include "bouncing.h"
#include "verdict_confidence.h"

namespace talus::common {

AdaptiveVerdict adaptive_verdict(int bounced, int done, int to_come, int locations, double p_cri) {
  if (verdict_confidence(bounced, done, locations, p_cri).significant.value_or(false)) return AdaptiveVerdict::significant;
  if (done > 0 && to_come > 0 && verdict_settled(bounced, done, to_come, p_cri)) return AdaptiveVerdict::settled;
  return AdaptiveVerdict::open;
}

AdaptiveStop::AdaptiveStop(int locations, double p_cri) : n_(locations) {
  if (locations < 1) throw std::invalid_argument("AdaptiveStop: at least one location");
  stop_.assign(std::size_t(n_ + 1) * std::size_t(n_ + 1), false);
  for (int d = 0; d <= n_; ++d)
    for (int b = 0; b <= d; ++b)
      stop_[std::size_t(d) * std::size_t(n_ + 1) + std::size_t(b)] =
          d == n_ || adaptive_verdict(b, d, n_ - d, n_, p_cri) != AdaptiveVerdict::open;
}

double expected_locations(const AdaptiveStop& rule, int bouncing, int done, int bounced) {
  const int n = rule.locations();
  if (done < 0 || done > n || bounced < 0 || bounced > done || bouncing < bounced || bouncing - bounced > n - done)
    throw std::invalid_argument("expected_locations: no such state");
  // p[b]: the probability of standing at (d, b) not yet stopped, d rising.
  std::vector<double> p(std::size_t(n + 1), 0.0), next(p.size());
  p[std::size_t(bounced)] = 1;
  double expected = 0;
  for (int d = done; d <= n; ++d) {
    std::fill(next.begin(), next.end(), 0.0);
    for (int b = bounced; b <= d; ++b) {
      const double here = p[std::size_t(b)];
      if (here == 0) continue;
      if (rule.stop(d, b)) {
        expected += here * d;
        continue;
      }
      const double up = double(bouncing - b) / double(n - d);  // the next one drawn bounces
      if (up > 0) next[std::size_t(b + 1)] += here * up;
      if (up < 1) next[std::size_t(b)] += here * (1 - up);
    }
    p.swap(next);
  }
  return expected;
}

double expected_locations(const AdaptiveStop& rule, int done, int bounced, const BetaPrior& prior) {
  const int n = rule.locations();
  // Posterior of the bouncing count m over m = bounced .. bounced + (n - done): the remaining
  // n - done locations' bouncing count is beta-binomial(n - done, bounced + a0, done - bounced + b0).
  const int rest = n - done;
  const double a = bounced + prior.a, b = done - bounced + prior.b;
  std::vector<double> w(std::size_t(rest + 1));
  double total = 0;
  for (int j = 0; j <= rest; ++j) {
    w[std::size_t(j)] = std::exp(std::lgamma(rest + 1.0) - std::lgamma(j + 1.0) - std::lgamma(rest - j + 1.0) +
                                 std::lgamma(j + a) + std::lgamma(rest - j + b) - std::lgamma(rest + a + b) -
                                 (std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b)));
    total += w[std::size_t(j)];
  }
  double expected = 0;
  for (int j = 0; j <= rest; ++j) expected += w[std::size_t(j)] / total * expected_locations(rule, bounced + j, done, bounced);
  return expected;
}

}  // namespace talus::common
