// Rendering of API answers that are not JSON: the SVG occurrence diagram, CSV tables, the
// dashboard page.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aggregate.h"

namespace talus::api {

// A readable bouncing occurrence diagram (MODEL.md 5.3): R_b/R_m on x, H/R_m on y, one mark
// per case (bounce, no bounce, no result yet; partial cases drawn lighter), the regime
// boundary, the criteria in the title and the incomplete cases listed under it.
std::string diagram_svg(const orch::Diagram& d, const std::string& campaign_id, const std::string& name);

// A CSV table: header line, then rows (strings quoted when needed, null as empty).
std::string csv_table(const std::vector<std::string>& columns, const nlohmann::json& rows);

const std::string& dashboard_html();
// Chart.js (Debian's libjs-chart.js, path found at configure time), or a stub without it.
const std::string& chart_js();

std::string xml_escape(const std::string& s);

}  // namespace talus::api
