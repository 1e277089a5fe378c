// The cost-error chart's SVG (api/study_chart.h) as a document: well-formed (by hand and by
// xmllint when present) with one circle per point and its text escaped, ten times the cost one
// decade to the right, and degenerate inputs drawn without a non-finite number in any rendering.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "study_chart.h"
#include "study_chart_fixture.h"

using nlohmann::json;
using namespace talus;
using namespace talus::test;

namespace {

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

}  // namespace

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
