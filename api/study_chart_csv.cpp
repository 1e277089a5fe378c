// The cost-error chart as CSV (study_chart.h): one line per variant, in the report's order.
#include "study_chart.h"

#include <map>
#include <vector>

#include "common/numbers.h"
#include "study_chart_detail.h"

namespace talus::api {

using namespace chart_detail;

namespace {

using common::csv_json;
using common::csv_field;

// The entries of a chart list by id.
std::map<std::string, const json*> by_id(const json& chart, const char* key) {
  std::map<std::string, const json*> out;
  for (const json& e : list(chart, key)) out[text(e, "id")] = &e;
  return out;
}

}  // namespace

std::string study_chart_csv(const json& chart) {
  std::string out = common::csv_line({"id", "axis", "value", "status", "x", "y", "at_floor", "pareto", "boundary",
                                      "error_code", "error_message"});
  const auto points = by_id(chart, "points"), failed = by_id(chart, "failed"), undefined = by_id(chart, "undefined");
  for (const json& v : list(chart, "variants")) {
    const std::string id = text(v, "id");
    std::vector<std::string> row = {csv_field(id), csv_field(text(v, "axis")), csv_field(text(v, "value_text")),
                                    csv_field(text(v, "status"))};
    json x, y, boundary, code, message;
    bool at_floor = false, pareto = false;
    if (const auto p = points.find(id); p != points.end()) {
      const json& e = *p->second;
      x = get_or_null(e, "x"), y = get_or_null(e, "y"), boundary = get_or_null(e, "boundary");
      at_floor = flag(e, "at_floor"), pareto = flag(e, "pareto");
    } else if (const auto f = failed.find(id); f != failed.end()) {
      boundary = get_or_null(*f->second, "boundary");
      code = get_or_null(*f->second, "code"), message = get_or_null(*f->second, "message");
    } else if (const auto u = undefined.find(id); u != undefined.end()) {
      x = get_or_null(*u->second, "x"), message = get_or_null(*u->second, "reason");
    }
    for (const json& f : {x, y}) row.push_back(csv_json(f));
    row.push_back(at_floor ? "true" : "false");
    row.push_back(pareto ? "true" : "false");
    for (const json& f : {boundary, code, message}) row.push_back(csv_json(f));
    out += common::csv_line(row);
  }
  return out;
}

}  // namespace talus::api
