// The study knobs (study_knobs.h): names, finest values, their text and their number.
#include "common/study_knobs.h"

#include <cstdint>

#include "common/json_schema.h"

namespace talus::common {

using nlohmann::json;

const std::vector<std::string>& knob_names() {
  // The model's fidelities, then the sample's preparation, then the sampling of impact points.
  static const std::vector<std::string> names = {"time_step_factor",   "domain",         "early_stop",
                                                 "series_interval",    "dimension",      "mean_radius",
                                                 "rolling_resistance", "deposition_method", "seed",
                                                 "locations"};
  return names;
}

namespace {

// The knobs that are not fidelities: no value is finer than another, the first listed is the
// reference's.
bool first_is_finest(const std::string& knob) { return knob == "deposition_method" || knob == "seed"; }

double auto_margin(const json& v, double base_margin) {
  return v.is_object() ? v["margin"].get<double>() : base_margin;
}

}  // namespace

json finest_value(const std::string& knob, const json& values, double base_margin) {
  if (!values.is_array() || values.empty() || knob == "locations") return nullptr;
  json best = values[0];
  if (first_is_finest(knob)) return best;
  for (const json& v : values) {
    if (knob == "time_step_factor" || knob == "series_interval" || knob == "mean_radius") {
      if (v.get<double>() < best.get<double>()) best = v;
    } else if (knob == "dimension") {
      if (v.get<int>() > best.get<int>()) best = v;
    } else if (knob == "early_stop") {
      if (!v.get<bool>()) best = v;
    } else if (knob == "rolling_resistance") {
      if (v.get<bool>()) best = v;
    } else if (knob == "domain") {
      // A fixed box beats any automatic one; a larger box or margin beats a smaller one.
      if (v.is_number()) {
        if (!best.is_number() || v.get<double>() > best.get<double>()) best = v;
      } else if (!best.is_number() && auto_margin(v, base_margin) > auto_margin(best, base_margin)) {
        best = v;
      }
    }
  }
  return best;
}

std::string knob_value_text(const std::string& knob, const json& value) {
  if (value.is_null()) return knob == "locations" ? "all" : "base";
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (knob == "seed" && value.is_number_unsigned()) return std::to_string(value.get<std::uint64_t>());
  if (value.is_number()) return short_number(value.get<double>());
  if (value.is_string()) return value.get<std::string>();
  if (value.is_object()) {
    if (value.contains("margin")) return "auto (margin " + short_number(value["margin"].get<double>()) + ")";
    if (value.contains("every")) return "every " + std::to_string(value["every"].get<long long>());
    if (value.contains("first")) return "first " + std::to_string(value["first"].get<long long>());
  }
  return value.dump();
}

std::optional<double> knob_number(const std::string& knob, const json& value) {
  if (knob == "early_stop" || knob == "rolling_resistance" || knob == "deposition_method" || knob == "locations")
    return std::nullopt;
  if (!value.is_number()) return std::nullopt;
  return value.get<double>();
}

}  // namespace talus::common
