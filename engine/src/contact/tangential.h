// Tangential sub-model: incremental shear spring with a Coulomb limit (MODEL.md 2),
//   du_s = (v - (v.n) n) dt,   dF_s = -k_s du_s,   |F_s| <= mu F_n.
#pragma once
#include "contact/contact.h"
#include "contact/plastic.h"

namespace talus {

// v_rel: velocity of B's contact point relative to A's; fn_before: the last step's normal force.
// Returns the plastic (sliding) work.
inline double update_shear(Contact& c, const Vec3& v_rel, double fn, double fn_before, double dt,
                           bool& sliding) {
  const Vec3 du = (v_rel - v_rel.dot(c.n) * c.n) * dt;
  return plastic_update(c.fs, -c.k.ks * du, c.k.mu * fn, c.k.mu * fn_before, c.k.ks, sliding);
}

}  // namespace talus
