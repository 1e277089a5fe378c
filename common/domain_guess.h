// The automatic domain's first box (fidelity.domain = "auto", README "Automatic domain"): the
// side L = margin c T of the lateral boundary check of MODEL.md 5.2 ((L / H) t_a > T_imp, i.e.
// L > c T_imp with c = H / t_a) taken with a wave speed and an impact duration known before the
// run. The engine cuts its first box to it (engine/src/scenes/auto_domain.h: a run that fails the
// check grows it); the cost model prices a run on the auto domain with it before any has run.
#pragma once

namespace talus::common {

// T = kImpactTimeFactor pi sqrt(M_b / k_n): pi sqrt(M_b / k_n) is the contact time of the
// boulder bouncing on one linear spring, k_n that of a boulder-grain contact of R_m; the
// measured T_imp of R_b = 2 R_m and of the 1.17 m reference boulder are about 1.6 times that.
// (The wave speed c = sqrt(E_n / rho_g) is within 20 % of the wave speeds measured on the
// default medium.)
inline constexpr double kImpactTimeFactor = 1.6;
// The smallest first guess: the boulder's diameter plus this many R_m, a few grains each side
// of the boulder, so a tiny T guess still leaves grains under its whole footprint.
inline constexpr double kMinSideRadii = 10;

// The crop of a box (engine/src/scenes/auto_domain.h crop) keeps, around the free region of side L,
// a band this many largest-grain radii wide whose grains stay fixed where the bed had them: the
// neighbours that confined the free grains' column (every neighbour of a free grain lies wholly
// within one largest diameter of the region). The box's walls stand at the band's outer edge, so
// a box of free side L is L + 2 kFixedBandRadii R_max wide.
inline constexpr double kFixedBandRadii = 2;

// What the first box depends on: the medium's E_n and grain density, R_m, the boulder's radius
// and density, k_n of a boulder-grain contact of R_m (the caller's contact law) and the margin.
struct BoxGuess {
  double normal_modulus = 0;  // E_n [Pa]
  double grain_density = 0;   // rho_g [kg/m3]
  double mean_radius = 0;     // R_m [m]
  double boulder_radius = 0;  // R_b [m]
  double boulder_density = 0; // rho_b [kg/m3] (M_b of a sphere of R_b)
  double kn = 0;              // [N/m]
  double margin = 0;          // fidelity.domain_margin
};

// [m] max(margin c T, 2 R_b + kMinSideRadii R_m).
double first_box_side(const BoxGuess& g);

}  // namespace talus::common
