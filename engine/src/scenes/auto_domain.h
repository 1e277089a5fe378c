// The automatic lateral extent of an impact (fidelity.domain = "auto", README "Automatic
// domain"): the smallest box around the impact location that passes the lateral boundary check
// of MODEL.md 5.2, (L / H) t_a > T_imp, i.e. L > c T_imp with c = H / t_a, times a margin.
//  - First guess: common::first_box_side (common/domain_guess.h), the side the cost model also
//    prices a run with.
//  - A run that fails the check is redone in the box its own t_a and T_imp call for, and at
//    least kGrowth times wider; the whole sample's box is the upper bound (then the run is the
//    fixed-box one).
// The box is a crop of the prepared sample, centred on the location (crop()); L is its free
// side, inside the fixed bands along its walls.
#pragma once
#include <functional>

#include "scenes/impact.h"

namespace talus {

// A failed box grows at least by this factor (when its run measured no t_a or T_imp to size the
// next one from), so the search ends after a few boxes.
inline constexpr double kGrowth = 1.5;

// The impact run on one box: the scene (its boulder located in the box's frame) and the sample.
using ImpactInBox = std::function<ImpactResult(const ImpactSpec& spec, const Sample& sample)>;

// Runs `run` on boxes of growing size until one passes the lateral check (or is the whole
// sample); the result says auto_domain and how many boxes were tried.
ImpactResult run_in_auto_domain(const ImpactSpec& spec, const Sample& sample, const ImpactInBox& run);

// The part of a sample around a square (2D: a segment) of free side L centred on (cx, cy): the
// grains lying wholly inside it, free, and those of a band common::kFixedBandRadii largest radii
// wide around it, fixed where they lay (Sample::fixed, fixed_band), so the free column keeps the
// neighbours that confined it in the bed; shifted so the new box starts at 0, its walls at the
// band's outer edge (side L + 2 band). A crop with its edge grains simply gone is not at rest:
// on a 10 m deep bed the column unloads and flows into the gaps (README "Automatic fidelity").
Sample crop(const Sample& sample, double cx, double cy, double L);

}  // namespace talus
