// The contact frame turns with the bodies: tangential history (shear force, bending moment) is
// carried along by the rotation that takes the old normal onto the new one, plus the common spin
// of the two bodies about the normal (as Yade's ScGeom does), then kept exactly tangential.
#pragma once
#include "vec.h"

namespace talus {

// n_old, n_new unit normals; spin_angle = dt (omega_A + omega_B) . n / 2.
inline void rotate_with_frame(Vec3& v, const Vec3& n_old, const Vec3& n_new, double spin_angle) {
  const Vec3 k = n_old.cross(n_new);  // |k| = sin of the turn
  const double c = n_old.dot(n_new);  // cos of the turn
  if (c > -0.5) v = c * v + k.cross(v) + (k.dot(v) / (1 + c)) * k;  // Rodrigues, exact
  v = (1 - 0.5 * spin_angle * spin_angle) * (v + spin_angle * n_new.cross(v));  // |v| kept to O(a^4)
  v -= v.dot(n_new) * n_new;
}

}  // namespace talus
