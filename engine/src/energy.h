// Energy bookkeeping (MODEL.md 4), over the whole sample, any sub-volume, or every part of a
// partition at once (the crowns of MODEL.md 5.6: scenes/energy_propagation.h).
//
// Read after a step, the state holds x(t + dt), v(t + dt/2) and the contact forces of time t.
// Every term is evaluated at time t: x(t) = x(t + dt) - v(t + dt/2) dt and the synchronised
// velocity v(t) = v(t + dt/2) - (F(t)/m + g) dt/2, so that E_t is conserved to second order.
//
// Where a term is booked: a body's kinetic and gravity energy, and its cumulative plastic work
// (kept per body, Bodies::dissipated: half of each contact's to each body of a pair, all of a
// wall contact's to its body), with the part of its centre x(t); a contact's elastic energy
// and its counts (contacts, sliding, rolling) with the part of its contact point (MODEL.md 2:
// on the normal, r_A - u_n/2 from A's centre; at a wall, on the wall side of the body). So a
// part's plastic work is that of the bodies now in it, wherever it was done.
// Coordination of a part: contacts with any partner (grain, boulder, wall, wherever it is) of
// the grains centred in it, per such grain.
#pragma once
#include <cstddef>
#include <functional>
#include <vector>

#include "vec.h"

namespace talus {

class World;

// A sub-volume: bodies count when their centre is inside, contacts when their contact point is.
using Region = std::function<bool(const Vec3&)>;
// A partition: the part, in [0, parts), of a body centre or contact point.
using PartOf = std::function<std::size_t(const Vec3&)>;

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

// One pass over bodies and contacts, every part at once; each part's sums in body and contact
// order whatever the thread count. Throws std::out_of_range when part_of leaves [0, parts).
std::vector<Energy> measure_energy_parts(const World& world, const PartOf& part_of, std::size_t parts);

// The whole world, or the region (measure_energy_parts on {inside, outside}).
Energy measure_energy(const World& world, const Region& region = {});

}  // namespace talus
