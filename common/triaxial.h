// The vocabulary of a triaxial test's result (MODEL.md 5.8; the engine's
// engine/src/scenes/triaxial.h makes it, talusd's calibration reads it): the series columns, the
// metric names, the checks that make a test quasi-static, and their limits. One home for both.
//
// A `result` message of kind "triaxial" carries
//   metrics: {
//     "confining_pressure": sigma_3 asked [Pa], "grains": N, "dimension": 2 | 3,
//     "porosity": after compaction (1 - solid volume / box volume; 2D: areas),
//     "compaction": {"mean_stress" [Pa], "stress_error": the largest |sigma_ii / sigma_3 - 1|,
//                    "time" [s], "steps", "radius_scale": final radii / drawn radii},
//     "peak_q" [Pa], "peak_axial_strain", "peak_sigma_1" [Pa], "peak_sigma_3" [Pa],
//     "peak_friction_deg": asin((s1 - s3) / (s1 + s3)) at the peak of q,
//     "final_q" [Pa], "final_friction_deg": the same at the last row,
//     "dilatancy_deg": the largest dilatancy angle over the shear (common/mohr_coulomb.h),
//     "dilatancy_axial_strain": where it is,
//     "young_modulus" [Pa]: slope of q against eps_1 by least squares over eps_1 <= kYoungStrain,
//     "max_inertial_number", "sigma3_max_deviation": the largest |sigma_3 held / sigma_3 - 1|
//                    over the shear once eps_1 >= kConfinementFromStrain,
//     "validity": common/validity.h's {"ok", "flags"} with the flags below,
//     "undefined": {name: reason} for each metric that is null (common/metrics.h)
//   }
//   series: the columns of series_columns(), one row every `series_strain` of axial strain,
//           the first row at the start of the shear.
//   run: {"wall", "steps", "dt", "time_step_factor", "threads", "particle_steps", "time"}.
#pragma once
#include <string>
#include <vector>

namespace talus::common::triaxial {

inline constexpr const char* kKind = "triaxial";  // the scene's and the result's kind

// Metric names (metrics.*), those a calibration reads.
inline constexpr const char* kPeakQ = "peak_q";
inline constexpr const char* kPeakAxialStrain = "peak_axial_strain";
inline constexpr const char* kPeakSigma1 = "peak_sigma_1";
inline constexpr const char* kPeakSigma3 = "peak_sigma_3";
inline constexpr const char* kPeakFriction = "peak_friction_deg";
inline constexpr const char* kFinalQ = "final_q";
inline constexpr const char* kFinalFriction = "final_friction_deg";
inline constexpr const char* kDilatancy = "dilatancy_deg";
inline constexpr const char* kDilatancyStrain = "dilatancy_axial_strain";
inline constexpr const char* kYoungModulus = "young_modulus";
inline constexpr const char* kCompactedPorosity = "porosity";
inline constexpr const char* kMaxInertial = "max_inertial_number";
inline constexpr const char* kSigma3Deviation = "sigma3_max_deviation";

// Series columns, in order.
inline constexpr const char* kTime = "t";                        // [s] since the start of the shear
inline constexpr const char* kAxialStrain = "axial_strain";      // eps_1 = 1 - H / H_0
inline constexpr const char* kDeviatoric = "q";                  // sigma_1 - sigma_3 [Pa]
inline constexpr const char* kVolumetricStrain = "volumetric_strain";  // 1 - V / V_0 (compression > 0)
inline constexpr const char* kSigma1 = "sigma_1";                // axial wall stress [Pa]
inline constexpr const char* kSigma3 = "sigma_3";                // lateral wall stress held [Pa]
inline constexpr const char* kCoordination = "coordination";     // (2 grain pairs + wall contacts) / N
inline constexpr const char* kInertialNumber = "inertial_number";  // rate d sqrt(rho / p)
inline constexpr const char* kPorosity = "porosity";
const std::vector<std::string>& series_columns();

// Validity flags of a test (metrics.validity.flags[].name).
inline constexpr const char* kQuasiStatic = "quasi_static";   // max inertial number >= kMaxInertialNumber
inline constexpr const char* kConfinement = "confinement";    // sigma3_max_deviation > kConfinementTolerance

inline constexpr double kMaxInertialNumber = 1e-3;
inline constexpr double kConfinementTolerance = 0.02;
// The servo's start-up: the first rows of the shear, before the lateral walls have answered the
// axial load, are left out of the confinement check.
inline constexpr double kConfinementFromStrain = 1e-3;
// The initial Young's modulus is fitted over this much axial strain.
inline constexpr double kYoungStrain = 1e-3;

}  // namespace talus::common::triaxial
