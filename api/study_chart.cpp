// The cost-error chart's data (study_chart.h): from a study's report, the points, the Pareto front
// of the chosen metric and cost, the floor of exact points, the failed, undefined and pending
// variants and the stability boundary. Its CSV is study_chart_csv.cpp, its SVG study_chart_svg.cpp.
#include "study_chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "common/numbers.h"
#include "common/pareto.h"
#include "common/study_errors.h"
#include "common/study_knobs.h"
#include "study_chart_detail.h"

namespace talus::api {

using namespace chart_detail;

namespace {

constexpr double kFloorFactor = 10;    // the floor: one decade below the smallest positive y

std::optional<double> cost_of(const json& v, const std::string& cost) {
  const json* c = field(v, "cost");
  return c ? number(*c, cost.c_str()) : std::nullopt;
}

// The y of a variant, or why it has none.
struct Sample {
  std::optional<double> y;
  std::string reason;
};

Sample energy_drift_of(const json& v) {
  const json* d = field(v, kEnergyDrift);
  if (!d || !d->is_object()) return {std::nullopt, "no energy_drift in the report"};
  if (const auto w = number(*d, "worst")) return {*w, ""};
  return {std::nullopt, "energy_drift undefined"};
}

Sample error_of(const json& v, const std::string& metric) {
  const json* errors = field(v, "errors");
  if (!errors || !errors->is_object()) return {std::nullopt, "no errors in the report"};
  const json* e = field(*errors, metric.c_str());
  if (!e) return {std::nullopt, metric + " not compared"};
  if (const auto mean = number(*e, "mean")) return {*mean, ""};
  const std::string reason = text(*e, "reason");
  return {std::nullopt, reason.empty() ? metric + " undefined" : reason};
}

Sample sample_of(const json& v, const std::string& metric, const std::string& cost) {
  Sample s = metric == kEnergyDrift ? energy_drift_of(v) : error_of(v, metric);
  if (!s.y) return s;
  if (!std::isfinite(*s.y) || *s.y < 0) return {std::nullopt, metric + " is negative (no place on a log axis)"};
  const std::optional<double> x = cost_of(v, cost);
  if (!x || !std::isfinite(*x) || *x <= 0) return {std::nullopt, "no positive " + cost + " (no place on a log axis)"};
  return s;
}

bool same_value(double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(std::fabs(a), std::fabs(b)); }

// "largest_passing", "smallest_failing", "failing" or null: where a variant stands on the
// stability boundary of its axis.
json boundary_role(const json& v, const json& boundaries) {
  const std::string axis = text(v, "axis");
  const json* b = field(boundaries, axis.c_str());
  const json* value = field(v, "value");
  const std::optional<double> x = b && value ? common::knob_number(axis, *value) : std::nullopt;
  if (!x) return nullptr;
  const std::string status = text(v, "status");
  const auto passing = number(*b, "largest_passing"), failing = number(*b, "smallest_failing");
  if (status == "done" && passing && same_value(*passing, *x)) return "largest_passing";
  if (status != "failed") return nullptr;
  return failing && same_value(*failing, *x) ? "smallest_failing" : "failing";
}

json boundaries_of(const json& report) {
  json out = json::object();
  const json* b = field(report, "boundaries");
  if (!b || !b->is_object()) return out;
  auto say = [](const json& e, const char* key) {
    const auto n = number(e, key);
    return n ? format_number(*n) : std::string("none");
  };
  for (const auto& [knob, e] : b->items()) {
    const json* monotonic = field(e, "monotonic");
    const bool clean = !monotonic || !monotonic->is_boolean() || monotonic->get<bool>();
    json entry = {{"largest_passing", get_or_null(e, "largest_passing")},
                  {"smallest_failing", get_or_null(e, "smallest_failing")},
                  {"monotonic", clean}};
    entry["text"] = "largest passing " + say(e, "largest_passing") + ", smallest failing " +
                    say(e, "smallest_failing") + (clean ? "" : " (not monotonic)");
    out[knob] = std::move(entry);
  }
  return out;
}

std::string x_label(const std::string& cost) {
  static const std::map<std::string, std::string> labels = {
      {"wall", "wall time [s]"},
      {"core_seconds", "core seconds [s]"},
      {"particle_steps", "particle-steps (steps x (grains + 1))"},
      {"steps", "time steps"},
      {"grains", "grains"},
      {"simulated", "simulated time [s]"}};
  return labels.at(cost) + ", summed over the variant's runs";
}

std::string y_label(const std::string& metric) {
  if (metric == kEnergyDrift) return "energy drift (worst location, fraction of the boulder's initial kinetic energy)";
  return "relative error of " + metric + " against the reference (mean over locations)";
}

// The value a point is labelled by: its knob value, or its id for the reference and grid points.
std::string label_of(const json& v) {
  const std::string axis = text(v, "axis"), value = text(v, "value_text");
  return axis == "reference" || axis == "grid" || value.empty() ? text(v, "id") : value;
}

json failed_entry(const json& v, const json& role) {
  const json* f = field(v, "failure");
  return {{"id", text(v, "id")}, {"axis", text(v, "axis")},        {"value_text", label_of(v)},
          {"code", f ? text(*f, "code") : ""}, {"message", f ? text(*f, "message") : ""}, {"boundary", role}};
}

json undefined_entry(const json& v, const std::string& cost, const std::string& reason) {
  const std::optional<double> x = cost_of(v, cost);
  return {{"id", text(v, "id")},
          {"axis", text(v, "axis")},
          {"value_text", label_of(v)},
          {"x", x ? common::json_number(*x) : json(nullptr)},
          {"reason", reason}};
}

// Places the exact points (y == 0) at the floor; returns the floor.
double place_at_floor(json& points) {
  double smallest = 0;
  for (const json& p : points) {
    const double y = p["y"].get<double>();
    if (y > 0 && (smallest == 0 || y < smallest)) smallest = y;
  }
  // (A subnormal smallest y keeps a positive floor.)
  const double lowest = std::numeric_limits<double>::min();
  const double floor = smallest > 0 ? std::max(smallest / kFloorFactor, lowest) : kEmptyFloor;
  for (json& p : points) {
    const bool at_floor = p["y"].get<double>() == 0;
    p["at_floor"] = at_floor;
    p["y_plot"] = at_floor ? floor : p["y"].get<double>();
  }
  return floor;
}

// Flags the front's points; returns their ids by increasing cost.
json mark_front(json& points) {
  std::vector<common::TradeOff> trade;
  for (const json& p : points) trade.push_back({p["x"].get<double>(), p["y"].get<double>()});
  json front = json::array();
  for (json& p : points) p["pareto"] = false;
  for (std::size_t i : common::pareto_front(trade)) {
    points[i]["pareto"] = true;
    front.push_back(points[i]["id"]);
  }
  return front;
}

void check_names(const std::string& metric, const std::string& cost) {
  const auto& m = chart_metrics();
  const auto& c = chart_costs();
  if (std::find(m.begin(), m.end(), metric) == m.end()) throw std::invalid_argument("unknown metric: " + metric);
  if (std::find(c.begin(), c.end(), cost) == c.end()) throw std::invalid_argument("unknown cost: " + cost);
}

}  // namespace

const std::vector<std::string>& chart_metrics() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v = common::compared_metrics();
    v.push_back(kEnergyDrift);
    return v;
  }();
  return names;
}

const std::vector<std::string>& chart_costs() {
  static const std::vector<std::string> names = {"wall", "core_seconds", "particle_steps", "steps", "grains",
                                                 "simulated"};
  return names;
}

json study_chart(const json& report, const std::string& metric, const std::string& cost) {
  check_names(metric, cost);
  const json* study = field(report, "study");
  json chart = {{"study", study ? text(*study, "name") : ""},
                {"metric", metric},
                {"cost", cost},
                {"x_label", x_label(cost)},
                {"y_label", y_label(metric)},
                {"boundaries", boundaries_of(report)}};
  json points = json::array(), failed = json::array(), undefined = json::array(), pending = json::array();
  json variants = json::array();
  for (const json& v : list(report, "variants")) {
    const std::string id = text(v, "id"), status = text(v, "status");
    variants.push_back({{"id", id}, {"axis", text(v, "axis")}, {"value_text", label_of(v)}, {"status", status}});
    const json role = boundary_role(v, chart["boundaries"]);
    if (status == "failed") {
      failed.push_back(failed_entry(v, role));
    } else if (status != "done") {
      pending.push_back(id);
    } else if (const Sample s = sample_of(v, metric, cost); !s.y) {
      undefined.push_back(undefined_entry(v, cost, s.reason));
    } else {
      points.push_back({{"id", id}, {"axis", text(v, "axis")}, {"value_text", label_of(v)}, {"status", status},
                        {"x", *cost_of(v, cost)}, {"y", *s.y}, {"boundary", role}});
    }
  }
  chart["floor"] = place_at_floor(points);
  chart["front"] = mark_front(points);
  chart["points"] = std::move(points);
  chart["failed"] = std::move(failed);
  chart["undefined"] = std::move(undefined);
  chart["pending"] = std::move(pending);
  chart["variants"] = std::move(variants);
  return chart;
}

}  // namespace talus::api
