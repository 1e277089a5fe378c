// The cost-error chart of a fidelity study (api/study_chart.h) over the hand-made report of
// study_chart_fixture.h: which variants are plotted, the Pareto front of the chosen metric and
// cost, the floor of exact points, the failed band, the stability boundary (each in the chart's
// data and as the SVG shows it), the energy drift and the CSV.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "common/study_errors.h"
#include "study_chart.h"
#include "study_chart_fixture.h"

using nlohmann::json;
using namespace talus;
using namespace talus::test;

namespace {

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
