// The cost-error chart of a fidelity study (api/study_chart.h) over small hand-made reports:
// which variants are plotted, the Pareto front of the chosen metric and cost, the floor of exact
// points, the failed band, the stability boundary, the log placement and the degenerate inputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/study_errors.h"
#include "study_chart.h"

using nlohmann::json;
using namespace talus;

namespace {

// Seven variants of a one-at-a-time study; costs and errors chosen so the fronts can be worked out
// by hand:
//   variant          particle_steps  wall  max_f_boul  rebound_velocity  energy_drift (mean, worst)
//   reference        1000            10    0           0                 0.001, 0.002
//   tsf=0.2 (a)      500             1     0.01        0.04              0.003, 0.02
//   tsf=0.4 (b)      200             5     0.02        0.01              0.01,  0.04
//   tsf=1            failed (unstable)
//   domain=3 (c)     100             2     0.3         undefined         0.002, 0.005
//   domain=5 (d)     300             3     0.05        0.005             (absent)
//   early_stop=true  pending
// The report's own front is for max_f_boul against particle_steps: c, b, a, reference.
const char* const kReport = R"({
  "study": {"name": "hand-made", "design": "one_at_a_time", "variants": 7},
  "variants": [
    {"id": "reference", "axis": "reference", "value": {"time_step_factor": 0.1, "domain": 4},
     "value_text": "reference", "status": "done", "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 10, "core_seconds": 10,
              "particle_steps": 1000, "steps": 100, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0, "worst": 0, "of_mean": 0, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0, "worst": 0, "of_mean": 0, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.001, "worst": 0.002}},
    {"id": "time_step_factor=0.2", "axis": "time_step_factor", "value": 0.2, "value_text": "0.2", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 1, "core_seconds": 1,
              "particle_steps": 500, "steps": 50, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.01, "worst": 0.02, "of_mean": 0.005, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.04, "worst": 0.05, "of_mean": 0.01, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.003, "worst": 0.02}},
    {"id": "time_step_factor=0.4", "axis": "time_step_factor", "value": 0.4, "value_text": "0.4", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 5, "core_seconds": 5,
              "particle_steps": 200, "steps": 20, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.02, "worst": 0.03, "of_mean": 0.01, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.01, "worst": 0.02, "of_mean": 0.01, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.01, "worst": 0.04}},
    {"id": "time_step_factor=1", "axis": "time_step_factor", "value": 1, "value_text": "1", "status": "failed",
     "same_as_reference": false, "pareto": false, "errors": null,
     "failure": {"code": "unstable", "message": "unstable at t = 0.03 s: drift 5.1 %, above 5 %", "location": 0},
     "cost": {"wall": 0, "core_seconds": 0, "particle_steps": 0, "steps": 0, "grains": 0, "simulated": 0, "runs": 0},
     "energy_drift": {"mean": null, "worst": null}},
    {"id": "domain=3", "axis": "domain", "value": 3, "value_text": "3", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 2, "core_seconds": 2,
              "particle_steps": 100, "steps": 100, "grains": 0, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.3, "worst": 0.5, "of_mean": 0.2, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": null, "worst": null, "of_mean": null, "compared": 0,
                                     "reason": "no rebound in the reference"}},
     "energy_drift": {"mean": 0.002, "worst": 0.005}},
    {"id": "domain=5", "axis": "domain", "value": 5, "value_text": "5", "status": "done",
     "same_as_reference": false, "pareto": false, "failure": null,
     "cost": {"wall": 3, "core_seconds": 3,
              "particle_steps": 300, "steps": 100, "grains": 2, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.05, "worst": 0.06, "of_mean": 0.04, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.005, "worst": 0.006, "of_mean": 0.001, "compared": 1, "reason": null}}},
    {"id": "early_stop=true", "axis": "early_stop", "value": true, "value_text": "true", "status": "pending",
     "same_as_reference": false, "pareto": false, "failure": null, "errors": null,
     "cost": {"wall": 0, "core_seconds": 0, "particle_steps": 0, "steps": 0, "grains": 0, "simulated": 0, "runs": 0}}
  ],
  "pareto": {"metric": "max_f_boul", "cost": "particle_steps", "error": "mean",
             "front": ["domain=3", "time_step_factor=0.4", "time_step_factor=0.2", "reference"]},
  "boundaries": {
    "time_step_factor": {"largest_passing": 0.4, "smallest_failing": 1, "monotonic": true},
    "domain": {"largest_passing": 5, "smallest_failing": null, "monotonic": true}
  }
})";

json report() { return json::parse(kReport); }

std::vector<std::string> ids(const json& list) {
  std::vector<std::string> out;
  for (const json& e : list) out.push_back(e.is_string() ? e.get<std::string>() : e["id"].get<std::string>());
  return out;
}

const json& point(const json& chart, const std::string& id) {
  for (const json& p : chart["points"])
    if (p["id"] == id) return p;
  throw std::runtime_error("no point " + id);
}

// The SVG's circles: their attributes by name.
std::vector<std::map<std::string, std::string>> circles(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex tag("<circle\\b([^>]*)>"), attribute("([a-zA-Z_:-]+)=\"([^\"]*)\"");
  for (auto t = std::sregex_iterator(svg.begin(), svg.end(), tag); t != std::sregex_iterator(); ++t) {
    std::map<std::string, std::string> a;
    const std::string body = (*t)[1];
    for (auto m = std::sregex_iterator(body.begin(), body.end(), attribute); m != std::sregex_iterator(); ++m)
      a[(*m)[1]] = (*m)[2];
    out.push_back(a);
  }
  return out;
}

bool has_class(const std::map<std::string, std::string>& element, const std::string& name) {
  const auto it = element.find("class");
  if (it == element.end()) return false;
  std::istringstream words(it->second);
  for (std::string w; words >> w;)
    if (w == name) return true;
  return false;
}

std::vector<std::map<std::string, std::string>> plotted(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  for (const auto& c : circles(svg))
    if (has_class(c, "point")) out.push_back(c);
  return out;
}

const std::map<std::string, std::string>& circle_of(const std::vector<std::map<std::string, std::string>>& cs,
                                                     const std::string& id) {
  for (const auto& c : cs)
    if (c.count("data-id") && c.at("data-id") == id) return c;
  throw std::runtime_error("no circle " + id);
}

// The x (or y) coordinates of the decade tick labels of class `cls` by label text.
std::map<std::string, double> ticks(const std::string& svg, const std::string& cls, const char* coordinate) {
  std::map<std::string, double> out;
  const std::regex tag("<text class=\"" + cls + "\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"[^>]*>([^<]*)");
  for (auto t = std::sregex_iterator(svg.begin(), svg.end(), tag); t != std::sregex_iterator(); ++t)
    out[(*t)[3]] = std::stod((*t)[std::string(coordinate) == "x" ? 1 : 2]);
  return out;
}

// The character data of an XML text (tags removed, the five entities decoded).
std::string text_of(const std::string& xml) {
  std::string t = std::regex_replace(xml, std::regex("<[^>]*>"), " ");
  for (const auto& [entity, c] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}}) {
    for (std::size_t at = t.find(entity); at != std::string::npos; at = t.find(entity, at + 1))
      t.replace(at, entity.size(), c);
  }
  return t;
}

// Well-formedness without a parser: every tag closed in order, one root, attribute values quoted,
// no stray '&' or '<'. Returns "" or what is wrong.
std::string xml_problem(const std::string& xml) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t i = 0;
  while (i < xml.size()) {
    if (xml[i] == '&') {
      const std::size_t semi = xml.find(';', i);
      const std::string entity = semi == std::string::npos ? "" : xml.substr(i, semi - i + 1);
      if (!std::regex_match(entity, std::regex("&(lt|gt|amp|quot|apos|#[0-9]+);")))
        return "stray & at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (xml[i] == '>') return "stray > at " + std::to_string(i);
    if (xml[i] != '<') {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(xml[i]))) return "text outside the root";
      ++i;
      continue;
    }
    std::size_t end = i + 1;
    bool quoted = false;
    while (end < xml.size() && (quoted || xml[end] != '>')) {
      if (xml[end] == '"') quoted = !quoted;
      if (!quoted && xml[end] == '<') return "'<' inside a tag at " + std::to_string(end);
      ++end;
    }
    if (end == xml.size()) return "unterminated tag";
    const std::string tag = xml.substr(i + 1, end - i - 1);
    const std::size_t from = tag[0] == '/' ? 1 : 0;
    const std::string name = tag.substr(from, tag.find_first_of(" \t\n/>", 1) - from);
    if (tag[0] == '/') {
      if (open.empty() || open.back() != name)
        return "</" + name + "> does not close <" + (open.empty() ? "" : open.back()) + ">";
      open.pop_back();
    } else if (tag.back() != '/') {
      if (open.empty()) ++roots;
      open.push_back(name);
    } else if (open.empty()) {
      ++roots;
    }
    i = end + 1;
  }
  if (!open.empty()) return "<" + open.back() + "> not closed";
  return roots == 1 ? "" : std::to_string(roots) + " root elements";
}

// xmllint's verdict when it is on the machine (true otherwise).
bool xmllint_accepts(const std::string& xml) {
  if (std::system("command -v xmllint >/dev/null 2>&1") != 0) return true;
  const std::filesystem::path file =
      std::filesystem::path(::testing::TempDir()) / ("talus-chart-" + std::to_string(::getpid()) + ".svg");
  std::ofstream(file) << xml;
  const bool ok = std::system(("xmllint --noout '" + file.string() + "'").c_str()) == 0;
  std::filesystem::remove(file);
  return ok;
}

void expect_well_formed(const std::string& svg) {
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_TRUE(xmllint_accepts(svg));
  EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("viewBox=\""), std::string::npos);
}

bool has_non_finite(const std::string& s) {
  return std::regex_search(s, std::regex("\\b(nan|inf|infinity)\\b", std::regex::icase));
}

// Splits a CSV line, honouring quoted fields.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) rows.push_back(csv_fields(line));
  return rows;
}

}  // namespace

TEST(StudyChart, NamesAreTheComparedMetricsAndTheCostFields) {
  std::vector<std::string> metrics = common::compared_metrics();
  metrics.push_back("energy_drift");
  EXPECT_EQ(api::chart_metrics(), metrics);
  for (const char* c : {"wall", "core_seconds", "particle_steps"})
    EXPECT_NE(std::find(api::chart_costs().begin(), api::chart_costs().end(), c), api::chart_costs().end()) << c;
  EXPECT_THROW(api::study_chart(report(), "no_such_metric", "wall"), std::invalid_argument);
  EXPECT_THROW(api::study_chart(report(), "max_f_boul", "runs"), std::invalid_argument);
}

TEST(StudyChart, PlotsExactlyTheDoneVariantsWithTheMetricDefined) {
  const json chart = api::study_chart(report(), "max_f_boul", "particle_steps");
  EXPECT_EQ(chart["study"], "hand-made");
  EXPECT_EQ(ids(chart["points"]), (std::vector<std::string>{"reference", "time_step_factor=0.2",
                                                            "time_step_factor=0.4", "domain=3", "domain=5"}));
  EXPECT_EQ(ids(chart["failed"]), std::vector<std::string>{"time_step_factor=1"});
  EXPECT_EQ(ids(chart["pending"]), std::vector<std::string>{"early_stop=true"});
  EXPECT_TRUE(chart["undefined"].empty());
  EXPECT_DOUBLE_EQ(point(chart, "time_step_factor=0.4")["x"].get<double>(), 200);
  EXPECT_DOUBLE_EQ(point(chart, "time_step_factor=0.4")["y"].get<double>(), 0.02);
  EXPECT_EQ(point(chart, "reference")["value_text"], "reference");
  EXPECT_EQ(point(chart, "domain=3")["value_text"], "3");

  // rebound_velocity is undefined for domain=3: listed apart with the report's reason.
  const json rv = api::study_chart(report(), "rebound_velocity", "particle_steps");
  EXPECT_EQ(ids(rv["points"]),
            (std::vector<std::string>{"reference", "time_step_factor=0.2", "time_step_factor=0.4", "domain=5"}));
  ASSERT_EQ(rv["undefined"].size(), 1u);
  EXPECT_EQ(rv["undefined"][0]["id"], "domain=3");
  EXPECT_EQ(rv["undefined"][0]["reason"], "no rebound in the reference");
  const std::string svg = api::study_chart_svg(rv);
  EXPECT_EQ(plotted(svg).size(), rv["points"].size());
  EXPECT_NE(text_of(svg).find("no rebound in the reference"), std::string::npos);
  EXPECT_NE(text_of(svg).find("early_stop=true"), std::string::npos);  // the pending one, listed
}

TEST(StudyChart, FrontIsRecomputedForTheChosenMetricAndCost) {
  // max_f_boul against particle_steps, by increasing cost: c (100, 0.3), b (200, 0.02), d (300,
  // 0.05: b is cheaper and better), a (500, 0.01), reference (1000, 0).
  const json mfb = api::study_chart(report(), "max_f_boul", "particle_steps");
  EXPECT_EQ(ids(mfb["front"]),
            (std::vector<std::string>{"domain=3", "time_step_factor=0.4", "time_step_factor=0.2", "reference"}));
  // rebound_velocity: b (200, 0.01), d (300, 0.005), a (500, 0.04: d is cheaper and better),
  // reference (1000, 0); c undefined.
  const json rv = api::study_chart(report(), "rebound_velocity", "particle_steps");
  const std::vector<std::string> rv_front = {"time_step_factor=0.4", "domain=5", "reference"};
  EXPECT_EQ(ids(rv["front"]), rv_front);
  EXPECT_NE(ids(rv["front"]), ids(report()["pareto"]["front"]));
  for (const json& p : rv["points"]) {
    const bool on = std::find(rv_front.begin(), rv_front.end(), p["id"]) != rv_front.end();
    EXPECT_EQ(p["pareto"], on) << p["id"];
  }
  // max_f_boul against wall: a (1, 0.01) beats c (2), d (3) and b (5); then the reference (10, 0).
  const json wall = api::study_chart(report(), "max_f_boul", "wall");
  EXPECT_EQ(ids(wall["front"]), (std::vector<std::string>{"time_step_factor=0.2", "reference"}));
  EXPECT_EQ(point(wall, "domain=3")["pareto"], false);  // on the report's front, not on this one

  // The SVG draws the front through its points and flags them.
  const std::string svg = api::study_chart_svg(rv);
  EXPECT_NE(svg.find("class=\"front\""), std::string::npos);
  const auto cs = plotted(svg);
  for (const std::string& id : rv_front) EXPECT_TRUE(has_class(circle_of(cs, id), "pareto")) << id;
  EXPECT_FALSE(has_class(circle_of(cs, "time_step_factor=0.2"), "pareto"));
}

TEST(StudyChart, ExactPointsSitAtAFloorOneDecadeBelowTheSmallestError) {
  const json chart = api::study_chart(report(), "max_f_boul", "particle_steps");
  EXPECT_DOUBLE_EQ(chart["floor"].get<double>(), 0.01 / 10);  // smallest positive: tsf=0.2, 0.01
  const json& ref = point(chart, "reference");
  EXPECT_EQ(ref["at_floor"], true);
  EXPECT_DOUBLE_EQ(ref["y"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(ref["y_plot"].get<double>(), 0.001);
  EXPECT_EQ(point(chart, "time_step_factor=0.2")["at_floor"], false);

  // On the page: the reference lies one decade's height below tsf=0.2 (at 0.01), on the line
  // labelled "0 (exact)".
  const std::string svg = api::study_chart_svg(chart);
  const auto cs = plotted(svg);
  EXPECT_TRUE(has_class(circle_of(cs, "reference"), "floor"));
  const auto y = ticks(svg, "ytick", "y");
  ASSERT_TRUE(y.count("0.01") && y.count("0.1"));
  const double decade = y.at("0.01") - y.at("0.1");
  EXPECT_GT(decade, 10);
  const double ref_y = std::stod(circle_of(cs, "reference").at("cy"));
  EXPECT_NEAR(ref_y - std::stod(circle_of(cs, "time_step_factor=0.2").at("cy")), decade, 0.15);
  const auto floor_label = ticks(svg, "ytick floor", "y");
  ASSERT_EQ(floor_label.count("0 (exact)"), 1u);
  EXPECT_NEAR(floor_label.at("0 (exact)") - 4, ref_y, 0.15);

  // No positive error at all: the floor is 1e-6.
  json all_exact = report();
  for (json& v : all_exact["variants"])
    if (v["errors"].is_object()) v["errors"]["max_f_boul"]["mean"] = 0;
  const json zero = api::study_chart(all_exact, "max_f_boul", "particle_steps");
  EXPECT_DOUBLE_EQ(zero["floor"].get<double>(), 1e-6);
  for (const json& p : zero["points"]) EXPECT_EQ(p["at_floor"], true);
}

TEST(StudyChart, FailedVariantsAreListedInTheBandNotPlotted) {
  const json chart = api::study_chart(report(), "max_f_boul", "particle_steps");
  ASSERT_EQ(chart["failed"].size(), 1u);
  const json& f = chart["failed"][0];
  EXPECT_EQ(f["id"], "time_step_factor=1");
  EXPECT_EQ(f["axis"], "time_step_factor");
  EXPECT_EQ(f["value_text"], "1");
  EXPECT_EQ(f["code"], "unstable");
  EXPECT_EQ(f["message"], "unstable at t = 0.03 s: drift 5.1 %, above 5 %");
  const std::string svg = api::study_chart_svg(chart);
  for (const auto& c : circles(svg)) EXPECT_NE(c.count("data-id") ? c.at("data-id") : "", "time_step_factor=1");
  const std::string words = text_of(svg);
  EXPECT_NE(words.find("time_step_factor=1 (unstable)"), std::string::npos);
  EXPECT_NE(svg.find("class=\"failed"), std::string::npos);
  // The message as a tooltip.
  EXPECT_TRUE(std::regex_search(svg, std::regex("<title>[^<]*drift 5.1 %, above 5 %</title>")));
}

TEST(StudyChart, StabilityBoundaryIsMarkedAndSaid) {
  const json chart = api::study_chart(report(), "max_f_boul", "particle_steps");
  EXPECT_EQ(point(chart, "time_step_factor=0.4")["boundary"], "largest_passing");
  EXPECT_EQ(point(chart, "domain=5")["boundary"], "largest_passing");
  EXPECT_TRUE(point(chart, "time_step_factor=0.2")["boundary"].is_null());
  EXPECT_TRUE(point(chart, "reference")["boundary"].is_null());
  EXPECT_EQ(chart["failed"][0]["boundary"], "smallest_failing");
  EXPECT_EQ(chart["boundaries"]["time_step_factor"]["text"], "largest passing 0.4, smallest failing 1");
  EXPECT_EQ(chart["boundaries"]["domain"]["text"], "largest passing 5, smallest failing none");

  const std::string svg = api::study_chart_svg(chart);
  const auto cs = plotted(svg);
  EXPECT_TRUE(has_class(circle_of(cs, "time_step_factor=0.4"), "boundary"));
  EXPECT_FALSE(has_class(circle_of(cs, "time_step_factor=0.2"), "boundary"));
  EXPECT_NE(svg.find("class=\"failed boundary\""), std::string::npos);
  const std::string words = text_of(svg);
  EXPECT_NE(words.find("largest passing 0.4, smallest failing 1"), std::string::npos);
  EXPECT_NE(words.find("largest passing 5, smallest failing none"), std::string::npos);
}

TEST(StudyChart, SvgIsWellFormedWithOneCirclePerPoint) {
  for (const char* metric : {"max_f_boul", "rebound_velocity", "energy_drift"}) {
    const json chart = api::study_chart(report(), metric, "particle_steps");
    const std::string svg = api::study_chart_svg(chart);
    expect_well_formed(svg);
    EXPECT_EQ(plotted(svg).size(), chart["points"].size()) << metric;
    for (const json& p : chart["points"]) EXPECT_NO_THROW(circle_of(plotted(svg), p["id"])) << p["id"];
    EXPECT_NE(text_of(svg).find("hand-made"), std::string::npos);
    EXPECT_NE(text_of(svg).find(chart["x_label"].get<std::string>()), std::string::npos);
  }
  // Text is escaped: a study name with markup stays text.
  json odd = report();
  odd["study"]["name"] = "a<b & \"c\"";
  const std::string svg = api::study_chart_svg(api::study_chart(odd, "max_f_boul", "wall"));
  expect_well_formed(svg);
  EXPECT_NE(text_of(svg).find("a<b & \"c\""), std::string::npos);
}

TEST(StudyChart, TenTimesTheCostIsOneDecadeToTheRight) {
  const json chart = api::study_chart(report(), "max_f_boul", "particle_steps");
  const std::string svg = api::study_chart_svg(chart);
  const auto x = ticks(svg, "xtick", "x");
  ASSERT_TRUE(x.count("100") && x.count("1000"));
  const double decade = x.at("1000") - x.at("100");
  EXPECT_GT(decade, 10);
  const auto cs = plotted(svg);
  // domain=3 costs 100 and the reference 1000.
  const double c = std::stod(circle_of(cs, "domain=3").at("cx")), ref = std::stod(circle_of(cs, "reference").at("cx"));
  EXPECT_NEAR(ref - c, decade, 0.15);
  EXPECT_NEAR(c, x.at("100"), 0.15);
  // And 0.1 on the y axis: domain=3's 0.3 lies log10(3) decades above 0.1.
  const auto y = ticks(svg, "ytick", "y");
  const double y_decade = y.at("0.01") - y.at("0.1");
  EXPECT_NEAR(y.at("0.1") - 4 - std::stod(circle_of(cs, "domain=3").at("cy")), std::log10(3.0) * y_decade, 0.15);
}

TEST(StudyChart, EnergyDriftUsesTheWorstLocation) {
  const json chart = api::study_chart(report(), "energy_drift", "particle_steps");
  EXPECT_EQ(chart["y_label"], "energy drift (worst location, fraction of the boulder's initial kinetic energy)");
  EXPECT_DOUBLE_EQ(point(chart, "reference")["y"].get<double>(), 0.002);
  EXPECT_DOUBLE_EQ(point(chart, "time_step_factor=0.2")["y"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(point(chart, "domain=3")["y"].get<double>(), 0.005);
  // domain=5 has no energy_drift: not plotted, said why.
  ASSERT_EQ(chart["undefined"].size(), 1u);
  EXPECT_EQ(chart["undefined"][0]["id"], "domain=5");
  EXPECT_FALSE(chart["undefined"][0]["reason"].get<std::string>().empty());
  // Worst drift against particle_steps: c (100, 0.005), b (200, 0.04), a (500, 0.02), reference
  // (1000, 0.002).
  EXPECT_EQ(ids(chart["front"]), (std::vector<std::string>{"domain=3", "reference"}));
  EXPECT_DOUBLE_EQ(chart["floor"].get<double>(), 0.002 / 10);
  for (const json& p : chart["points"]) EXPECT_EQ(p["at_floor"], false);
  EXPECT_NE(text_of(api::study_chart_svg(chart)).find("energy drift"), std::string::npos);
}

TEST(StudyChart, CsvHasOneRowPerVariant) {
  const json chart = api::study_chart(report(), "rebound_velocity", "particle_steps");
  const auto rows = csv_rows(api::study_chart_csv(chart));
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"id", "axis", "value", "status", "x", "y", "at_floor", "pareto",
                                               "boundary", "error_code", "error_message"}));
  std::map<std::string, std::vector<std::string>> by_id;
  std::vector<std::string> order;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size()) << i;
    by_id[rows[i][0]] = rows[i];
    order.push_back(rows[i][0]);
  }
  EXPECT_EQ(order, ids(report()["variants"]));  // the report's order
  EXPECT_EQ(by_id["reference"], (std::vector<std::string>{"reference", "reference", "reference", "done", "1000", "0",
                                                          "true", "true", "", "", ""}));
  EXPECT_EQ(by_id["time_step_factor=0.4"][5], "0.01");
  EXPECT_EQ(by_id["time_step_factor=0.4"][8], "largest_passing");
  const auto& failed = by_id["time_step_factor=1"];
  EXPECT_EQ(failed[3], "failed");
  EXPECT_EQ(failed[8], "smallest_failing");
  EXPECT_EQ(failed[9], "unstable");
  EXPECT_EQ(failed[10], "unstable at t = 0.03 s: drift 5.1 %, above 5 %");
  EXPECT_EQ(by_id["domain=3"][5], "");  // undefined: no y, the reason instead
  EXPECT_EQ(by_id["domain=3"][10], "no rebound in the reference");
  EXPECT_EQ(by_id["early_stop=true"][3], "pending");
}

TEST(StudyChart, DegenerateInputsGiveNoNonFiniteText) {
  auto variant = [](const std::string& id, double cost, double error) {
    return json{{"id", id},
                {"axis", "time_step_factor"},
                {"value", cost},
                {"value_text", id},
                {"status", "done"},
                {"failure", nullptr},
                {"cost", {{"particle_steps", cost}, {"wall", cost}}},
                {"errors", {{"max_f_boul", {{"mean", error}, {"worst", error}, {"reason", nullptr}}}}}};
  };
  const json failed = {{"id", "f"},         {"axis", "time_step_factor"}, {"value", 1},    {"value_text", "1"},
                       {"status", "failed"}, {"errors", nullptr},         {"cost", {{"particle_steps", 0}}},
                       {"failure", {{"code", "unstable"}, {"message", "boom"}}}};
  const std::map<std::string, json> cases = {
      {"nothing", json::object()},
      {"no variants", {{"study", {{"name", "empty"}}}, {"variants", json::array()}, {"boundaries", json::object()}}},
      {"one point", {{"variants", {variant("a", 1000, 0.1)}}}},
      {"all at floor", {{"variants", {variant("a", 1000, 0), variant("b", 100, 0)}}}},
      {"identical x", {{"variants", {variant("a", 500, 0.1), variant("b", 500, 0.01), variant("c", 500, 0)}}}},
      {"identical points", {{"variants", {variant("a", 500, 0.1), variant("b", 500, 0.1)}}}},
      {"only failed", {{"variants", {failed}}, {"boundaries", {{"time_step_factor", {{"largest_passing", nullptr},
                                                                                      {"smallest_failing", 1},
                                                                                      {"monotonic", true}}}}}}},
      {"huge range", {{"variants", {variant("a", 1e-3, 1e-12), variant("b", 1e12, 3e2)}}}},
      {"zero cost", {{"variants", {variant("a", 0, 0.1), variant("b", 10, 0.2)}}}},
  };
  for (const auto& [name, r] : cases) {
    for (const char* metric : {"max_f_boul", "energy_drift"}) {
      SCOPED_TRACE(name + " / " + metric);
      const json chart = api::study_chart(r, metric, "particle_steps");
      const std::string svg = api::study_chart_svg(chart), csv = api::study_chart_csv(chart);
      EXPECT_FALSE(has_non_finite(chart.dump()));
      EXPECT_FALSE(has_non_finite(svg));
      EXPECT_FALSE(has_non_finite(csv));
      expect_well_formed(svg);
      EXPECT_EQ(plotted(svg).size(), chart["points"].size());
      EXPECT_TRUE(chart["floor"].is_number());
    }
  }
  // A cost of 0 has no place on a log axis: said, not plotted.
  const json zero = api::study_chart(cases.at("zero cost"), "max_f_boul", "particle_steps");
  EXPECT_EQ(ids(zero["points"]), std::vector<std::string>{"b"});
  EXPECT_EQ(ids(zero["undefined"]), std::vector<std::string>{"a"});
  // Identical points are all on the front (pareto.h keeps ties).
  EXPECT_EQ(ids(api::study_chart(cases.at("identical points"), "max_f_boul", "wall")["front"]),
            (std::vector<std::string>{"a", "b"}));
}
