// The files talusd serves as they are: the dashboard page (api/dashboard.html, compiled in) and
// Chart.js for its charts (Debian's libjs-chart.js, read once from the path found at configure
// time).
#pragma once
#include <string>

namespace talus::api {

const std::string& dashboard_html();
// Chart.js, or a stub comment without it (the page then runs without charts).
const std::string& chart_js();

}  // namespace talus::api
