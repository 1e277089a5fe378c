// The answer of a fidelity study (schemas/study.schema.json): every variant against the
// reference (study_errors.h), the Pareto front of cost against the error of the chosen metric
// (pareto.h) and the stability boundary of each numeric axis (axis_boundary.h), as JSON, as CSV
// (one row per variant) and as a text table. Engine-free: talus-engine study writes it, talusd
// serves it.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "common/study.h"
#include "common/study_errors.h"

namespace talus::common {

// {"study": {...}, "variants": [...], "pareto": {...}, "boundaries": {...}}; variants whose runs
// are not all in `outcomes` are "pending".
nlohmann::json study_report(const StudyPlan& plan, const Outcomes& outcomes);

// One row per variant: id, axis, value, status, cost figures, per metric mean/worst/of-mean
// relative errors, verdict agreement, Pareto flag, failure.
std::string study_csv(const nlohmann::json& report);

// The report for a terminal: one line per variant.
std::string study_table(const nlohmann::json& report);

}  // namespace talus::common
