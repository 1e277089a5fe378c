// The CSV answers of talusd, all written by one table writer on the common/numbers.h convention
// (numbers "%.10g", non-finite and null as an empty field, a header line of column names): the
// diagram, the case and location tables (their JSON rows flattened), a calibration's tests, a job's
// series and analyses.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aggregate.h"

namespace talus::api {

// The Content-Type of every CSV answer.
inline constexpr const char* kCsvContentType = "text/csv; charset=utf-8";

// A header line of `columns`, then one line per row: a row is an object (fields by column name,
// missing ones empty) or an array (fields by position). Strings holding a comma, quote or line
// break are quoted.
std::string csv_table(const std::vector<std::string>& columns, const nlohmann::json& rows);

// One line per case: the diagram's case row (its confidence as the columns confidence_level,
// _looks, _look_level, _low, _high and significant (empty when no location is done) after
// decided; its outside_validity counts as the columns outside_validity and
// outside_validity_<limit> for each common::validity_limits()) and the criteria.
std::string diagram_csv(const orch::Diagram& d);
// Rows of views.h case_row() with their restitution (orch::restitution_json): their fields, mean
// and s of each kCaseMetrics, then rebounded and n, mean, s, low and high of each
// orch::kRestitutionMetrics (r_n_n, r_n_mean, ..., r_e_high).
std::string cases_csv(const nlohmann::json& case_rows);
// Rows of views.h location_row(): their fields, the error code and validity_flags (the names of
// the limits broken, ';'-separated).
std::string locations_csv(const nlohmann::json& location_rows);
// A calibration's answer (orch::calibration_json): one line per test, its combination and searched
// values, sigma_3, job, state, error code, orch::kTestMetrics, validity_flags, in_envelope and
// excluded, then its combination's envelope (envelope_circles, _friction_deg_origin,
// _friction_deg, _cohesion, _r2), difference_deg, verdict and whether the search chose it.
std::string calibration_csv(const nlohmann::json& report);
// A stored series {"columns", "rows"}.
std::string series_csv(const nlohmann::json& series);
// A stored energy propagation {"parts": [{crown, part, r_in, r_out, too_small}], "columns",
// "frames": [{t, values: a row of `columns` per part}]}: one line per frame and part, the columns
// t, crown, part, r_in, r_out, too_small, then `columns`.
std::string energy_propagation_csv(const nlohmann::json& ep);
// A stored force-chain analysis {"columns", "frames": [{t, values, chains}], ...}: one line per
// frame, the columns t, then `columns` (the chains themselves and the buckling events: JSON only).
std::string force_chains_csv(const nlohmann::json& fc);

}  // namespace talus::api
