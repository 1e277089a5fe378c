#include "common/bouncing.h"

#include <cmath>
#include <limits>

namespace talus::common {

double smallest_window(const std::vector<double>& window_forces) {
  double fmin = std::numeric_limits<double>::quiet_NaN();
  for (double f : window_forces)
    if (std::isfinite(f) && !(fmin <= f)) fmin = f;
  return fmin;
}

std::vector<double> window_forces(const nlohmann::json& m) {
  std::vector<double> forces;
  if (!m.is_object()) return forces;
  const auto wf = m.find("window_forces");
  if (wf == m.end() || !wf->is_array()) return forces;
  for (const auto& f : *wf)
    forces.push_back(f.is_number() ? f.get<double>() : std::numeric_limits<double>::quiet_NaN());
  return forces;
}

bool local_bounce(double t_prime, const std::vector<double>& window_forces, double weight,
                  double alpha_cri) {
  if (!(t_prime >= 0)) return false;
  const double fmin = smallest_window(window_forces);
  return std::isfinite(fmin) && fmin <= alpha_cri * weight;
}

bool local_bounce(const nlohmann::json& m, double alpha_cri) {
  if (!m.is_object()) return false;
  const auto tp = m.find("t_prime");
  const auto wf = m.find("window_forces");
  const auto w = m.find("weight");
  if (tp == m.end() || !tp->is_number() || wf == m.end() || !wf->is_array() || w == m.end() ||
      !w->is_number())
    return false;
  return local_bounce(tp->get<double>(), window_forces(m), w->get<double>(), alpha_cri);
}

}  // namespace talus::common
