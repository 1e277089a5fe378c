// Small builders shared by the engine tests.
#pragma once
#include <cmath>
#include <numbers>

#include "energy.h"
#include "world.h"

namespace talus::test {

inline double sphere_mass(double r, double rho = 2700) {
  return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// A world with one material and no gravity unless asked.
inline World make_world(const Material& m = Material::impact(), int dimension = 3,
                        Vec3 gravity = Vec3::Zero()) {
  Settings s;
  s.dimension = dimension;
  s.gravity = gravity;
  s.threads = 1;
  World w(s);
  w.add_material(m);
  return w;
}

inline Material frictionless() {
  Material m;
  m.friction_deg = 0;
  m.rolling_stiffness = 0;
  m.rolling_limit = 0;
  return m;
}

}  // namespace talus::test
