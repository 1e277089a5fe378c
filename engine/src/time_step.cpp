// The critical time step (time_step.h): each body against its stiffest possible partner.
#include "time_step.h"

#include <cmath>
#include <limits>

#include "contact/stiffness.h"

namespace talus {

CriticalStep critical_step(const Bodies& B, const std::vector<Wall>& walls,
                           const std::vector<Material>& materials) {
  // Stiffest sphere partner of each material: its largest body (k_n grows with the radii).
  std::vector<double> rmax(materials.size(), 0.0);
  for (std::size_t i = 0; i < B.size(); ++i)
    rmax[B.material[i]] = std::max(rmax[B.material[i]], B.r[i]);

  CriticalStep best;
  best.dt = std::numeric_limits<double>::infinity();
  auto consider = [&](std::size_t i, const PairConstants& k) {
    if (k.kn > 0) {
      const double t = std::sqrt(B.m[i] / k.kn);
      if (t < best.dt) best = {t, i, false, k.kn};
    }
    if (k.kb > 0) {
      const double t = std::sqrt(B.inertia(i) / k.kb);
      if (t < best.dt) best = {t, i, true, k.kb};
    }
  };
  for (std::size_t i = 0; i < B.size(); ++i) {
    if (B.motion[i] != Motion::dynamic) continue;
    const Material& mi = materials[B.material[i]];
    for (std::size_t m = 0; m < materials.size(); ++m)
      if (rmax[m] > 0) consider(i, pair_constants(mi, B.r[i], materials[m], rmax[m]));
    for (const Wall& w : walls)
      consider(i, pair_constants(mi, B.r[i], materials[w.material], B.r[i], w.moments));
  }
  return best;
}

}  // namespace talus
