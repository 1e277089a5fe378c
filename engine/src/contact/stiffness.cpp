// Pair constants of a contact (stiffness.h, MODEL.md 2).
#include "contact/stiffness.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus {

namespace {
// Series combination of two local moduli over the two radii: 2 E_A r_A E_B r_B / (E_A r_A + E_B r_B).
double series(double ea, double ra, double eb, double rb) {
  const double a = ea * ra, b = eb * rb;
  return (a + b) > 0 ? 2 * a * b / (a + b) : 0.0;
}
}  // namespace

PairConstants pair_constants(const Material& a, double ra, const Material& b, double rb,
                             bool with_moments) {
  PairConstants k;
  k.kn = series(a.normal_modulus, ra, b.normal_modulus, rb);
  k.ks = series(a.stiffness_ratio * a.normal_modulus, ra, b.stiffness_ratio * b.normal_modulus, rb);
  const double phi = std::min(a.friction_deg, b.friction_deg) * std::numbers::pi / 180.0;
  k.mu = std::tan(phi);
  if (with_moments) {
    // The bending and twisting coefficients of a pair: the smaller of the two bodies' (equal in
    // the usual one-material case, where this is MODEL.md's beta k_s r_A r_B).
    const double beta = std::min(a.rolling_stiffness, b.rolling_stiffness);
    k.kb = beta * k.ks * ra * rb;
    k.kt = a.twisting && b.twisting ? k.kb : 0.0;  // twisting.h: k_tw = 0 has no moment
    k.eta = std::min(a.rolling_limit * ra, b.rolling_limit * rb);
  }
  return k;
}

}  // namespace talus
