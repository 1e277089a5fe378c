// The metrics of an impact run (MODEL.md 5.2) as they travel in a `result` message and sit in
// the store: their names, and the convention for a metric the run could not define.
//
// A metric without a value is null, and the metrics object says why under kUndefinedReasons:
//        "final_penetration": null,
//        "undefined": {"final_penetration": "the run stopped at t = 0.21 s once the bounce
//                      verdict was final, before the boulder came to rest"}
// Two kinds:
//  - a metric the run could not know (it exists physically, but the run ended before it could
//    be measured; the engine: early stop by the bounce rule, engine/src/scenes/early_stop.h);
//  - a time or speed the run's physics did not produce (t_first_contact, impact_duration,
//    wave_arrival, wave_speed, t_prime: no contact, no return to zero force, no wave, no
//    rebound). The engine computes these as kUndefined (-1), a value none of them can take, and
//    writes them as null with the meaning of that value as the reason (undefined_as_null);
//    results stored by engines before that hold -1, which metric_value() reads as no value
//    and the API shows as null the same way.
// A non-finite value is no value either (common/numbers.h: non-finite -> null).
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
// `metrics` with every metric of metric_names() that is kUndefined (for those that may be) or not
// finite set to null, and the reason under kUndefinedReasons unless one is there already.
nlohmann::json undefined_as_null(nlohmann::json metrics);

}  // namespace talus::common
