// The energy balance guard (stability.h); the step loop's own guards are in world.cpp.
#include "stability.h"

#include <cmath>
#include <sstream>

#include "energy.h"
#include "world.h"

namespace talus {

EnergyGuard::EnergyGuard(const World& world, double scale, double tolerance, std::string scale_name,
                         std::string context)
    : e0_(measure_energy(world).total()),
      scale_(scale),
      tolerance_(tolerance),
      scale_name_(std::move(scale_name)),
      context_(std::move(context)) {}

double EnergyGuard::check(const World& world) { return check(world, measure_energy(world)); }

double EnergyGuard::check(const World& world, const Energy& now) {
  const double drift = std::abs(now.total() - e0_) / scale_;
  worst_ = std::max(worst_, drift);
  if (!(drift <= tolerance_)) {
    std::ostringstream msg;
    msg << "unstable at t = " << world.time() - world.dt() << " s: energy balance drift "
        << drift * 100 << " % of " << scale_name_ << " exceeds the tolerance " << tolerance_ * 100
        << " %";
    if (!context_.empty()) msg << " (" << context_ << ")";
    throw Unstable(msg.str());
  }
  return drift;
}

}  // namespace talus
