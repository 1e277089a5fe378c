// Farthest-point ordering of impact locations (location_order.h).
#include "location_order.h"

#include <limits>

namespace talus::orch {

std::vector<int> space_filling_ranks(const std::vector<Point2>& p) {
  const std::size_t n = p.size();
  std::vector<int> rank(n, -1);
  if (n == 0) return rank;
  auto d2 = [&](std::size_t i, double x, double y) {
    const double dx = p[i].x - x, dy = p[i].y - y;
    return dx * dx + dy * dy;
  };
  double cx = 0, cy = 0;
  for (const Point2& q : p) {
    cx += q.x / double(n);
    cy += q.y / double(n);
  }
  std::size_t next = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (d2(i, cx, cy) < d2(next, cx, cy)) next = i;
  // nearest[i]: squared distance from i to the nearest ranked point.
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  for (int r = 0; r < int(n); ++r) {
    rank[next] = r;
    std::size_t far = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (rank[i] >= 0) continue;
      const double d = d2(i, p[next].x, p[next].y);
      if (d < nearest[i]) nearest[i] = d;
      if (far == n || nearest[i] > nearest[far]) far = i;
    }
    next = far;
  }
  return rank;
}

}  // namespace talus::orch
