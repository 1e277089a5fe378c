// The knobs of a study (schemas/study.schema.json, definitions): their names in report order,
// which value of an axis is the finest (the default reference), how a value reads in a report,
// and the number that orders a value along its axis (for the stability boundary). Most are
// fidelities; deposition_method and seed (how and from which draw the sample is prepared) are
// not, and their "finest" value is the first listed.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace talus::common {

// time_step_factor, domain, early_stop, series_interval, dimension, mean_radius,
// rolling_resistance (the model), deposition_method, seed (the sample), locations (the sampling
// of impact points).
const std::vector<std::string>& knob_names();

// The finest value of an axis (its values accepted by the schema): the smallest time_step_factor,
// series_interval and mean_radius; dimension 3; early_stop false; rolling_resistance true; the
// largest fixed box, else the auto domain with the largest margin (`auto` has `base_margin`);
// the first listed for deposition_method and seed (not fidelities).
// Null for `locations`: the reference keeps every location, finer than any subset.
nlohmann::json finest_value(const std::string& knob, const nlohmann::json& values, double base_margin);

// "0.05", "true", "auto", "auto (margin 2)", "every 2", "first 5", "30" (a box side), "count",
// "12" (a seed, every digit).
std::string knob_value_text(const std::string& knob, const nlohmann::json& value);

// The position of a value along its axis when it is a number (time_step_factor, series_interval,
// mean_radius, dimension, a fixed box side, seed); nullopt otherwise (deposition_method too).
std::optional<double> knob_number(const std::string& knob, const nlohmann::json& value);

}  // namespace talus::common
