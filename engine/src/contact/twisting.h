// Twisting sub-model: elastic-plastic moment about the normal (MODEL.md 2),
//   dtheta_tw = (dtheta.n) n,   dM_tw = -k_tw dtheta_tw,   |M_tw| <= eta_tw F_n.
// M_tw stays along n, so it is kept as the scalar mt (M_tw = mt n).
#pragma once
#include "contact/contact.h"
#include "contact/plastic.h"

namespace talus {

inline double update_twisting(Contact& c, const Vec3& dtheta, double fn, double fn_before,
                              bool& yielded) {
  yielded = false;
  if (c.k.kt <= 0) return 0;
  return plastic_update(c.mt, -c.k.kt * dtheta.dot(c.n), c.k.eta * fn, c.k.eta * fn_before,
                        c.k.kt, yielded);
}

}  // namespace talus
