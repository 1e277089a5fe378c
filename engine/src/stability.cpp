#include "stability.h"

#include <cmath>
#include <sstream>

#include "energy.h"
#include "world.h"

namespace talus {

EnergyGuard::EnergyGuard(const World& world, double scale, double tolerance)
    : e0_(measure_energy(world).total()), scale_(scale), tolerance_(tolerance) {}

double EnergyGuard::check(const World& world) {
  const double drift = std::abs(measure_energy(world).total() - e0_) / scale_;
  worst_ = std::max(worst_, drift);
  if (!(drift <= tolerance_)) {
    std::ostringstream msg;
    msg << "unstable at t = " << world.time() << " s: energy balance drift " << drift * 100
        << " % of the energy scale exceeds the tolerance " << tolerance_ * 100 << " %";
    throw Unstable(msg.str());
  }
  return drift;
}

}  // namespace talus
