// Mohr-Coulomb strength of triaxial tests (mohr_coulomb.h).
#include "mohr_coulomb.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus::common {

namespace {
constexpr double kDeg = 180 / std::numbers::pi;
}

std::optional<double> friction_angle_deg(double sigma_1, double sigma_3) {
  if (!(sigma_1 + sigma_3 > 0)) return std::nullopt;
  const double s = (sigma_1 - sigma_3) / (sigma_1 + sigma_3);
  return std::asin(std::clamp(s, -1.0, 1.0)) * kDeg;
}

double dilatancy_angle_deg(double slope) {
  if (slope >= 1) return -90;  // contracting at least as fast as it shortens: the formula's limit
  return std::asin(std::clamp(slope / (slope - 2), -1.0, 1.0)) * kDeg;
}

std::optional<Envelope> fit_envelope(const std::vector<MohrCircle>& circles) {
  if (circles.empty()) return std::nullopt;
  const double n = double(circles.size());
  double ss = 0, st = 0, s_mean = 0, t_mean = 0;
  for (const MohrCircle& c : circles) {
    const double s = 0.5 * (c.sigma_1 + c.sigma_3), t = 0.5 * (c.sigma_1 - c.sigma_3);
    ss += s * s;
    st += s * t;
    s_mean += s / n;
    t_mean += t / n;
  }
  if (!(ss > 0)) return std::nullopt;
  const double sin_origin = st / ss;
  if (!(sin_origin >= 0 && sin_origin < 1)) return std::nullopt;
  Envelope e;
  e.circles = circles.size();
  e.friction_deg_origin = std::asin(sin_origin) * kDeg;
  double sxx = 0, sxy = 0, syy = 0;
  for (const MohrCircle& c : circles) {
    const double ds = 0.5 * (c.sigma_1 + c.sigma_3) - s_mean, dt = 0.5 * (c.sigma_1 - c.sigma_3) - t_mean;
    sxx += ds * ds;
    sxy += ds * dt;
    syy += dt * dt;
  }
  // Distinct confining pressures give distinct s; a spread below 1e-9 of the mean is none.
  if (circles.size() >= 2 && sxx > 1e-18 * s_mean * s_mean) {
    const double b = sxy / sxx;
    if (b >= 0 && b < 1) {
      const double phi = std::asin(b);
      e.friction_deg = phi * kDeg;
      e.cohesion = (t_mean - b * s_mean) / std::cos(phi);
      if (circles.size() >= 3) e.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
    }
  }
  return e;
}

}  // namespace talus::common
