// The quasi-static triaxial test (MODEL.md 5.8), biaxial in 2D: a poly-disperse sample in six
// rigid frictionless walls (2D: four), compacted isotropically to sigma_3 by radius growth with
// the walls fixed and friction and rolling resistance off, then sheared with the contact law under
// test: the axial walls (z) close at a constant rate while the lateral ones are servo-controlled
// at sigma_3. No gravity; Newton damping on in both stages (MODEL.md 3 allows it here). The
// result's vocabulary is common/triaxial.h's.
//
// Choices where MODEL.md is silent (README "Calibration"):
//  - The box is a cube (2D: a square) sized so that the drawn radii would fill it at a packing
//    fraction of 0.62 (2D 0.82); the grains start on a jittered lattice at a fraction of their
//    radii and grow until the walls feel sigma_3, so the final radii differ from the drawn ones by
//    radius_scale (reported).
//  - Growth, per control cycle (one wave crossing of the box; the stresses are the cycle's means):
//    until a network forms (coordination 1), 4 x 0.1 sigma_3 / E_n per step (at least 2e-5), at
//    most 2 % a cycle;
//    then half the growth that the network's measured response (mean stress per relative growth
//    over the last cycle, between a hundredth of and the affine dp = Z E_n phi dr/r / (2 pi),
//    about 0.6 E_n dr/r) says brings the mean stress to sigma_3, at most what would add 2 sigma_3
//    to an affine network, none within the tolerance. Then the walls, servo-controlled as in the
//    shear, even out the axes of a small sample (several per cent apart at the mean) with the
//    radii held. Compacted: every axis within `compaction_tolerance` of sigma_3 and the mean
//    out-of-balance force below 2 % of the mean contact normal force (a frictionless packing
//    creeps: 1 % took twice the steps for nothing the shear keeps).
//  - Servo: each lateral wall moves by 0.25 of the displacement its contacts' stiffness says
//    would bring its stress to sigma_3 plus an integral term (0.005 of those per step, so that a
//    wall that must keep moving holds sigma_3 without a standing error), at most 5 x rate x L_0
//    per second.
//  - 2D stresses are per unit depth of one mean grain diameter 2 R_m.
//  - Coordination counts every touching contact, walls included: (2 pairs + wall contacts) / N.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "material.h"
#include "scenes/medium.h"

namespace talus {

struct TriaxialSpec {
  Medium medium;                     // dimension, radius law, density, seed (the box is the test's)
  Material contact;                  // the law under test (shear stage)
  int grains = 10000;
  double confining_pressure = 1e5;   // sigma_3 [Pa]
  double strain_rate = 0.01;         // [1/s]
  double max_axial_strain = 0.1;
  double damping = 0.2;              // Newton lambda
  double compaction_tolerance = 0.01;
  double series_strain = 5e-4;
  double time_step_factor = 0.2;     // f in dt = f t_crit (the scene's fidelity.time_step_factor)
  int threads = 0;
};

struct TriaxialCompaction {
  double mean_stress = 0;     // [Pa]
  double stress_error = 0;    // largest |sigma_ii / sigma_3 - 1| over the axes
  double porosity = 0;
  double radius_scale = 0;    // final radii / drawn radii
  double time = 0;            // [s]
  std::uint64_t steps = 0;
};

// A row of the series, in common::triaxial::series_columns() order.
struct TriaxialRow {
  double t, axial_strain, q, volumetric_strain, sigma_1, sigma_3, coordination, inertial_number, porosity;
};

struct TriaxialResult {
  TriaxialCompaction compaction;
  std::vector<TriaxialRow> rows;
  std::optional<double> young_modulus;     // nullopt: the shear ended before kYoungStrain
  std::string young_modulus_reason;
  double sigma3_max_deviation = 0;         // over rows with eps_1 >= kConfinementFromStrain
  double max_inertial_number = 0;
  // Run info.
  double dt = 0;
  std::uint64_t steps = 0;                 // compaction and shear
  double time = 0;                         // simulated, both stages [s]
  double particle_steps = 0;
  double wall = 0;                         // [s]
  int threads = 1;
};

// The derived strength of a test (MODEL.md 5.8), from its rows.
struct TriaxialPeak {
  std::size_t row = 0;                     // of the largest q
  double friction_deg = 0;                 // at that row
  std::optional<double> dilatancy_deg;     // largest over the shear; nullopt with fewer rows than the slope window
  double dilatancy_axial_strain = 0;
};
// The slope of volumetric against axial strain is fitted over a window of this much axial strain
// centred on each row.
inline constexpr double kDilatancyWindow = 0.01;
TriaxialPeak triaxial_peak(const std::vector<TriaxialRow>& rows);

struct TriaxialProgress {
  const char* stage;  // "compaction" or "shear"
  double time, fraction, particle_steps_per_s;
};

// Throws Cancelled when `cancel` turns true, Unstable / OutsideValidity as the world does, and
// std::runtime_error when compaction does not converge within its step budget.
TriaxialResult run_triaxial(const TriaxialSpec& spec,
                            const std::function<void(const TriaxialProgress&)>& progress = {},
                            const std::atomic<bool>* cancel = nullptr);

}  // namespace talus
