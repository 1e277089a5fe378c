// Elastic-plastic limit shared by the sliding, bending and twisting sub-models (MODEL.md 2):
// a trial value beyond its limit is scaled back onto the limit; the excess is plastic.
#pragma once
#include <cmath>

#include "vec.h"

namespace talus {

// Scales `trial` back to |trial| <= limit. Returns the plastic work of the step,
// (final magnitude) x (plastic displacement), the plastic displacement being the trial excess
// divided by the stiffness (MODEL.md 4). Sets `yielded` when the limit was reached.
inline double yield_to_limit(Vec3& trial, double limit, double stiffness, bool& yielded) {
  const double size = trial.norm();
  yielded = size >= limit;
  if (size <= limit) return 0;
  trial *= limit / size;
  return limit * (size - limit) / stiffness;
}

inline double yield_to_limit(double& trial, double limit, double stiffness, bool& yielded) {
  const double size = std::abs(trial);
  yielded = size >= limit;
  if (size <= limit) return 0;
  trial = std::copysign(limit, trial);
  return limit * (size - limit) / stiffness;
}

}  // namespace talus
