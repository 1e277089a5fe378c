// The local bouncing rule of MODEL.md 5.3 on hand-made inputs, in both of its forms (numbers as
// the engine holds them, JSON as the store holds them): they must agree.
#include <gtest/gtest.h>

#include <cmath>

#include "common/bouncing.h"

using namespace talus::common;
using nlohmann::json;

namespace {

bool both(double t_prime, const std::vector<double>& f, double w, double alpha) {
  const bool numbers = local_bounce(t_prime, f, w, alpha);
  const bool stored = local_bounce(json{{"t_prime", t_prime}, {"window_forces", f}, {"weight", w}}, alpha);
  EXPECT_EQ(numbers, stored);
  return numbers;
}

}  // namespace

TEST(Bouncing, SmallestWindowAgainstAlphaW) {
  EXPECT_TRUE(both(0.01, {50, 15}, 100, 0.2));    // min 15 <= 20
  EXPECT_FALSE(both(0.01, {50, 25}, 100, 0.2));   // min 25 > 20
  EXPECT_TRUE(both(0.01, {50, 25}, 100, 0.25));   // any alpha_cri from the same inputs
  EXPECT_TRUE(both(0.01, {20}, 100, 0.2));        // equality bounces
  EXPECT_TRUE(both(0.01, {-5, 80}, 100, 0.0));    // the boulder clear of the medium: F <= 0
}

TEST(Bouncing, NoRiseOrNoWindowIsNoBounce) {
  EXPECT_FALSE(both(-1, {0}, 100, 0.2));   // V_boul never positive
  EXPECT_FALSE(both(0.01, {}, 100, 0.2));  // no window after t'
}

TEST(Bouncing, NonFiniteWindowsAreIgnored) {
  EXPECT_TRUE(local_bounce(0.01, {std::nan(""), 10}, 100, 0.2));
  EXPECT_FALSE(local_bounce(0.01, {std::nan("")}, 100, 0.2));
  // Stored as JSON, a non-finite average is null.
  EXPECT_TRUE(local_bounce(json{{"t_prime", 0.01}, {"window_forces", {nullptr, 10}}, {"weight", 100}}, 0.2));
  EXPECT_FALSE(local_bounce(json{{"t_prime", 0.01}}, 0.2));  // inputs missing
  EXPECT_FALSE(local_bounce(json(nullptr), 0.2));
}
