#include "common/axis_boundary.h"

#include <algorithm>

namespace talus::common {

AxisBoundary axis_boundary(const std::vector<AxisTrial>& trials) {
  AxisBoundary b;
  for (const AxisTrial& t : trials) {
    std::optional<double>& slot = t.passed ? b.largest_passing : b.smallest_failing;
    if (!slot || (t.passed ? t.value > *slot : t.value < *slot)) slot = t.value;
  }
  if (b.largest_passing && b.smallest_failing) b.monotonic = *b.largest_passing < *b.smallest_failing;
  return b;
}

}  // namespace talus::common
