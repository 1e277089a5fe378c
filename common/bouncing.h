// The bouncing rules of MODEL.md 5.3, the one copy the engine (a scene's own verdict) and
// talusd (a diagram for any criteria, from stored inputs) both apply:
//   a location bounces when t' exists (t' >= 0) and the smallest window average F_i of F_boul
//   after t' is at most alpha_cri W;
//   a case bounces when at least p_cri of its n locations bounce.
// Non-finite window averages carry no information and are ignored; no usable window means no
// bounce.
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

namespace talus::common {

// F^ = min_i F_i over the finite window averages; NaN when there is none.
double smallest_window(const std::vector<double>& window_forces);
// The window averages of stored metrics (a null average reads as NaN); empty when absent.
std::vector<double> window_forces(const nlohmann::json& metrics);

bool local_bounce(double t_prime, const std::vector<double>& window_forces, double weight,
                  double alpha_cri);
// The same on a result's metrics (t_prime, window_forces, weight); false when any is missing.
bool local_bounce(const nlohmann::json& metrics, double alpha_cri);

// The global rule: `bounced` of `n` locations (n > 0) reach the fraction p_cri.
inline bool global_bounce(double bounced, double n, double p_cri) { return bounced / n >= p_cri; }
// The verdict of the `done + pending` locations that will have results, `bounced` of the done
// ones bouncing, is the same whatever the `pending` others give (curtailment: the last results
// cannot move the fraction across p_cri). True when nothing is pending and something is done.
inline bool verdict_settled(double bounced, double done, double pending, double p_cri) {
  const double total = done + pending;
  return total > 0 && global_bounce(bounced, total, p_cri) == global_bounce(bounced + pending, total, p_cri);
}

}  // namespace talus::common
