// How many locations an adaptive case with locations.mean_tolerance runs before its mean max
// F_boul is known, for the cost model: queue.cpp stops adding locations once the mean's relative
// half-width (stats.h mean_relative_half_width, at the verdicts' confidence) is within the
// tolerance, so a case whose forces spread with s / mean `spread` stops there at about the
// fewest n that meets it; before a result the spread is a prior, then the case's own.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace talus::orch {

// What the mean stop averages: a result's max F_boul, when its metrics have it.
std::optional<double> stop_force(const nlohmann::json& metrics);

// [-] s / mean of a cell's max F_boul over its locations before any result: 0.3 / sqrt(R_b / R_m),
// a fit to the spreads measured over the 3D bed's locations (README "Adaptive locations").
double spread_prior(double radius_rm);

// How much the prior weighs against a case's own forces: as much as this many locations.
inline constexpr double kSpreadPriorLocations = 4;

// The spread of a case's `forces` (max F_boul of its done locations), their variance relative to
// the mean pooled with the prior's at its weight (degrees of freedom each): the prior alone with
// fewer than two forces or a mean of 0.
double case_spread(const std::vector<double>& forces, double prior);

// The fewest n (2 <= n < locations) at which a mean of n of `locations` values spread with
// `spread` is within `tolerance` of the mean over all of them at `confidence`; `locations` when
// none is.
int mean_stop_locations(double spread, int locations, double tolerance, double confidence);

}  // namespace talus::orch
