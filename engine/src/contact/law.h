// The contact law: normal, tangential, rolling and twisting sub-models (MODEL.md 2) applied to
// one contact for one step, given the contact geometry and the relative motion of its bodies.
#pragma once
#include "contact/contact.h"
#include "contact/frame.h"
#include "contact/normal.h"
#include "contact/rolling.h"
#include "contact/tangential.h"
#include "contact/twisting.h"

namespace talus {

struct ContactMotion {
  Vec3 n;          // unit normal from A to B
  double un;       // overlap, > 0
  Vec3 v_rel;      // velocity of B's contact point relative to A's
  Vec3 dtheta;     // (omega_B - omega_A) dt
  double spin;     // dt (omega_A + omega_B).n / 2, the frame's turn about n
};

inline void apply_contact_law(Contact& c, const ContactMotion& m, double dt) {
  // A new contact began within this step: it slipped and turned only for the part of the step
  // since first touch, estimated from the approach (u_n grew from 0 at the approach speed).
  double share = 1;
  if (c.touching()) {
    rotate_with_frame(c.fs, c.n, m.n, m.spin);
    rotate_with_frame(c.mb, c.n, m.n, m.spin);
  } else {
    const double approach = -m.v_rel.dot(m.n) * dt;
    if (approach > m.un) share = m.un / approach;
  }
  const double fn_before = c.touching() ? c.fn() : 0.0;
  c.n = m.n;
  c.un = m.un;
  const double fn = normal_force(c.k.kn, m.un);
  bool sliding, bending, twisting;
  c.work_s = update_shear(c, m.v_rel, fn, fn_before, share * dt, sliding);
  c.work_b = update_bending(c, share * m.dtheta, fn, fn_before, bending);
  c.work_t = update_twisting(c, share * m.dtheta, fn, fn_before, twisting);
  c.state = kTouching | (sliding ? kSliding : 0) | (bending ? kBending : 0) |
            (twisting ? kTwisting : 0);
}

}  // namespace talus
