// Energy bookkeeping (MODEL.md 4), over the whole sample or any sub-volume.
//
// Read after a step, the state holds x(t + dt), v(t + dt/2) and the contact forces of time t.
// Every term is evaluated at time t: x(t) = x(t + dt) - v(t + dt/2) dt and the synchronised
// velocity v(t) = v(t + dt/2) - (F(t)/m + g) dt/2, so that E_t is conserved to second order.
#pragma once
#include <cstddef>
#include <functional>

#include "vec.h"

namespace talus {

class World;

// A sub-volume: bodies count when their centre is inside, contacts when their contact point is.
using Region = std::function<bool(const Vec3&)>;

struct Energy {
  double ek = 0;    // grains: sum 1/2 m v^2 + 1/2 I omega^2
  double ekb = 0;   // boulders
  double es = 0;    // elastic energy stored in the contacts
  double emgh = 0;  // gravity potential, grains and boulders (-m g.x, zero at z = 0)
  double eds = 0, edb = 0, edt = 0;  // cumulative plastic work: sliding, bending, twisting
  std::size_t grains = 0;
  std::size_t contacts = 0, sliding = 0, rolling = 0;  // rolling: at the bending or twisting limit
  double coordination = 0;  // mean number of contacts of a grain (any partner)

  double ed() const { return eds + edb + edt; }
  double total() const { return ek + ekb + es + emgh + ed(); }
};

Energy measure_energy(const World& world, const Region& region = {});

}  // namespace talus
