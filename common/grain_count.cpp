#include "common/grain_count.h"

#include <numbers>

namespace talus::common {

double mean_r2(double mean_radius, double spread) {
  const double a = mean_radius * (1 - spread), b = mean_radius * (1 + spread);
  return b > a ? (b * b * b - a * a * a) / (3 * (b - a)) : a * a;
}

double mean_r3(double mean_radius, double spread) {
  const double a = mean_radius * (1 - spread), b = mean_radius * (1 + spread);
  return b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a;
}

double estimated_grains(int dimension, double length, double width, double thickness, double mean_radius,
                        double spread) {
  constexpr double pi = std::numbers::pi;
  if (dimension == 2) return kSolidFraction2d * length * thickness / (pi * mean_r2(mean_radius, spread));
  return kSolidFraction3d * length * width * thickness / (4.0 / 3.0 * pi * mean_r3(mean_radius, spread));
}

}  // namespace talus::common
