// Elastic-plastic limit shared by the sliding, bending and twisting sub-models (MODEL.md 2):
// a trial value beyond its limit is scaled back onto the limit; the excess is plastic.
//
// Plastic work (MODEL.md 4) is force x plastic displacement, the plastic displacement being the
// excess of the trial value (old value + this step's elastic increment) over the limit, divided
// by the stiffness. Two things make a trial exceed its limit, and each part of the excess is
// booked at the force that really acts while it happens:
//  - the limit fell since the last step (the normal force dropped) below the trial: the spring
//    relaxes onto the new limit, its force falling linearly with the limit, so that part is
//    booked at the mean of the two limits -- (old^2 - limit^2) / 2k for a spring at rest, the
//    elastic energy the relaxation releases;
//  - the increment pushes past the limit: slip at the limit, work = limit x excess / k (MODEL.md's
//    "final |F_s| x plastic slip", the only case at constant normal force).
// Booking the first part with the final force alone loses (drop)^2 / 2k per step: a leak of
// first order in dt, large for the soft rolling springs of an impact.
#pragma once
#include <algorithm>
#include <cmath>

#include "vec.h"

namespace talus {

namespace detail {
// Work of a trial of size `size` scaled back onto `limit`; `before` is the previous limit.
inline double plastic_work(double size, double limit, double before, double stiffness) {
  const double excess = size - limit;
  const double relaxed = std::clamp(before - limit, 0.0, excess);
  return ((limit + 0.5 * relaxed) * relaxed + limit * (excess - relaxed)) / stiffness;
}
}  // namespace detail

// value += increment within |value| <= limit. Returns the plastic work; sets `yielded` when the
// value ends at its limit.
inline double plastic_update(Vec3& value, const Vec3& increment, double limit, double before,
                             double stiffness, bool& yielded) {
  value += increment;
  const double size = value.norm();
  yielded = size >= limit;
  if (size <= limit) return 0;
  value *= limit / size;
  return detail::plastic_work(size, limit, before, stiffness);
}

inline double plastic_update(double& value, double increment, double limit, double before,
                             double stiffness, bool& yielded) {
  value += increment;
  const double size = std::abs(value);
  yielded = size >= limit;
  if (size <= limit) return 0;
  value = std::copysign(limit, value);
  return detail::plastic_work(size, limit, before, stiffness);
}

}  // namespace talus
