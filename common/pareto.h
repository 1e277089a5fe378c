// The Pareto front of a trade-off between cost and error (a fidelity study, schemas/study.schema.json):
// the points no other point beats on both.
#pragma once
#include <cstddef>
#include <vector>

namespace talus::common {

struct TradeOff {
  double cost = 0;
  double error = 0;
};

// Indices of the non-dominated points, by increasing cost (ties: increasing error, then index).
// A point is dominated when another costs no more and errs no more, and is better in one of the
// two. Points with a non-finite cost or error are left out; identical points are all kept.
std::vector<std::size_t> pareto_front(const std::vector<TradeOff>& points);

}  // namespace talus::common
