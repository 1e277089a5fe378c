#include "scenes/impact.h"

#include <stdexcept>

#include "scenes/sample_io.h"

namespace talus {

bool bounces(double t_prime, const std::vector<double>& window_forces, double weight,
             double alpha_cri) {
  if (t_prime < 0 || window_forces.empty()) return false;
  double fmin = window_forces[0];
  for (double f : window_forces) fmin = std::min(fmin, f);
  return fmin <= alpha_cri * weight;
}

ImpactResult run_impact(const ImpactSpec&, SampleStore&, const std::function<void(const Progress&)>&,
                        const std::atomic<bool>*) {
  throw std::logic_error("run_impact: not implemented yet");
}

CollisionResult grain_on_boulder(const Medium&, const Material&, double) {
  throw std::logic_error("grain_on_boulder: not implemented yet");
}

const std::vector<std::string>& Series::columns() {
  static const std::vector<std::string> c{"t",     "F_boul", "V_boul", "Z_boul", "F_bott",
                                          "dF_bott", "E_kb", "E_k",    "E_s",    "E_mgh",
                                          "E_ds",  "E_db",   "E_dtw",  "coordination"};
  return c;
}

}  // namespace talus
