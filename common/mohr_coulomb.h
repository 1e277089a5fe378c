// Strength of a granular sample in triaxial (or biaxial) compression (MODEL.md 5.8): the friction
// angle of one test, the Mohr-Coulomb envelope over tests at several confining pressures, and the
// dilatancy angle. Compression positive; sigma_1 the axial stress, sigma_3 the confining one.
#pragma once
#include <optional>
#include <vector>

namespace talus::common {

// sin phi = (sigma_1 - sigma_3) / (sigma_1 + sigma_3): the angle of the line through the origin
// tangent to the test's Mohr circle [deg]; nullopt when sigma_1 + sigma_3 <= 0.
std::optional<double> friction_angle_deg(double sigma_1, double sigma_3);

// Dilatancy angle of axisymmetric compression from the slope of volumetric against axial strain
// (compression positive): sin psi = (d eps_v / d eps_1) / (d eps_v / d eps_1 - 2) [deg]; positive
// when the sample dilates (slope < 0), negative when it contracts; -90 from slope 1 on.
double dilatancy_angle_deg(double slope);

struct MohrCircle {
  double sigma_3 = 0, sigma_1 = 0;  // at the peak of a test [Pa]
};

// The envelope tau = c + sigma tan(phi), fitted by least squares on the circles' tops in
// s = (sigma_1 + sigma_3)/2, t = (sigma_1 - sigma_3)/2 (t = s sin phi + c cos phi; a line tangent to
// every circle when they are consistent), with and without cohesion.
struct Envelope {
  std::size_t circles = 0;
  double friction_deg_origin = 0;        // c = 0 (cohesionless): sin phi = sum(s t) / sum(s^2)
  std::optional<double> friction_deg;    // free fit; nullopt with fewer than two distinct s
  std::optional<double> cohesion;        // [Pa], with friction_deg
  std::optional<double> r2;              // of the free fit in (s, t); nullopt with two circles
};

// nullopt without a circle or when no angle in [0, 90) deg fits (t >= s, or t < 0).
std::optional<Envelope> fit_envelope(const std::vector<MohrCircle>& circles);

}  // namespace talus::common
