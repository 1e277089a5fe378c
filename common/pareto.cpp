#include "common/pareto.h"

#include <algorithm>
#include <cmath>

namespace talus::common {

std::vector<std::size_t> pareto_front(const std::vector<TradeOff>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (std::isfinite(p[i].cost) && std::isfinite(p[i].error)) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (p[a].cost != p[b].cost) return p[a].cost < p[b].cost;
    if (p[a].error != p[b].error) return p[a].error < p[b].error;
    return a < b;
  });
  // Sweep by increasing cost: a point is on the front when it errs less than every cheaper one
  // (or exactly as much as the last point kept, at the same cost).
  std::vector<std::size_t> front;
  for (std::size_t i : order) {
    if (front.empty()) {
      front.push_back(i);
      continue;
    }
    const TradeOff& last = p[front.back()];
    if (p[i].error < last.error || (p[i].error == last.error && p[i].cost == last.cost)) front.push_back(i);
  }
  return front;
}

}  // namespace talus::common
