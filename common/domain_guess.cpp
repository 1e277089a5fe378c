// The automatic domain's first box (domain_guess.h).
#include "common/domain_guess.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus::common {

double first_box_side(const BoxGuess& g) {
  const double R = g.boulder_radius;
  const double mass = g.boulder_density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double c = std::sqrt(g.normal_modulus / g.grain_density);
  // margin x c x T, kept as one product in this order.
  const double L = g.margin * c * kImpactTimeFactor * std::numbers::pi * std::sqrt(mass / g.kn);
  return std::max(L, 2 * g.boulder_radius + kMinSideRadii * g.mean_radius);
}

}  // namespace talus::common
