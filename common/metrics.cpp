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

namespace {

// What kUndefined means for each metric that may take it: the reason its null carries.
struct Meaning {
  const char* name;
  const char* why;
};
constexpr Meaning kMeanings[] = {
    {"t_first_contact", "the boulder never touched the layer during the run"},
    {"impact_duration", "F_boul never came back to zero after its peak during the run: the boulder stayed in "
                        "contact with the layer (no T_imp)"},
    {"wave_arrival", "no force wave was measured at the bottom during the run (dF_bott never rose, or the boulder "
                     "never touched the layer)"},
    {"wave_speed", "no wave arrival at the bottom was measured (wave_speed is H / t_a)"},
    {"t_prime", "V_boul never became positive during the run: the boulder did not rebound (no t')"},
};

const char* meaning(const std::string& name) {
  for (const Meaning& m : kMeanings)
    if (name == m.name) return m.why;
  return nullptr;
}

}  // namespace

bool may_be_undefined(const std::string& name) { return meaning(name) != nullptr; }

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

nlohmann::json undefined_as_null(nlohmann::json m) {
  if (!m.is_object()) return m;
  nlohmann::json reasons = m.value(kUndefinedReasons, nlohmann::json::object());
  if (!reasons.is_object()) reasons = nlohmann::json::object();
  for (const std::string& name : metric_names()) {
    const auto it = m.find(name);
    if (it == m.end() || !it->is_number()) continue;
    const double v = it->get<double>();
    const char* why = !std::isfinite(v)                            ? "not a finite number"
                      : v == kUndefined && may_be_undefined(name) ? meaning(name)
                                                                  : nullptr;
    if (!why) continue;
    *it = nullptr;
    if (!reasons.contains(name)) reasons[name] = why;
  }
  if (!reasons.empty() || m.contains(kUndefinedReasons)) m[kUndefinedReasons] = reasons;
  return m;
}

}  // namespace talus::common
