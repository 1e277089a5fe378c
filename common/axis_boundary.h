// The stability boundary of a fidelity axis (schemas/study.schema.json): along the values of one
// knob, the largest value whose run passed and the smallest whose run failed (e.g. time_step_factor
// 0.4 passes, 0.6 fails as `unstable`).
#pragma once
#include <optional>
#include <vector>

namespace talus::common {

struct AxisTrial {
  double value = 0;
  bool passed = false;
};

struct AxisBoundary {
  std::optional<double> largest_passing, smallest_failing;
  // Every passing value lies below every failing one (a clean boundary); false when a failure
  // sits among passes.
  bool monotonic = true;
};

AxisBoundary axis_boundary(const std::vector<AxisTrial>& trials);

}  // namespace talus::common
