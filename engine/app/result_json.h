// An engine run's results as the JSON of a `result` message and of `talus-engine run`'s files:
// metrics (names: common/metrics.h), run info, the sample, the collision check. The series go
// through common/series.h.
#pragma once
#include <nlohmann/json.hpp>

#include "scenes/impact.h"

namespace talus::app {

// The metrics (common/metrics.h names), with `undefined` (metric -> why the run could not know
// it; such a metric is null) and `validity` (common/validity.h: {ok, flags}).
nlohmann::json metrics_json(const ImpactMetrics& metrics);
nlohmann::json sample_json(const Sample& sample, bool reused);
// dt, time_step_factor, simulated, wall, particle_steps_per_s, steps, grains, length, width,
// early_stopped, early_stop_rule, auto_domain, domain_attempts, sample {...}.
nlohmann::json run_info_json(const ImpactResult& result);
nlohmann::json collision_json(const CollisionResult& collision);

}  // namespace talus::app
