// The automatic lateral extent of an impact (fidelity.domain = "auto", README "Automatic
// domain"): the smallest box around the impact location that passes the lateral boundary check
// of MODEL.md 5.2, (L / H) t_a > T_imp, i.e. L > c T_imp with c = H / t_a, times a margin.
//  - First guess: L = margin c T with a wave speed and an impact duration known before the run
//    (kImpactTimeFactor below), at least kMinSideRadii R_m wider than the boulder.
//  - A run that fails the check is redone in the box its own t_a and T_imp call for, and at
//    least kGrowth times wider; the whole sample's box is the upper bound (then the run is the
//    fixed-box one).
// The box is a crop of the prepared sample, centred on the location (crop()).
#pragma once
#include <functional>

#include "scenes/impact.h"

namespace talus {

// T = kImpactTimeFactor pi sqrt(M_b / k_n): pi sqrt(M_b / k_n) is the contact time of the
// boulder bouncing on one linear spring, k_n that of a boulder-grain contact of R_m; the
// measured T_imp of R_b = 2 R_m and of the 1.17 m reference boulder are about 1.6 times that.
// (The wave speed c = sqrt(E_n / rho_g) of the first guess is within 20 % of the wave speeds
// measured on the default medium.)
inline constexpr double kImpactTimeFactor = 1.6;
// The smallest first guess: the boulder's diameter plus this many R_m, a few grains each side
// of the boulder, so a tiny T guess still leaves grains under its whole footprint.
inline constexpr double kMinSideRadii = 10;
// A failed box grows at least by this factor (when its run measured no t_a or T_imp to size the
// next one from), so the search ends after a few boxes.
inline constexpr double kGrowth = 1.5;

// The impact run on one box: the scene (its boulder located in the box's frame) and the sample.
using ImpactInBox = std::function<ImpactResult(const ImpactSpec& spec, const Sample& sample)>;

// Runs `run` on boxes of growing size until one passes the lateral check (or is the whole
// sample); the result says auto_domain and how many boxes were tried.
ImpactResult run_in_auto_domain(const ImpactSpec& spec, const Sample& sample, const ImpactInBox& run);

// The part of a sample inside a square (2D: a segment) of side L centred on (cx, cy): grains
// lying wholly inside, shifted so the new box starts at 0; its walls stand at the cut.
Sample crop(const Sample& sample, double cx, double cy, double L);

}  // namespace talus
