// The dashboard page and Chart.js (assets.h).
#include "assets.h"

#include <fstream>
#include <iterator>

#include "talusd_assets.h"

namespace talus::api {

const std::string& dashboard_html() {
  static const std::string page = embedded::kDashboard;
  return page;
}

const std::string& chart_js() {
  static const std::string script = [] {
    std::ifstream in(TALUS_CHARTJS_PATH, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Without Chart.js the page still works: `Chart` stays undefined and it says so.
    return text.empty() ? std::string("/* Chart.js is not installed (libjs-chart.js) */\n") : text;
  }();
  return script;
}

}  // namespace talus::api
