// The Mohr-Coulomb envelope (common/mohr_coulomb.h) on hand-made peaks: circles built from a known
// friction angle and cohesion, sigma_1 = sigma_3 N + 2 c sqrt(N) with N = (1 + sin phi) / (1 - sin
// phi) (the circle tangent to tau = c + sigma tan phi), are fitted back to that phi and c.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/mohr_coulomb.h"

using talus::common::fit_envelope;
using talus::common::friction_angle_deg;
using talus::common::MohrCircle;

namespace {

// The circle at sigma_3 tangent to the envelope of phi [deg] and c [Pa].
MohrCircle tangent_circle(double sigma_3, double phi_deg, double c) {
  const double s = std::sin(phi_deg * std::numbers::pi / 180), n = (1 + s) / (1 - s);
  return {sigma_3, sigma_3 * n + 2 * c * std::sqrt(n)};
}

}  // namespace

TEST(MohrCoulomb, CirclesOfAKnownEnvelopeGiveItsFrictionAndCohesion) {
  const auto e = fit_envelope({tangent_circle(1e5, 35, 2e4), tangent_circle(2e5, 35, 2e4), tangent_circle(3e5, 35, 2e4)});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->circles, 3u);
  ASSERT_TRUE(e->friction_deg && e->cohesion && e->r2);
  EXPECT_NEAR(*e->friction_deg, 35, 1e-9);
  EXPECT_NEAR(*e->cohesion, 2e4, 1e-6);
  EXPECT_NEAR(*e->r2, 1, 1e-12);
  // Through the origin the cohesion's strength goes into a larger angle.
  EXPECT_GT(e->friction_deg_origin, 35);
}

TEST(MohrCoulomb, ThreeCirclesThroughTheOriginAtThirtyDegrees) {
  // phi = 30 deg, c = 0: N = 3, so sigma_1 = 3 sigma_3 at every pressure.
  const auto e = fit_envelope({{1e5, 3e5}, {2e5, 6e5}, {3e5, 9e5}});
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->friction_deg_origin, 30, 1e-9);
  ASSERT_TRUE(e->friction_deg && e->cohesion && e->r2);
  EXPECT_NEAR(*e->friction_deg, 30, 1e-9);
  EXPECT_NEAR(*e->cohesion, 0, 1e-6);
  EXPECT_NEAR(*e->r2, 1, 1e-12);
}

TEST(MohrCoulomb, OneCircleGivesOnlyTheAngleThroughTheOrigin) {
  const auto e = fit_envelope({{1e5, 3e5}});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->circles, 1u);
  EXPECT_NEAR(e->friction_deg_origin, 30, 1e-9);  // sin phi = (3 - 1) / (3 + 1)
  EXPECT_NEAR(e->friction_deg_origin, *friction_angle_deg(3e5, 1e5), 1e-12);
  EXPECT_FALSE(e->friction_deg);
  EXPECT_FALSE(e->cohesion);
  EXPECT_FALSE(e->r2);
}

TEST(MohrCoulomb, TwoCirclesHaveAFreeFitButNoR2) {
  const auto e = fit_envelope({tangent_circle(1e5, 40, 1e4), tangent_circle(3e5, 40, 1e4)});
  ASSERT_TRUE(e && e->friction_deg && e->cohesion);
  EXPECT_NEAR(*e->friction_deg, 40, 1e-9);
  EXPECT_NEAR(*e->cohesion, 1e4, 1e-6);
  EXPECT_FALSE(e->r2);
}

TEST(MohrCoulomb, DegenerateInputHasNoEnvelopeOrNoFreeFit) {
  EXPECT_FALSE(fit_envelope({}));
  // A circle with t >= s (sigma_3 <= 0): no angle below 90 deg.
  EXPECT_FALSE(fit_envelope({{-1e5, 1e5}}));
  EXPECT_FALSE(fit_envelope({{0, 0}}));
  // sigma_1 < sigma_3 (extension): a negative angle, none in [0, 90).
  EXPECT_FALSE(fit_envelope({{2e5, 1e5}}));
  // Two tests at the same peak: one s, no slope to fit.
  const auto same = fit_envelope({{1e5, 3e5}, {1e5, 3e5}});
  ASSERT_TRUE(same);
  EXPECT_NEAR(same->friction_deg_origin, 30, 1e-9);
  EXPECT_FALSE(same->friction_deg);
  EXPECT_FALSE(same->cohesion);
}
