// Aggregation from stored results: local / global bouncing for any criteria (MODEL.md 5.3), the
// diagram with its boundary, CSV and SVG renderings, per-case statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "aggregate.h"
#include "job_rows.h"
#include "common/metrics.h"
#include "csv.h"
#include "svg.h"

using nlohmann::json;
using namespace talus::orch;
using talus::common::is_metric;

namespace {

json metrics(double t_prime, std::vector<double> windows, double weight = 100, double fmax = 1e6) {
  return {{"t_prime", t_prime}, {"window_forces", windows}, {"weight", weight}, {"max_f_boul", fmax},
          {"impact_duration", -1.0}, {"rebound_velocity", 3.0}};
}

using talus::orch::test::job;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

// The local rule itself is tested once, in tests/common/test_bouncing.cpp.

TEST(Bouncing, DiagramVerdictsBoundaryAndIncompleteCases) {
  // Radii 1, 2 (outer) x thicknesses 10, 20, 30 (inner); 4 locations per case.
  std::vector<CaseSpec> cases;
  int k = 0;
  for (double rb : {1.0, 2.0})
    for (double h : {10.0, 20.0, 30.0}) cases.push_back({k++, rb, h, "s"});
  std::vector<JobRow> jobs;
  auto bounce = [](bool b) { return b ? metrics(0.01, {10}) : metrics(0.01, {90}); };
  // R_b = 1: bounces everywhere (boundary above).
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l < 4; ++l) jobs.push_back(job(c, l, JobState::done, bounce(true)));
  // R_b = 2: H = 10 bounces 3/4, H = 20 bounces 1/4, H = 30 only 2 done (0 bounce), 1 queued, 1 failed.
  for (int l = 0; l < 4; ++l) jobs.push_back(job(3, l, JobState::done, bounce(l < 3)));
  for (int l = 0; l < 4; ++l) jobs.push_back(job(4, l, JobState::done, bounce(l < 1)));
  jobs.push_back(job(5, 0, JobState::done, bounce(false)));
  jobs.push_back(job(5, 1, JobState::done, bounce(false)));
  jobs.push_back(job(5, 2, JobState::queued));
  jobs.push_back(job(5, 3, JobState::failed));

  const Diagram d = diagram(cases, 4, jobs, {0.2, 0.6});
  ASSERT_EQ(d.cases.size(), 6u);
  EXPECT_EQ(d.radii, (std::vector<double>{1, 2}));
  EXPECT_EQ(d.thicknesses, (std::vector<double>{10, 20, 30}));
  EXPECT_TRUE(*d.cases[0].bounce);
  EXPECT_DOUBLE_EQ(d.cases[3].fraction, 0.75);
  EXPECT_TRUE(*d.cases[3].bounce);
  EXPECT_FALSE(*d.cases[4].bounce);
  EXPECT_EQ(d.cases[5].counts.done, 2);
  EXPECT_EQ(d.cases[5].counts.failed, 1);
  EXPECT_EQ(d.cases[5].counts.queued, 1);
  EXPECT_FALSE(d.cases[5].complete);
  EXPECT_FALSE(*d.cases[5].bounce);
  EXPECT_TRUE(d.cases[5].decided);  // 0 of 3 with one pending cannot reach 0.6
  EXPECT_EQ(d.incomplete, std::vector<int>{5});
  ASSERT_EQ(d.boundary.size(), 2u);
  EXPECT_EQ(d.boundary[0].kind, "above");
  EXPECT_EQ(d.boundary[1].kind, "between");
  EXPECT_DOUBLE_EQ(*d.boundary[1].thickness_rm, 15);
  EXPECT_TRUE(d.boundary[1].monotonic);

  // Other criteria, same data, no rerun: p_cri 0.8 makes (2, 10) not bounce -> boundary below.
  const Diagram strict = diagram(cases, 4, jobs, {0.2, 0.8});
  EXPECT_FALSE(*strict.cases[3].bounce);
  EXPECT_EQ(strict.boundary[1].kind, "below");
  // alpha_cri 0.95 makes every location bounce.
  const Diagram loose = diagram(cases, 4, jobs, {0.95, 0.6});
  for (const auto& c : loose.cases) EXPECT_TRUE(*c.bounce);

  const json j = diagram_json(d);
  EXPECT_EQ(j["criteria"]["alpha_cri"], 0.2);
  EXPECT_EQ(j["cases"][3]["bounced"], 3);
  EXPECT_EQ(j["cases"][3]["n"], 4);
  EXPECT_EQ(j["cases"][3]["verdict"], "bounce");
  EXPECT_EQ(j["cases"][5]["pending"], 1);
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["incomplete_cases"], json({5}));
  EXPECT_EQ(j["boundary"][1]["thickness_rm"], 15);

  const std::string csv = talus::api::diagram_csv(d);
  EXPECT_EQ(count(csv, "\n"), 7u);
  EXPECT_NE(csv.find("3,2,10,4,4,3,0.75,bounce,true"), std::string::npos) << csv;

  const std::string svg = talus::api::diagram_svg(d, "c1", "a <b> & c");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("alpha_cri = 0.2"), std::string::npos);
  EXPECT_NE(svg.find("p_cri = 0.6"), std::string::npos);
  EXPECT_NE(svg.find("a &lt;b&gt; &amp; c"), std::string::npos);
  EXPECT_EQ(svg.find("a <b>"), std::string::npos);
  EXPECT_NE(svg.find("1 of 6 cases incomplete"), std::string::npos);
  EXPECT_NE(svg.find("R_b / R_m"), std::string::npos);
  EXPECT_NE(svg.find("H / R_m"), std::string::npos);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  // Marks: with 4 locations no verdict is significant (4 of 4 gives [0.281, 1] at 1 - 0.05/4),
  // so every case is hatched: 4 bounce circles (+1 legend), 2 no-bounce squares; the solid marks
  // are left to the legend.
  EXPECT_EQ(count(svg, "class=\"unsure\""), 6u);
  EXPECT_EQ(count(svg, "fill=\"url(#diagram-hatch-bounce)\""), 4u + 1u);
  EXPECT_EQ(count(svg, "fill=\"url(#diagram-hatch-no-bounce)\""), 2u);
  EXPECT_EQ(count(svg, "fill=\"#d7301f\"/>"), 1u);
  EXPECT_EQ(count(svg, "stroke=\"#2166ac\" stroke-width=\"2.5\"/>"), 1u);
  // Tags balance (a cheap well-formedness check).
  EXPECT_EQ(count(svg, "<g "), count(svg, "</g>"));
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
}

// How sure each verdict is (common/verdict_confidence.h), 7 locations a case (2D), p_cri 0.6:
// the exact level of 7 looks is 0.91808 (deploy/bench/adaptive_locations.py), and with r =
// (0.08192 / 2)^(1/7) = 0.634 the interval of 7 of 7 is [r, 1] (significant: all 7 establish a
// bounce, which Bonferroni's 1 - 0.05/7 could not, its r 0.447), of 0 of 7 [0, 1 - r = 0.366]
// (significant). 4 of 7 (0.571, just below p_cri) is not; a case with nothing done has no
// significance at all.
TEST(Confidence, SevenLocationsRuleABounceInOrOutOnlyWhenTheyAgree) {
  std::vector<CaseSpec> cases = {{0, 1, 10, "s"}, {1, 2, 10, "s"}, {2, 3, 10, "s"}, {3, 4, 10, "s"}};
  std::vector<JobRow> jobs;
  const int bounces[] = {7, 4, 0};
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l < 7; ++l)
      jobs.push_back(job(c, l, JobState::done, l < bounces[c] ? metrics(0.01, {10}) : metrics(0.01, {90})));
  for (int l = 0; l < 7; ++l) jobs.push_back(job(3, l, JobState::queued));
  const Diagram d = diagram(cases, 7, jobs, {0.2, 0.6});
  const double r = std::pow(0.08192 / 2, 1.0 / 7);
  EXPECT_TRUE(*d.cases[0].bounce);
  EXPECT_EQ(d.cases[0].confidence.significant, true);
  EXPECT_FALSE(*d.cases[1].bounce);
  EXPECT_EQ(d.cases[1].confidence.significant, false);
  EXPECT_FALSE(*d.cases[2].bounce);
  EXPECT_EQ(d.cases[2].confidence.significant, true);
  EXPECT_FALSE(d.cases[3].confidence.significant.has_value());

  const json j = diagram_json(d);
  const json& all = j["cases"][0]["confidence"];
  EXPECT_EQ(all["level"], 0.95);
  EXPECT_EQ(all["looks"], 7);
  EXPECT_NEAR(all["look_level"].get<double>(), 0.91808, 2e-9);
  EXPECT_NEAR(all["low"].get<double>(), r, 1e-8);
  EXPECT_EQ(all["high"], 1.0);
  EXPECT_EQ(all["significant"], true);
  EXPECT_NEAR(j["cases"][2]["confidence"]["high"].get<double>(), 1 - r, 1e-8);
  EXPECT_EQ(j["cases"][2]["confidence"]["significant"], true);
  EXPECT_TRUE(j["cases"][3]["confidence"]["significant"].is_null());
  EXPECT_EQ(case_json(d.cases[2])["confidence"], j["cases"][2]["confidence"]);  // the cases view alike

  const std::string csv = talus::api::diagram_csv(d);
  EXPECT_NE(csv.find("\n0,1,10,7,7,7,1,bounce,true,true,0.95,7,0.918080001,0.6335278424,1,true,0,0,"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",no_bounce,true,true,0.95,7,0.918080001,0,0.3664721576,true,0,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",false,false,0.95,7,0.918080001,0,1,,0,7,"), std::string::npos) << csv;

  // The SVG hatches case 1 with a "?", draws cases 0 and 2 plain (bounce, no bounce), says why.
  const std::string svg = talus::api::diagram_svg(d, "c1", "confidence");
  EXPECT_EQ(count(svg, "class=\"unsure\""), 1u);
  EXPECT_EQ(count(svg, "class=\"legend-unsure\""), 1u);
  EXPECT_EQ(count(svg, "stroke=\"#2166ac\" stroke-width=\"2.5\"/>"), 1u + 1u);
  EXPECT_NE(svg.find("the 95 % interval of the bounce fraction [0.634, 1] (each of 7 looks at 91.81 %): "
                     "significant against p_cri = 0.6"),
            std::string::npos)
      << svg;
  EXPECT_NE(svg.find("[0, 0.366] (each of 7 looks at 91.81 %): significant"), std::string::npos);
  EXPECT_NE(svg.find(">not significant</text>"), std::string::npos);
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));

  // 49 locations (3D), all bouncing: [((1 - 0.9754108928) / 2)^(1/49) = 0.914, 1] clears 0.6, a
  // plain circle.
  std::vector<JobRow> many;
  for (int l = 0; l < 49; ++l) many.push_back(job(0, l, JobState::done, metrics(0.01, {10})));
  const Diagram big = diagram({cases[0]}, 49, many, {0.2, 0.6});
  EXPECT_EQ(big.cases[0].confidence.significant, true);
  EXPECT_NEAR(big.cases[0].confidence.interval.low, std::pow((1 - 0.9754108928) / 2, 1.0 / 49), 1e-8);
  const std::string solid = talus::api::diagram_svg(big, "c2", "49");
  EXPECT_EQ(count(solid, "class=\"unsure\""), 0u);
  EXPECT_EQ(count(solid, "fill=\"#d7301f\"/>"), 1u + 1u);
}

TEST(Csv, TableFollowsTheNumbersConvention) {
  // Objects by column name (missing fields empty), arrays by position; integers as they are,
  // other numbers with 10 significant digits, non-finite and null empty, text quoted when it
  // holds a comma, quote or line break.
  const json rows = {{{"a", 3}, {"b", 0.1 + 0.2}, {"c", nullptr}, {"d", "x,\"y\""}},
                     {{"a", -7}, {"b", std::nan("")}, {"d", "plain"}},
                     json::array({1e21, true, "two\nlines"})};
  EXPECT_EQ(talus::api::csv_table({"a", "b", "c", "d"}, rows),
            "a,b,c,d\n"
            "3,0.3,,\"x,\"\"y\"\"\"\n"
            "-7,,,plain\n"
            "1e+21,true,\"two\nlines\",\n");
}

TEST(Bouncing, NonMonotonicColumnIsFlagged) {
  std::vector<CaseSpec> cases = {{0, 1, 10, "s"}, {1, 1, 20, "s"}, {2, 1, 30, "s"}};
  std::vector<JobRow> jobs = {job(0, 0, JobState::done, metrics(0.01, {0})),
                              job(1, 0, JobState::done, metrics(0.01, {99})),
                              job(2, 0, JobState::done, metrics(0.01, {0}))};
  const Diagram d = diagram(cases, 1, jobs, {0.2, 0.6});
  EXPECT_EQ(d.boundary[0].kind, "between");
  EXPECT_DOUBLE_EQ(*d.boundary[0].thickness_rm, 15);
  EXPECT_FALSE(d.boundary[0].monotonic);
  const Diagram none = diagram(cases, 1, {}, {0.2, 0.6});
  EXPECT_EQ(none.boundary[0].kind, "unknown");
  EXPECT_FALSE(none.cases[0].bounce);
  EXPECT_EQ(none.incomplete.size(), 3u);
}

TEST(CaseStats, ValuesSkipUndefinedAndUnfinished) {
  std::vector<JobRow> jobs = {job(0, 0, JobState::done, metrics(0.01, {0}, 100, 1.0)),
                              job(0, 1, JobState::done, metrics(0.01, {0}, 100, 3.0)),
                              job(0, 2, JobState::failed), job(1, 0, JobState::done, metrics(0.01, {0}, 100, 7.0))};
  EXPECT_EQ(case_values(jobs, 0, "max_f_boul"), (std::vector<double>{1.0, 3.0}));
  EXPECT_TRUE(case_values(jobs, 0, "impact_duration").empty());  // -1: undefined
  const Summary s = case_summary(jobs, 0, "max_f_boul");
  EXPECT_EQ(s.n, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(2.0));
  EXPECT_TRUE(is_metric("rebound_velocity"));
  EXPECT_FALSE(is_metric("window_forces"));
  EXPECT_FALSE(is_metric("drop table"));

  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {2, 3, 4, 5, 6, 7};
  const json j = stats_json(a, &b, 0.95);
  EXPECT_EQ(j["n"], 5);
  EXPECT_DOUBLE_EQ(j["mean"].get<double>(), 3.0);
  EXPECT_TRUE(j["shapiro_wilk"]["w"].is_number());
  EXPECT_EQ(j["difference"]["dof"], 4.0);
  EXPECT_DOUBLE_EQ(j["difference"]["difference"].get<double>(), -1.5);
  EXPECT_EQ(j["difference"]["zero_inside"], true);
  const std::vector<double> two = {1, 2};
  const json k = stats_json(two, nullptr, 0.95);
  EXPECT_TRUE(k["shapiro_wilk"]["w"].is_null());
  EXPECT_NE(k["shapiro_wilk"]["note"].get<std::string>().find("at least 3"), std::string::npos);
}

// Validity limits on the diagram: a case whose runs broke them is counted by reason and marked.
// Hand-made results, 3 locations per case, 3 cases: case 0 clean; case 1 one job failed
// outside_validity (overlap), one done with the lateral_walls flag, one clean; case 2 one job
// stored before the validity field with lateral_ok false, and an unstable failure (not a
// validity limit).
TEST(Validity, DiagramCountsMarksAndColumns) {
  std::vector<CaseSpec> cases = {{0, 1, 10, "s"}, {1, 2, 10, "s"}, {2, 3, 10, "s"}};
  const json clean = [] {
    json m = metrics(0.01, {10});
    m["validity"] = {{"ok", true}, {"flags", json::array()}};
    return m;
  }();
  json flagged = metrics(0.01, {90});
  flagged["validity"] = {{"ok", false},
                         {"flags", {{{"name", "lateral_walls"}, {"reason", "(L / H) t_a = 0.01 s <= T_imp = 0.02 s"}}}}};
  json legacy = metrics(0.01, {90});
  legacy["lateral_ok"] = false;
  JobRow overlap = job(1, 0, JobState::failed);
  overlap.error_code = "outside_validity";
  overlap.error_message = "outside validity (overlap): at t = 0.02 s (step 9, dt = 0.002 s) an overlap reached 1.2 of "
                          "the smaller radius, 20 % beyond the limit 1, ...";
  JobRow unstable = job(2, 1, JobState::failed);
  unstable.error_code = "unstable";
  unstable.error_message = "unstable at t = 0.1 s: energy balance drift 9 % ...";
  const std::vector<JobRow> jobs = {job(0, 0, JobState::done, clean), job(0, 1, JobState::done, clean),
                                    job(0, 2, JobState::done, clean), overlap,
                                    job(1, 1, JobState::done, flagged), job(1, 2, JobState::done, clean),
                                    job(2, 0, JobState::done, legacy), unstable,
                                    job(2, 2, JobState::done, clean)};
  const Diagram d = diagram(cases, 3, jobs, {0.2, 0.6});
  EXPECT_EQ(d.outside_validity, (std::vector<int>{1, 2}));
  const json j = diagram_json(d);
  EXPECT_EQ(j["outside_validity_cases"], json({1, 2}));
  EXPECT_EQ(j["cases"][0]["outside_validity"], json::parse(R"({"jobs": 0, "by_limit": {"overlap": 0, "lateral_walls": 0}})"));
  EXPECT_EQ(j["cases"][1]["outside_validity"], json::parse(R"({"jobs": 2, "by_limit": {"overlap": 1, "lateral_walls": 1}})"));
  EXPECT_EQ(j["cases"][2]["outside_validity"], json::parse(R"({"jobs": 1, "by_limit": {"overlap": 0, "lateral_walls": 1}})"));
  // The overlap failure is left out of N like any failure; the flagged job still counts.
  EXPECT_EQ(j["cases"][1]["n"], 2);
  EXPECT_EQ(j["cases"][1]["failed"], 1);

  const std::string csv = talus::api::diagram_csv(d);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "case,radius_rm,thickness_rm,locations,n,bounced,fraction,verdict,complete,decided,confidence_level,"
            "confidence_looks,confidence_look_level,confidence_low,confidence_high,significant,failed,pending,"
            "outside_validity,outside_validity_overlap,outside_validity_lateral_walls,alpha_cri,p_cri");
  // (the confidence values are checked by Confidence.SevenLocationsRuleABounceOutNeverIn)
  EXPECT_NE(csv.find("\n0,1,10,3,3,3,1,bounce,true,true,0.95,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",false,0,0,0,0,0,0.2,0.6\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,2,10,3,2,1,0.5,no_bounce,true,true,0.95,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",false,1,0,2,1,1,0.2,0.6\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n2,3,10,3,2,1,0.5,no_bounce,true,true,0.95,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",false,1,0,1,0,1,0.2,0.6\n"), std::string::npos) << csv;

  const std::string svg = talus::api::diagram_svg(d, "c1", "validity");
  // One marker per case outside validity, and one in the legend.
  EXPECT_EQ(count(svg, "class=\"outside-validity\""), 2u);
  EXPECT_EQ(count(svg, "class=\"legend-outside-validity\""), 1u);
  EXPECT_NE(svg.find(">outside validity</text>"), std::string::npos);
  EXPECT_NE(svg.find("2 of 3 jobs outside the model&#39;s validity (lateral_walls 1, overlap 1)"), std::string::npos)
      << svg;
  // Case 2 and a clean no-bounce case with the same verdict would otherwise look alike: its
  // group holds the marker, case 0's does not.
  const auto group = [&](int k) {
    const std::size_t a = svg.find("<title>case " + std::to_string(k) + ":");
    return svg.substr(a, svg.find("</g>", a) - a);
  };
  EXPECT_EQ(group(0).find("outside-validity"), std::string::npos);
  EXPECT_NE(group(2).find("outside-validity"), std::string::npos);
  EXPECT_EQ(count(svg, "<g "), count(svg, "</g>"));
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
}

TEST(Validity, BrokenLimitsOfOneJob) {
  JobRow queued = job(0, 0, JobState::queued);
  EXPECT_TRUE(broken_limits(queued).empty());
  JobRow odd = job(0, 0, JobState::failed);
  odd.error_code = "outside_validity";
  odd.error_message = "no limit named";  // the one limit that ends a run
  EXPECT_EQ(broken_limits(odd), std::vector<std::string>{"overlap"});
  json both = metrics(0.01, {1});
  both["lateral_ok"] = false;  // ignored: the validity field says it all
  both["validity"] = {{"ok", true}, {"flags", json::array()}};
  EXPECT_TRUE(broken_limits(job(0, 0, JobState::done, both)).empty());
}
