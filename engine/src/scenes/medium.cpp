#include "scenes/medium.h"

namespace talus {

double Medium::mean_r2() const {
  const double a = min_radius(), b = max_radius();
  return b > a ? (b * b * b - a * a * a) / (3 * (b - a)) : a * a;
}

double Medium::mean_r3() const {
  const double a = min_radius(), b = max_radius();
  return b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a;
}

}  // namespace talus
