// Material constants of a body (MODEL.md 1 and 2).
#pragma once

namespace talus {

struct Material {
  double density = 2700;           // rho [kg/m3]
  double normal_modulus = 2e8;     // E_n [Pa], local normal modulus
  double stiffness_ratio = 0.3;    // alpha = E_s / E_n
  double friction_deg = 45;        // phi, local friction angle
  double rolling_stiffness = 0.01; // beta, for bending and twisting
  double rolling_limit = 0.5;      // eta, elastic limit of bending and twisting
  bool twisting = true;            // false: no twisting moment (peer benchmarks only; MODEL.md has it)

  // The calibrated impact set of MODEL.md 2 (angular Ticino sand).
  static Material impact() { return {}; }
  // The deposition set of MODEL.md 5.1: phi = 10 deg, no rolling resistance.
  static Material deposition() {
    Material m;
    m.friction_deg = 10;
    m.rolling_stiffness = 0;
    m.rolling_limit = 0;
    return m;
  }
};

}  // namespace talus
