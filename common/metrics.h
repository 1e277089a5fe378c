// The metrics of an impact run (MODEL.md 5.2) as they travel in a `result` message and sit in
// the store: their names, and the convention for a metric the run could not define.
//
// Undefined values: the times and speeds that may not exist in a run (t_first_contact,
// impact_duration, wave_arrival, wave_speed, t_prime) are written as kUndefined (-1), a value
// none of them can take; any metric may also be null or non-finite. metric_value() reads all of
// these as "no value".
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace talus::common {

inline constexpr double kUndefined = -1;

// The numeric metrics a case or a statistics query may summarize, in report order.
const std::vector<std::string>& metric_names();
bool is_metric(const std::string& name);
// The metrics that are kUndefined when the run did not define them.
bool may_be_undefined(const std::string& name);
// The value of one metric, or nullopt when absent, null, non-finite or undefined.
std::optional<double> metric_value(const nlohmann::json& metrics, const std::string& name);

}  // namespace talus::common
