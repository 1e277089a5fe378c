// The cost-error chart of a fidelity study (GET /v1/studies/{id}/chart): from a study report
// (common/study_report.h), one point per variant at its cost (x, log scale) and its error in one
// metric (y, log scale), the Pareto front recomputed for that metric and cost (common/pareto.h),
// the stability boundary of each numeric axis, and the variants that cannot be plotted (failed,
// metric undefined, pending) listed apart. As JSON (the chart's data), CSV and SVG.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace talus::api {

// The chart's data: one point per variant.
//   {"study": name, "metric", "cost", "x_label", "y_label", "floor",
//    "points": [{id, axis, value_text, status, x, y, y_plot, at_floor, pareto, boundary}],
//    "failed": [{id, axis, value_text, code, message, boundary}], "undefined": [{id, axis,
//    value_text, x, reason}], "pending": [ids], "front": [ids by increasing cost],
//    "boundaries": {knob: {largest_passing, smallest_failing, monotonic, text}},
//    "variants": [{id, axis, value_text, status}] (every variant, in the report's order)}
// x is the variant's cost[cost]; y its errors[metric].mean, or for "energy_drift" its
// energy_drift.worst (a fraction of the boulder's initial kinetic energy, not an error against
// the reference). A y of 0 (exact) is drawn at `floor`, one decade below the smallest positive y
// (1e-6 when there is none): `at_floor` true, `y_plot` the floor (else y). A done variant with
// no y, or with a cost or y a log axis cannot hold, is `undefined` with the reason. `boundary`
// is "largest_passing" for the largest passing value of its axis, "smallest_failing" for the
// smallest failing one, "failing" for another failed value of a boundary axis, else null.
// Throws std::invalid_argument for a metric or cost not in chart_metrics() / chart_costs().
nlohmann::json study_chart(const nlohmann::json& report, const std::string& metric, const std::string& cost);

// One line per variant in the report's order: id, axis, value, status, x (the cost), y, at_floor,
// pareto, boundary, error_code, error_message (the failure's message, or why the metric is
// undefined).
std::string study_chart_csv(const nlohmann::json& chart);

// A standalone SVG of the chart: log axes with decade ticks, one circle per plotted point
// (classes "point", "pareto", "floor", "boundary") labelled by its knob value, the front as a
// step line (class "front"), the failed variants in a band above the plot (class "failed"), the
// variants not plotted listed under it, a legend and the stability boundary of each axis.
std::string study_chart_svg(const nlohmann::json& chart);

// Names accepted for metric (common::compared_metrics() plus "energy_drift") and cost (the cost
// fields of a report's variant: wall, core_seconds, particle_steps, steps, grains, simulated).
const std::vector<std::string>& chart_metrics();
const std::vector<std::string>& chart_costs();

}  // namespace talus::api
