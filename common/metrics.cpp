#include "common/metrics.h"

#include <algorithm>
#include <cmath>

namespace talus::common {

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = {
      "max_f_boul",      "t_max_f_boul", "t_first_contact", "impact_duration", "rebound_velocity",
      "max_penetration", "final_penetration", "max_df_bott", "amplification", "wave_arrival",
      "wave_speed",      "energy_drift", "impulse_error",   "t_prime",         "r_n",
      "r_t",             "r_v",          "r_e"};
  return names;
}

bool is_metric(const std::string& name) {
  const auto& n = metric_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

bool may_be_undefined(const std::string& name) {
  static const char* const names[] = {"t_first_contact", "impact_duration", "wave_arrival", "wave_speed",
                                      "t_prime"};
  return std::any_of(std::begin(names), std::end(names), [&](const char* n) { return name == n; });
}

std::optional<double> metric_value(const nlohmann::json& m, const std::string& name) {
  if (!m.is_object()) return std::nullopt;
  const auto it = m.find(name);
  if (it == m.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  if (may_be_undefined(name) && v == kUndefined) return std::nullopt;
  return v;
}

std::optional<std::string> undefined_reason(const nlohmann::json& m, const std::string& name) {
  if (!m.is_object()) return std::nullopt;
  const auto reasons = m.find(kUndefinedReasons);
  if (reasons == m.end() || !reasons->is_object()) return std::nullopt;
  const auto it = reasons->find(name);
  if (it == reasons->end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

}  // namespace talus::common
