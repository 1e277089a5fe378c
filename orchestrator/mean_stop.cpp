// The mean stop's locations (mean_stop.h).
#include "mean_stop.h"

#include <algorithm>
#include <cmath>

#include "stats.h"

namespace talus::orch {

std::optional<double> stop_force(const nlohmann::json& metrics) {
  const auto f = metrics.find("max_f_boul");
  if (f == metrics.end() || !f->is_number()) return std::nullopt;
  return f->get<double>();
}

double spread_prior(double radius_rm) { return 0.3 / std::sqrt(std::max(radius_rm, 1e-3)); }

double case_spread(const std::vector<double>& forces, double prior) {
  const Summary s = summarize(forces);
  if (s.n < 2 || s.mean == 0) return prior;
  const double own = s.sd / s.mean, dof = double(s.n - 1);
  return std::sqrt((kSpreadPriorLocations * prior * prior + dof * own * own) / (kSpreadPriorLocations + dof));
}

int mean_stop_locations(double spread, int locations, double tolerance, double confidence) {
  for (int n = 2; n < locations; ++n) {
    Summary s;  // n values of mean 1 spread as asked: the rule's own half-width
    s.n = std::size_t(n);
    s.mean = 1;
    s.sd = spread;
    if (mean_relative_half_width(s, std::size_t(locations), confidence) <= tolerance) return n;
  }
  return locations;
}

}  // namespace talus::orch
