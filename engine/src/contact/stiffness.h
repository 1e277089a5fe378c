// Pair constants of a contact (MODEL.md 2, "Stiffnesses of a sphere-sphere contact").
#pragma once
#include "material.h"

namespace talus {

struct PairConstants {
  double kn = 0;    // normal stiffness [N/m]
  double ks = 0;    // shear stiffness [N/m]
  double kb = 0;    // bending (rolling) stiffness [N m/rad]
  double kt = 0;    // twisting stiffness [N m/rad]
  double mu = 0;    // Coulomb friction coefficient
  double eta = 0;   // elastic limit of the moments per unit normal force [m]
};

// Sphere A (radius ra) against sphere B (radius rb). A wall is a sphere B with rb := ra;
// with_moments = false gives a contact that carries no bending or twisting moment.
PairConstants pair_constants(const Material& a, double ra, const Material& b, double rb,
                             bool with_moments = true);

}  // namespace talus
