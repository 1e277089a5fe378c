// An engine run's results as the JSON of a `result` message and of `talus-engine run`'s files:
// metrics (names: common/metrics.h), run info, the sample, the collision check, the analyses the
// scene asked for. The series go through common/series.h.
#pragma once
#include <nlohmann/json.hpp>

#include "scenes/impact.h"
#include "scenes/triaxial.h"

namespace talus::app {

// The metrics (common/metrics.h names), with `undefined` (metric -> why the run could not know
// it; such a metric is null) and `validity` (common/validity.h: {ok, flags}).
nlohmann::json metrics_json(const ImpactMetrics& metrics);
nlohmann::json sample_json(const Sample& sample, bool reused);
// dt, time_step_factor, simulated, wall, particle_steps_per_s, steps, grains, length, width,
// early_stopped, early_stop_rule, auto_domain, domain_attempts, sample {...}.
nlohmann::json run_info_json(const ImpactResult& result);
nlohmann::json collision_json(const CollisionResult& collision);
// A triaxial test (common/triaxial.h has the fields): its metrics with the strength derived from
// the series, validity and `undefined`; its series; its run info.
nlohmann::json triaxial_metrics_json(const TriaxialSpec& spec, const TriaxialResult& result);
nlohmann::json triaxial_series_json(const TriaxialResult& result);
std::string triaxial_series_csv(const TriaxialResult& result);
nlohmann::json triaxial_run_json(const TriaxialSpec& spec, const TriaxialResult& result);
// The analyses the scene asked for, {"energy_propagation": {...}, "force_chains": {...}} (schemas/messages/
// result.schema.json); null when it asked for none, so that a result without analyses has no
// `analysis` at all. Energy propagation: its partition once (impact_point, crown_thickness,
// cone_half_angle_deg, interval, parts [{crown, part, r_in, r_out (null: open), too_small}]),
// `columns` (kEnergyPropagationColumns) and per frame {t, values: a row of columns per part}.
nlohmann::json analysis_json(const AnalysisResult& analysis);
inline constexpr const char* kEnergyPropagationColumns[] = {
    "E_k", "E_kb", "E_s", "E_mgh", "E_ds", "E_db", "E_dtw", "grains", "contacts", "sliding", "rolling", "coordination"};
// Force chains: interval, theta_c_deg, theta_b_deg, dt_b (as used: whole intervals), cone {apex,
// height, measure}, `columns` (kForceChainColumns) and per frame {t, values: a row of columns,
// chains [{id, age, grains, path: their centres}]}, chains [{id, born, last_seen, life_span,
// frames, longest, alive_at_end}], buckling [{t, chain, grains, angle_deg, change_deg}].
// Frames: interval, pvd (relative to the run's output directory; null when none was written),
// files [{t, file, bytes}], bodies, reason (null, or why nothing was written).
inline constexpr const char* kForceChainColumns[] = {
    "mean_sigma1", "stressed", "chains", "chain_grains", "mean_length", "mean_age", "cone_fraction", "cone_chains",
    "cone_spacing", "buckling"};

}  // namespace talus::app
