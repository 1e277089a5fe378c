// The metrics of an impact run (MODEL.md 5.2) as they travel in a `result` message and sit in
// the store: their names, and the convention for a metric the run could not define.
//
// Undefined values, two kinds, both read as "no value" by metric_value():
//  - a time or speed the run's physics did not produce (t_first_contact, impact_duration,
//    wave_arrival, wave_speed, t_prime: no contact, no return to zero force, no wave, no
//    rebound) is written as kUndefined (-1), a value none of them can take;
//  - a metric the run could not know (it exists physically, but the run ended before it could
//    be measured) is null, and the metrics object says why under kUndefinedReasons:
//        "final_penetration": null,
//        "undefined": {"final_penetration": "the run stopped at t = 0.21 s once the bounce
//                      verdict was final, before the boulder came to rest"}
//    (the engine: early stop by the bounce rule, engine/src/scenes/early_stop.h).
// Any metric may also be null or non-finite (common/numbers.h: non-finite -> null).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace talus::common {

inline constexpr double kUndefined = -1;
// The member of a result's metrics that maps a metric the run could not know to the reason.
inline constexpr const char* kUndefinedReasons = "undefined";
inline constexpr const char* kFinalPenetration = "final_penetration";

// The numeric metrics a case or a statistics query may summarize, in report order.
const std::vector<std::string>& metric_names();
bool is_metric(const std::string& name);
// The metrics that are kUndefined when the run did not define them.
bool may_be_undefined(const std::string& name);
// The value of one metric, or nullopt when absent, null, non-finite or undefined.
std::optional<double> metric_value(const nlohmann::json& metrics, const std::string& name);
// Why the run could not know this metric (metrics.undefined[name]); nullopt when it says nothing.
std::optional<std::string> undefined_reason(const nlohmann::json& metrics, const std::string& name);

}  // namespace talus::common
