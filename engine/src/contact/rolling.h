// Rolling (bending) sub-model: elastic-plastic moment (MODEL.md 2),
//   dtheta_b = dtheta - (dtheta.n) n,   dM_b = -k_b dtheta_b,   |M_b| <= eta_b F_n.
#pragma once
#include "contact/contact.h"
#include "contact/plastic.h"

namespace talus {

// dtheta = (omega_B - omega_A) dt. Returns the plastic (bending) work.
inline double update_bending(Contact& c, const Vec3& dtheta, double fn, double fn_before,
                             bool& yielded) {
  yielded = false;
  if (c.k.kb <= 0) return 0;
  return plastic_update(c.mb, -c.k.kb * (dtheta - dtheta.dot(c.n) * c.n), c.k.eta * fn,
                        c.k.eta * fn_before, c.k.kb, yielded);
}

}  // namespace talus
