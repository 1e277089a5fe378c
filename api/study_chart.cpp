// The cost-error chart of a fidelity study (study_chart.h): the chart's data from the report,
// then its CSV and SVG renderings of that data.
#include "study_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/numbers.h"
#include "common/pareto.h"
#include "common/study_errors.h"
#include "common/study_knobs.h"
#include "svg.h"

namespace talus::api {

namespace {

using nlohmann::json;

constexpr const char* kEnergyDrift = "energy_drift";
constexpr double kEmptyFloor = 1e-6;   // the floor when no y is positive
constexpr double kFloorFactor = 10;    // the floor: one decade below the smallest positive y

// ---------------------------------------------------------------------------------------------
// The chart's data

// `key` of an object, or nullptr.
const json* field(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::string text(const json& j, const char* key) {
  const json* f = field(j, key);
  return f && f->is_string() ? f->get<std::string>() : std::string();
}

std::optional<double> number(const json& j, const char* key) {
  const json* f = field(j, key);
  if (!f || !f->is_number()) return std::nullopt;
  return f->get<double>();
}

json get_or_null(const json& j, const char* key) {
  const json* f = field(j, key);
  return f ? *f : json(nullptr);
}

bool flag(const json& j, const char* key) { return get_or_null(j, key) == true; }

// The array `key` of an object, or an empty one.
const json& list(const json& j, const char* key) {
  static const json empty = json::array();
  const json* l = field(j, key);
  return l && l->is_array() ? *l : empty;
}

std::optional<double> cost_of(const json& v, const std::string& cost) {
  const json* c = field(v, "cost");
  return c ? number(*c, cost.c_str()) : std::nullopt;
}

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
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

// ---------------------------------------------------------------------------------------------
// CSV

namespace {

// A text field, quoted when it holds a comma, quote or line break.
std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' || c == '\r' ? ' ' : c);
  return q + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_number()) return common::csv_number(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return csv_text(v.get<std::string>());
  return "";
}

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
    std::vector<std::string> row = {csv_text(id), csv_text(text(v, "axis")), csv_text(text(v, "value_text")),
                                    csv_text(text(v, "status"))};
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
    for (const json& f : {x, y}) row.push_back(csv_value(f));
    row.push_back(at_floor ? "true" : "false");
    row.push_back(pareto ? "true" : "false");
    for (const json& f : {boundary, code, message}) row.push_back(csv_value(f));
    out += common::csv_line(row);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// SVG

namespace {

// The page [px]: the title above, the failed band between the title and the plot, the plot,
// the tick labels, x title and the lists of variants not plotted below, legend and boundary box
// right of the plot.
constexpr double kWidth = 980;
constexpr double kPlotLeft = 112;         // room for the y tick labels and title (two lines)
constexpr double kPanelWidth = 310;       // the legend and boundary box, right of the plot
constexpr double kPanelGap = 24;          // between the plot and the panel
constexpr double kHeaderHeight = 58;      // title and summary line
constexpr double kPlotHeight = 420;
constexpr double kBandRowHeight = 20;     // one row of failed marks
constexpr double kBandPadding = 8;
constexpr double kBandGap = 10;           // between the band and the plot
constexpr double kYTitleX = 18;           // the y title's first line, and the step to its second
constexpr double kYTitleLine = 16;
constexpr double kBelowPlot = 60;         // tick labels and the x title
constexpr double kNoteLineHeight = 16;    // a line of the lists under the plot
constexpr double kPanelLineHeight = 18;
constexpr double kMargin = 16;
constexpr double kCharWidth = 6.6;        // a 12 px sans-serif character, roughly
constexpr double kPointRadius = 5;
constexpr double kLabelCharWidth = 6.1;   // an 11 px label character, roughly
constexpr double kLabelHeight = 12;
constexpr double kLogPadding = 0.15;      // decades of room around the data
constexpr double kFloorLabelRoom = 0.3;   // decades above the floor without a decade label
constexpr double kMaxMinorDecades = 6;    // minor ticks (2..9 x 10^k) up to this span
constexpr double kMaxDecadeLabelsX = 9;   // beyond, every other decade labelled (or fewer)
constexpr double kMaxDecadeLabelsY = 12;
constexpr std::size_t kLabelNames = 3;    // names in the label of coincident points

constexpr const char* kBoundaryColour = "#b2182b";
constexpr const char* kFailedColour = "#d7301f";
constexpr const char* kReferenceColour = "#555555";
constexpr const char* kAxisColours[] = {"#0072b2", "#009e73", "#d55e00", "#cc79a7",
                                        "#56b4e9", "#e69f00", "#7f3c8d", "#3969ac"};

// A coordinate: "%.1f", "0" when not finite (never "nan" in the output).
std::string px(double v) {
  if (!std::isfinite(v)) return "0";
  char b[40];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

double number_or(const json& j, const char* key, double fallback) {
  const auto n = number(j, key);
  return n && std::isfinite(*n) ? *n : fallback;
}

// A log10 axis: [lo, hi] in decades onto pixels [p0, p1].
struct LogAxis {
  double lo = 0, hi = 1, p0 = 0, p1 = 1;
  double operator()(double v) const { return at_decade(v > 0 && std::isfinite(v) ? std::log10(v) : lo); }
  double at_decade(double d) const { return p0 + (d - lo) / (hi - lo) * (p1 - p0); }
};

// Whole decades around [min, max] (at least one), or 1..10 without data.
LogAxis decade_axis(double min, double max, double p0, double p1) {
  if (!(min > 0) || !(max >= min) || !std::isfinite(max)) return {0, 1, p0, p1};
  const double lo = std::floor(std::log10(min) - kLogPadding), hi = std::ceil(std::log10(max) + kLogPadding);
  return {lo, std::max(hi, lo + 1), p0, p1};
}

// The page's boxes.
struct Layout {
  double plot_left = kPlotLeft, plot_right = kWidth - kPanelWidth - kPanelGap;
  double band_top = kHeaderHeight, plot_top = 0, plot_bottom = 0, height = 0;
  std::vector<std::vector<std::size_t>> band_rows;  // failed variants per row of the band
  std::vector<std::string> notes;                   // lines under the plot
};

std::string failed_text(const json& f) { return text(f, "id") + " (" + text(f, "code") + ")"; }

double failed_width(const json& f) { return 22 + kCharWidth * double(failed_text(f).size()) + 14; }

// The failed variants flowed into rows the width of the plot.
std::vector<std::vector<std::size_t>> band_rows(const json& failed, double width) {
  std::vector<std::vector<std::size_t>> rows;
  double used = width;
  for (std::size_t i = 0; i < failed.size(); ++i) {
    const double w = failed_width(failed[i]);
    if (rows.empty() || used + w > width) {
      rows.emplace_back();
      used = 0;
    }
    rows.back().push_back(i);
    used += w;
  }
  return rows;
}

// "head: a, b, c" wrapped to lines of at most `chars` characters.
void wrap_into(std::vector<std::string>& lines, const std::string& head, const std::vector<std::string>& items,
               std::size_t chars) {
  if (items.empty()) return;
  std::string line = head + ": ";
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string item = items[i] + (i + 1 < items.size() ? ", " : "");
    if (line.size() + item.size() > chars && line.size() > head.size() + 2) {
      lines.push_back(line);
      line = "    ";
    }
    line += item;
  }
  lines.push_back(line);
}

std::vector<std::string> notes_of(const json& chart, double width) {
  const auto chars = static_cast<std::size_t>(width / kCharWidth);
  // The undefined ones by reason, reasons in the order they come.
  std::vector<std::pair<std::string, std::vector<std::string>>> undefined;
  for (const json& u : list(chart, "undefined")) {
    const std::string reason = text(u, "reason");
    auto it = std::find_if(undefined.begin(), undefined.end(), [&](const auto& r) { return r.first == reason; });
    if (it == undefined.end()) it = undefined.insert(undefined.end(), {reason, {}});
    it->second.push_back(text(u, "id"));
  }
  std::vector<std::string> pending, lines;
  for (const json& p : list(chart, "pending"))
    if (p.is_string()) pending.push_back(p.get<std::string>());
  for (const auto& [reason, ids] : undefined) wrap_into(lines, "not plotted (" + reason + ")", ids, chars);
  wrap_into(lines, "not plotted (pending)", pending, chars);
  return lines;
}

// The panel's height: the legend, then the boundary box.
double legend_height(const json& chart);
double boundary_box_height(const json& chart);

Layout layout_of(const json& chart) {
  Layout l;
  l.band_rows = band_rows(list(chart, "failed"), l.plot_right - l.plot_left - 2 * kBandPadding);
  const double band = l.band_rows.empty() ? 0 : double(l.band_rows.size()) * kBandRowHeight + 2 * kBandPadding;
  l.plot_top = l.band_top + band + kBandGap;
  l.plot_bottom = l.plot_top + kPlotHeight;
  l.notes = notes_of(chart, kWidth - l.plot_left - kMargin);
  const double below = l.plot_bottom + kBelowPlot + double(l.notes.size()) * kNoteLineHeight + kMargin;
  const double panel = l.plot_top + legend_height(chart) + kPanelLineHeight + boundary_box_height(chart) + kMargin;
  l.height = std::max(below, panel);
  return l;
}

// The axes' colours, in the order the axes appear among the points (the reference grey).
std::map<std::string, std::string> axis_colours(const json& points) {
  std::map<std::string, std::string> out;
  std::size_t next = 0;
  for (const json& p : points) {
    const std::string axis = text(p, "axis");
    if (out.count(axis)) continue;
    out[axis] = axis == "reference" ? kReferenceColour : kAxisColours[next++ % std::size(kAxisColours)];
  }
  return out;
}

std::vector<std::string> axes_in_order(const json& points) {
  std::vector<std::string> out;
  for (const json& p : points)
    if (std::find(out.begin(), out.end(), text(p, "axis")) == out.end()) out.push_back(text(p, "axis"));
  return out;
}

bool any_at_floor(const json& points) {
  return std::any_of(points.begin(), points.end(), [](const json& p) { return flag(p, "at_floor"); });
}

struct Axes {
  LogAxis x, y;
  bool floor_shown = false;
  double floor = kEmptyFloor;
};

Axes axes_of(const json& chart, const Layout& l) {
  const json& points = list(chart, "points");
  Axes a;
  a.floor = number_or(chart, "floor", kEmptyFloor);
  a.floor_shown = any_at_floor(points);
  double x0 = HUGE_VAL, x1 = 0, y0 = HUGE_VAL, y1 = 0;
  for (const json& p : points) {
    const double x = number_or(p, "x", 0), y = number_or(p, "y_plot", 0);
    if (x > 0) x0 = std::min(x0, x), x1 = std::max(x1, x);
    if (y > 0) y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  a.x = decade_axis(x0, x1, l.plot_left, l.plot_right);
  a.y = decade_axis(y0, y1, l.plot_bottom, l.plot_top);
  // Above the floor, nothing lies lower: the axis starts just under it.
  if (a.floor_shown && a.floor > 0) a.y.lo = std::min(a.y.hi - 1, std::log10(a.floor) - kLogPadding);
  return a;
}

// The decades labelled plainly (0.001 ... 10000); an axis reaching past them labels every
// decade as a power of ten.
constexpr int kPlainDecades[] = {-3, 4};

bool plain_decades(const LogAxis& a) {
  return std::ceil(a.lo) >= kPlainDecades[0] && std::floor(a.hi) <= kPlainDecades[1];
}

// 10^e: plain ("0.01", "1000") or 10 with a superscript e.
std::string decade_text(int e, bool plain) {
  if (plain) return format_number(std::pow(10.0, e));
  return "10<tspan dy=\"-6\" font-size=\"9\">" + std::to_string(e) + "</tspan>";
}

// Every how many decades a label goes, for at most `labels` of them.
int decade_step(const LogAxis& a, double labels) { return std::max(1, int(std::ceil((a.hi - a.lo) / labels))); }

void write_x_ticks(std::ostringstream& s, const LogAxis& x, const Layout& l) {
  const int step = decade_step(x, kMaxDecadeLabelsX);
  for (int e = int(std::ceil(x.lo)); e <= int(std::floor(x.hi)); ++e) {
    if (e % step != 0) continue;
    const double at = x.at_decade(e);
    s << "<line class=\"grid\" x1=\"" << px(at) << "\" y1=\"" << px(l.plot_top) << "\" x2=\"" << px(at) << "\" y2=\""
      << px(l.plot_bottom) << "\" stroke=\"#e4e4e4\"/>\n";
    s << "<text class=\"xtick\" x=\"" << px(at) << "\" y=\"" << px(l.plot_bottom + 18) << "\" text-anchor=\"middle\">"
      << decade_text(e, plain_decades(x)) << "</text>\n";
  }
  if (x.hi - x.lo > kMaxMinorDecades) return;
  for (int e = int(std::floor(x.lo)); e < int(std::ceil(x.hi)); ++e)
    for (int m = 2; m <= 9; ++m) {
      const double v = m * std::pow(10.0, e);
      if (std::log10(v) <= x.lo || std::log10(v) >= x.hi) continue;
      s << "<line class=\"minor\" x1=\"" << px(x(v)) << "\" y1=\"" << px(l.plot_bottom) << "\" x2=\"" << px(x(v))
        << "\" y2=\"" << px(l.plot_bottom - 4) << "\" stroke=\"#333\"/>\n";
    }
}

void write_y_ticks(std::ostringstream& s, const Axes& a, const Layout& l, const char* floor_text) {
  const double floor_decade = a.floor_shown ? std::log10(a.floor) : -HUGE_VAL;
  const int step = decade_step(a.y, kMaxDecadeLabelsY);
  for (int e = int(std::ceil(a.y.lo)); e <= int(std::floor(a.y.hi)); ++e) {
    if (e % step != 0 || e < floor_decade + kFloorLabelRoom) continue;  // below the floor, or on its label
    const double at = a.y.at_decade(e);
    s << "<line class=\"grid\" x1=\"" << px(l.plot_left) << "\" y1=\"" << px(at) << "\" x2=\"" << px(l.plot_right)
      << "\" y2=\"" << px(at) << "\" stroke=\"#e4e4e4\"/>\n";
    s << "<text class=\"ytick\" x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(at + 4) << "\" text-anchor=\"end\">"
      << decade_text(e, plain_decades(a.y)) << "</text>\n";
  }
  if (!a.floor_shown) return;
  const double at = a.y(a.floor);
  s << "<line class=\"floor-line\" x1=\"" << px(l.plot_left) << "\" y1=\"" << px(at) << "\" x2=\"" << px(l.plot_right)
    << "\" y2=\"" << px(at) << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>\n";
  s << "<text class=\"ytick floor\" x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(at + 4)
    << "\" text-anchor=\"end\">" << floor_text << "</text>\n";
}

// A title in one line, or two (split at the space nearest the middle) when longer than `room` px.
std::vector<std::string> split_title(const std::string& title, double room) {
  if (kCharWidth * double(title.size()) <= room) return {title};
  auto off_middle = [&](std::size_t i) { return std::abs(long(2 * i) - long(title.size())); };
  std::size_t best = std::string::npos;
  for (std::size_t i = title.find(' '); i != std::string::npos; i = title.find(' ', i + 1))
    if (best == std::string::npos || off_middle(i) < off_middle(best)) best = i;
  if (best == std::string::npos) return {title};
  return {title.substr(0, best), title.substr(best + 1)};
}

void write_axes(std::ostringstream& s, const json& chart, const Axes& a, const Layout& l) {
  if (list(chart, "points").empty())
    s << "<text class=\"empty\" x=\"" << px((l.plot_left + l.plot_right) / 2) << "\" y=\""
      << px((l.plot_top + l.plot_bottom) / 2) << "\" text-anchor=\"middle\" font-size=\"14\" fill=\"#888\">"
      << "no variant to plot</text>\n";
  s << "<rect class=\"frame\" x=\"" << px(l.plot_left) << "\" y=\"" << px(l.plot_top) << "\" width=\""
    << px(l.plot_right - l.plot_left) << "\" height=\"" << px(l.plot_bottom - l.plot_top)
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  write_x_ticks(s, a.x, l);
  write_y_ticks(s, a, l, text(chart, "metric") == kEnergyDrift ? "0" : "0 (exact)");
  s << "<text class=\"x-title\" x=\"" << px((l.plot_left + l.plot_right) / 2) << "\" y=\"" << px(l.plot_bottom + 44)
    << "\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(text(chart, "x_label")) << " (log scale)</text>\n";
  const auto lines = split_title(text(chart, "y_label") + " (log scale)", l.plot_bottom - l.plot_top);
  for (std::size_t i = 0; i < lines.size(); ++i)
    s << "<text class=\"y-title\" transform=\"translate(" << px(kYTitleX + kYTitleLine * double(i)) << " "
      << px((l.plot_top + l.plot_bottom) / 2) << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">"
      << xml_escape(lines[i]) << "</text>\n";
}

std::string summary_of(const json& chart) {
  const json& points = list(chart, "points");
  const auto exact = std::count_if(points.begin(), points.end(), [](const json& p) { return flag(p, "at_floor"); });
  return std::to_string(list(chart, "variants").size()) + " variants: " + std::to_string(points.size()) +
         " plotted (" + std::to_string(list(chart, "front").size()) + " on the Pareto front, " +
         std::to_string(exact) + " at 0), " + std::to_string(list(chart, "failed").size()) + " failed, " +
         std::to_string(list(chart, "undefined").size()) + " with " + text(chart, "metric") + " undefined, " +
         std::to_string(list(chart, "pending").size()) + " pending";
}

void write_header(std::ostringstream& s, const json& chart, const Layout& l) {
  const std::string metric = text(chart, "metric");
  const std::string what = metric == kEnergyDrift ? "energy drift" : metric + " error";
  const std::string title = "Study " + text(chart, "study") + ": " + what + " against " + text(chart, "cost");
  s << "<title>" << xml_escape(title) << "</title>\n";
  s << "<text class=\"title\" x=\"" << px(l.plot_left) << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">"
    << xml_escape(title) << "</text>\n";
  s << "<text class=\"summary\" x=\"" << px(l.plot_left) << "\" y=\"44\" fill=\"#333\">"
    << xml_escape(summary_of(chart)) << "</text>\n";
}

// An "x" of half-size r at (x, y).
void write_cross(std::ostringstream& s, double x, double y, double r, const char* cls, const char* colour) {
  s << "<path class=\"" << cls << "\" d=\"M " << px(x - r) << " " << px(y - r) << " L " << px(x + r) << " "
    << px(y + r) << " M " << px(x - r) << " " << px(y + r) << " L " << px(x + r) << " " << px(y - r)
    << "\" stroke=\"" << colour << "\" stroke-width=\"2.5\" fill=\"none\"/>";
}

// A diamond of half-size r around (x, y): the stability-boundary marker.
void write_diamond(std::ostringstream& s, double x, double y, double r, const char* cls) {
  s << "<path class=\"" << cls << "\" d=\"M " << px(x) << " " << px(y - r) << " L " << px(x + r) << " " << px(y)
    << " L " << px(x) << " " << px(y + r) << " L " << px(x - r) << " " << px(y) << " Z\" fill=\"none\" stroke=\""
    << kBoundaryColour << "\" stroke-width=\"2\"/>";
}

void write_failed_band(std::ostringstream& s, const json& chart, const Layout& l) {
  if (l.band_rows.empty()) return;
  const json& failed = list(chart, "failed");
  s << "<rect class=\"failed-band\" x=\"" << px(l.plot_left) << "\" y=\"" << px(l.band_top) << "\" width=\""
    << px(l.plot_right - l.plot_left) << "\" height=\"" << px(l.plot_top - kBandGap - l.band_top)
    << "\" fill=\"#fdecea\" stroke=\"#f4b6ae\"/>\n";
  s << "<text x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(l.band_top + kBandPadding + 14)
    << "\" text-anchor=\"end\" fill=\"" << kFailedColour << "\">failed</text>\n";
  for (std::size_t r = 0; r < l.band_rows.size(); ++r) {
    double x = l.plot_left + kBandPadding + 8;
    const double y = l.band_top + kBandPadding + kBandRowHeight * (double(r) + 0.5);
    for (std::size_t i : l.band_rows[r]) {
      const json& f = failed[i];
      const bool on_boundary = !get_or_null(f, "boundary").is_null();
      s << "<g class=\"failed" << (on_boundary ? " boundary" : "") << "\"><title>"
        << xml_escape(text(f, "id") + ": " + text(f, "code") + ": " + text(f, "message")) << "</title>";
      write_cross(s, x, y, 5, "failed-mark", kFailedColour);
      if (on_boundary) write_diamond(s, x, y, 9, "boundary-mark");
      s << "<text x=\"" << px(x + 14) << "\" y=\"" << px(y + 4) << "\">" << xml_escape(failed_text(f))
        << "</text></g>\n";
      x += failed_width(f);
    }
  }
}

struct Placed {
  const json* point;
  double cx, cy;
};

std::vector<Placed> place(const json& points, const Axes& a) {
  std::vector<Placed> out;
  for (const json& p : points) out.push_back({&p, a.x(number_or(p, "x", 0)), a.y(number_or(p, "y_plot", 0))});
  return out;
}

// The front as a step line by increasing cost: down from the top of the plot to the cheapest
// point, across and down to each next one, then across to the right edge.
void write_front(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed, const Layout& l) {
  std::vector<const Placed*> front;
  for (const json& id : list(chart, "front"))
    for (const Placed& p : placed)
      if (id.is_string() && text(*p.point, "id") == id.get<std::string>()) front.push_back(&p);
  if (front.empty()) return;
  s << "<polyline class=\"front\" fill=\"none\" stroke=\"#222\" stroke-width=\"1.5\" points=\"" << px(front[0]->cx)
    << "," << px(l.plot_top) << " ";
  for (std::size_t i = 0; i < front.size(); ++i) {
    if (i) s << px(front[i]->cx) << "," << px(front[i - 1]->cy) << " ";
    s << px(front[i]->cx) << "," << px(front[i]->cy) << " ";
  }
  s << px(l.plot_right) << "," << px(front.back()->cy) << "\"><title>Pareto front</title></polyline>\n";
}

std::string point_tip(const json& p, const json& chart) {
  const std::string y = flag(p, "at_floor") ? "0 (exact)" : format_number(number_or(p, "y", 0));
  std::string tip = text(p, "id") + ": " + text(chart, "cost") + " = " + format_number(number_or(p, "x", 0)) + ", " +
                    text(chart, "metric") + " = " + y;
  if (flag(p, "pareto")) tip += "; on the Pareto front";
  if (text(p, "boundary") == "largest_passing") tip += "; largest passing " + text(p, "axis");
  return tip;
}

void write_points(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed) {
  const auto colours = axis_colours(list(chart, "points"));
  for (const Placed& q : placed) {
    const json& p = *q.point;
    const bool pareto = flag(p, "pareto"), boundary = text(p, "boundary") == "largest_passing";
    std::string cls = "point";
    if (pareto) cls += " pareto";
    if (flag(p, "at_floor")) cls += " floor";
    if (boundary) cls += " boundary";
    s << "<circle class=\"" << cls << "\" data-id=\"" << xml_escape(text(p, "id")) << "\" cx=\"" << px(q.cx)
      << "\" cy=\"" << px(q.cy) << "\" r=\"" << kPointRadius << "\" fill=\"" << colours.at(text(p, "axis"))
      << "\" stroke=\"" << (pareto ? "#111" : "white") << "\" stroke-width=\"" << (pareto ? 2 : 1) << "\"><title>"
      << xml_escape(point_tip(p, chart)) << "</title></circle>\n";
    if (boundary) write_diamond(s, q.cx, q.cy, kPointRadius + 5, "boundary-mark");
  }
}

// A box on the page [px], for keeping labels apart.
struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// The text of the label of coincident points: their knob values (the largest passing one of a
// boundary axis said so), at most kLabelNames of them.
std::string label_text(const std::vector<const Placed*>& group) {
  std::string label;
  for (std::size_t i = 0; i < group.size() && i < kLabelNames; ++i) {
    const json& p = *group[i]->point;
    label += (i ? ", " : "") + text(p, "value_text");
    if (text(p, "boundary") == "largest_passing") label += " (largest passing)";
  }
  if (group.size() > kLabelNames) label += " +" + std::to_string(group.size() - kLabelNames);
  return label;
}

// The points grouped by place (to the pixel), in the order they come.
std::vector<std::vector<const Placed*>> by_place(const std::vector<Placed>& placed) {
  std::map<std::pair<long, long>, std::size_t> index;
  std::vector<std::vector<const Placed*>> groups;
  for (const Placed& q : placed) {
    const auto [it, fresh] = index.insert({{std::lround(q.cx), std::lround(q.cy)}, groups.size()});
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(&q);
  }
  return groups;
}

// The label's box: right above the point, else right below, left above, left below, whichever
// first stays in the plot and clear of the labels and points already there (else the clearest).
Box label_box(double cx, double cy, double width, const std::vector<Box>& taken, const Layout& l) {
  const double gap = kPointRadius + 3;
  const Box candidates[] = {{cx + gap, cy - gap - kLabelHeight, cx + gap + width, cy - gap},
                            {cx + gap, cy + gap, cx + gap + width, cy + gap + kLabelHeight},
                            {cx - gap - width, cy - gap - kLabelHeight, cx - gap, cy - gap},
                            {cx - gap - width, cy + gap, cx - gap, cy + gap + kLabelHeight}};
  const Box* best = &candidates[0];
  long fewest = -1;
  for (const Box& b : candidates) {
    long clashes = std::count_if(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); });
    if (b.x0 < l.plot_left || b.x1 > l.plot_right || b.y0 < l.plot_top || b.y1 > l.plot_bottom) clashes += 1;
    if (clashes == 0) return b;
    if (fewest < 0 || clashes < fewest) best = &b, fewest = clashes;
  }
  return *best;
}

// One label per place: the knob values of the points there.
void write_labels(std::ostringstream& s, const std::vector<Placed>& placed, const Layout& l) {
  std::vector<Box> taken;
  for (const Placed& q : placed)
    taken.push_back({q.cx - kPointRadius, q.cy - kPointRadius, q.cx + kPointRadius, q.cy + kPointRadius});
  for (const auto& group : by_place(placed)) {
    const std::string label = label_text(group);
    const Box b = label_box(group[0]->cx, group[0]->cy, kLabelCharWidth * double(label.size()), taken, l);
    taken.push_back(b);
    const bool boundary = label.find("(largest passing)") != std::string::npos;
    s << "<text class=\"label\" x=\"" << px(b.x0) << "\" y=\"" << px(b.y1 - 2) << "\" font-size=\"11\""
      << (boundary ? std::string(" fill=\"") + kBoundaryColour + "\"" : "") << ">" << xml_escape(label)
      << "</text>\n";
  }
}

double legend_height(const json& chart) {
  const json& points = list(chart, "points");
  return kPanelLineHeight * double(axes_in_order(points).size() + 6 + (any_at_floor(points) ? 1 : 0));
}

// The legend: the axes' colours, then the marks.
void write_legend(std::ostringstream& s, const json& chart, const Layout& l) {
  const json& points = list(chart, "points");
  const auto colours = axis_colours(points);
  const double x = l.plot_right + kPanelGap + 10;
  double y = l.plot_top + 10;
  s << "<g class=\"legend\">\n<text x=\"" << px(x - 10) << "\" y=\"" << px(y) << "\" font-weight=\"bold\">"
    << "legend</text>\n";
  auto line = [&](const std::string& what) {
    s << "<text x=\"" << px(x + 16) << "\" y=\"" << px(y + 4) << "\">" << xml_escape(what) << "</text>\n";
  };
  for (const std::string& axis : axes_in_order(points)) {
    y += kPanelLineHeight;
    s << "<circle class=\"legend-axis\" cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"" << kPointRadius
      << "\" fill=\"" << colours.at(axis) << "\"/>";
    line(axis == "reference" ? "reference" : "axis " + axis);
  }
  y += kPanelLineHeight;
  s << "<circle class=\"legend-pareto\" cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"" << kPointRadius
    << "\" fill=\"#bbb\" stroke=\"#111\" stroke-width=\"2\"/>";
  line("on the Pareto front (black ring)");
  y += kPanelLineHeight;
  s << "<polyline class=\"legend-front\" fill=\"none\" stroke=\"#222\" stroke-width=\"1.5\" points=\"" << px(x - 8)
    << "," << px(y - 6) << " " << px(x) << "," << px(y - 6) << " " << px(x) << "," << px(y + 4) << " " << px(x + 8)
    << "," << px(y + 4) << "\"/>";
  line("Pareto front (step line)");
  if (any_at_floor(points)) {
    y += kPanelLineHeight;
    s << "<line class=\"legend-floor\" x1=\"" << px(x - 8) << "\" y1=\"" << px(y) << "\" x2=\"" << px(x + 8)
      << "\" y2=\"" << px(y) << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>";
    line(std::string(text(chart, "metric") == kEnergyDrift ? "0" : "0 (exact)") + ": drawn at " +
         format_number(number_or(chart, "floor", kEmptyFloor)));
  }
  y += kPanelLineHeight;
  write_diamond(s, x, y, 7, "legend-boundary");
  line("largest passing / failing on a boundary axis");
  y += kPanelLineHeight;
  write_cross(s, x, y, 5, "legend-failed", kFailedColour);
  line("failed (band above the plot)");
  s << "</g>\n";
}

// A line of text at (x, y), its leading spaces an indent.
void write_line(std::ostringstream& s, double x, double y, const std::string& line, const char* attributes) {
  const std::size_t indent = std::min(line.find_first_not_of(' '), line.size());
  s << "<text x=\"" << px(x + kCharWidth * double(indent)) << "\" y=\"" << px(y) << "\"" << attributes << ">"
    << xml_escape(line.substr(indent)) << "</text>\n";
}

// The lines of the boundary box: a heading, then per axis its name and its boundary.
std::vector<std::string> boundary_lines(const json& chart) {
  std::vector<std::string> lines = {"stability boundary"};
  const json* b = field(chart, "boundaries");
  if (!b || !b->is_object() || b->empty()) lines.push_back("no numeric axis");
  else
    for (const auto& [knob, e] : b->items()) {
      lines.push_back(knob + ":");
      lines.push_back("  " + text(e, "text"));
    }
  return lines;
}

double boundary_box_height(const json& chart) {
  return kPanelLineHeight * double(boundary_lines(chart).size()) + 10;
}

void write_boundary_box(std::ostringstream& s, const json& chart, const Layout& l) {
  const std::vector<std::string> lines = boundary_lines(chart);
  const double x = l.plot_right + kPanelGap, y = l.plot_top + legend_height(chart) + kPanelLineHeight;
  s << "<g class=\"boundaries\">\n<rect x=\"" << px(x) << "\" y=\"" << px(y) << "\" width=\""
    << px(kPanelWidth - kMargin) << "\" height=\"" << px(boundary_box_height(chart))
    << "\" fill=\"#fafafa\" stroke=\"" << kBoundaryColour << "\"/>\n";
  for (std::size_t i = 0; i < lines.size(); ++i)
    write_line(s, x + 8, y + 16 + kPanelLineHeight * double(i), lines[i], i ? "" : " font-weight=\"bold\"");
  s << "</g>\n";
}

void write_notes(std::ostringstream& s, const Layout& l) {
  for (std::size_t i = 0; i < l.notes.size(); ++i)
    write_line(s, l.plot_left, l.plot_bottom + kBelowPlot + kNoteLineHeight * double(i), l.notes[i],
               " class=\"not-plotted\" fill=\"#555\"");
}

}  // namespace

std::string study_chart_svg(const json& chart) {
  const Layout l = layout_of(chart);
  const Axes a = axes_of(chart, l);
  const std::vector<Placed> placed = place(list(chart, "points"), a);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(kWidth) << "\" height=\"" << px(l.height)
    << "\" viewBox=\"0 0 " << px(kWidth) << " " << px(l.height) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  write_header(s, chart, l);
  write_failed_band(s, chart, l);
  write_axes(s, chart, a, l);
  write_front(s, chart, placed, l);
  write_points(s, chart, placed);
  write_labels(s, placed, l);
  write_legend(s, chart, l);
  write_boundary_box(s, chart, l);
  write_notes(s, l);
  s << "</svg>\n";
  return s.str();
}

}  // namespace talus::api
