// What a case's bounce probability is believed to be before its own locations say: a Beta law,
// the prior of the adaptive walk's expected locations (adaptive_walk.h). Jeffreys's Beta(1/2, 1/2)
// when nothing is known; fitted to a store's cases when it holds enough of them (a diagram's cells
// mostly all bounce or none, which a fitted law with a + b well below 1 says, and Jeffreys's only
// in part).
#pragma once
#include <utility>
#include <vector>

namespace talus::common {

struct BetaPrior {
  double a = 0.5, b = 0.5;
  int cases = 0;  // the cases it was fitted to; 0: Jeffreys's, fitted to none
};

// Fewer cases than this fit no law: Jeffreys's stays.
inline constexpr int kBouncePriorCases = 10;

// The Beta(a, b) that makes these cases' counts, (bounced, done) each, most likely, each count
// beta-binomial(done, a, b) (a case's locations stopped adaptively or not: the likelihood of its
// count is the same whatever rule stopped it), searched on a grid of the mean a / (a + b) in
// 0.02..0.98 and a + b in 2^-5..2^7, with a weak log-normal prior on a + b about Jeffreys's 1
// (sd 2 in log2): counts that cannot tell a + b (one location a case) leave it there; Jeffreys's
// with fewer than kBouncePriorCases cases.
BetaPrior fit_bounce_prior(const std::vector<std::pair<int, int>>& cases);

}  // namespace talus::common
