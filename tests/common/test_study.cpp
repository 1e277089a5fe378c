// Fidelity studies (common/study.h, study_errors.h, pareto.h, axis_boundary.h): expansion and
// deduplication counts, every violation by its pointer, errors and verdicts against hand-made
// results, the Pareto front of hand-made points, the stability boundary, the example studies.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/axis_boundary.h"
#include "common/pareto.h"
#include "common/study.h"
#include "common/schemas.h"
#include "common/study_errors.h"
#include "common/study_knobs.h"
#include "common/study_report.h"

using nlohmann::json;
using namespace talus::common;

namespace {

// A small 2D study: 3 locations on a 1 m segment, two axes.
json small_study() {
  return json::parse(R"({
    "base": { "dimension": 2, "medium": { "length": 4 }, "boulder_radius_rm": 2, "thickness_rm": 10,
              "locations": { "area": 1.0, "per_side": 3 }, "run": { "duration": 0.1, "series_interval": 0.001 },
              "criteria": { "window": 0.02 } },
    "axes": { "time_step_factor": [0.1, 0.2, 0.4], "early_stop": [false, true] }
  })");
}

std::set<std::string> pointers(const std::vector<Violation>& v) {
  std::set<std::string> s;
  for (const Violation& x : v) s.insert(x.pointer);
  return s;
}

std::size_t shared_with_reference(const StudyPlan& p) {
  std::size_t n = 0;
  for (const StudyVariant& v : p.variants) n += v.same_as_reference ? 1 : 0;
  return n;
}

}  // namespace

TEST(StudyPlan, OneAtATimeSharesTheReferenceValues) {
  const StudyPlan p = plan_study(small_study());
  ASSERT_EQ(p.variants.size(), 1u + 3 + 2);
  EXPECT_EQ(p.reference().settings, json::parse(R"({"time_step_factor": 0.1, "early_stop": false})"));
  // time_step_factor=0.1 and early_stop=false are the reference itself: 3 variants x 3 locations
  // of their own (0.2, 0.4, early_stop true) plus the reference's 3.
  EXPECT_EQ(p.runs.size(), 12u);
  EXPECT_EQ(p.scenes.size(), 12u);
  EXPECT_EQ(shared_with_reference(p), 2u);  // the reference's two copies
  EXPECT_EQ(p.variants[1].id, "time_step_factor=0.1");
  EXPECT_EQ(p.variants[1].scenes, p.reference().scenes);
  EXPECT_EQ(p.variants[1].pointer, "/axes/time_step_factor/0");
}

TEST(StudyPlan, GridIsTheFullFactorial) {
  json s = small_study();
  s["design"] = "grid";
  const StudyPlan p = plan_study(s);
  ASSERT_EQ(p.variants.size(), 1u + 3 * 2);
  EXPECT_EQ(p.runs.size(), 6u * 3);  // six combinations, one of them the reference's
  EXPECT_EQ(shared_with_reference(p), 1u);
  EXPECT_EQ(p.variants[1].id, "time_step_factor=0.1 early_stop=false");
  EXPECT_TRUE(p.variants[1].same_as_reference);
}

TEST(StudyPlan, LocationSubsetsReuseTheReferenceRuns) {
  json s = small_study();
  s["axes"] = json::parse(R"({"locations": [{"every": 2}, {"first": 2}]})");
  const StudyPlan p = plan_study(s);
  ASSERT_EQ(p.variants.size(), 3u);
  EXPECT_EQ(p.runs.size(), 3u);  // subsets of the reference's scenes: nothing new to run
  ASSERT_EQ(p.variants[1].locations.size(), 2u);
  EXPECT_EQ(p.variants[1].locations[1].index, 2);
  // Space-filling: the centre (index 1), then the farthest (0 and 2 tie: the lower index).
  ASSERT_EQ(p.variants[2].locations.size(), 2u);
  EXPECT_EQ(p.variants[2].locations[0].index, 0);
  EXPECT_EQ(p.variants[2].locations[1].index, 1);
}

TEST(StudyPlan, CoarseGrainingKeepsMetres) {
  json s = small_study();
  s["axes"] = json::parse(R"({"mean_radius": [0.1, 0.2]})");
  const StudyPlan p = plan_study(s);
  const json& fine = p.scenes.at(p.reference().scenes[0]);
  EXPECT_DOUBLE_EQ(fine["medium"]["mean_radius"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(fine["boulder"]["radius_rm"].get<double>(), 4);     // R_b = 0.4 m
  EXPECT_DOUBLE_EQ(fine["medium"]["thickness_rm"].get<double>(), 20);  // H = 2 m
  const json& base = p.scenes.at(p.variants[2].scenes[0]);
  EXPECT_DOUBLE_EQ(base["boulder"]["radius_rm"].get<double>(), 2);
}

TEST(StudyViolations, EachByItsPointer) {
  auto with_axes = [](const char* axes) {
    json s = small_study();
    s["axes"] = json::parse(axes);
    return pointers(study_violations(s));
  };
  EXPECT_TRUE(with_axes(R"({"bogus": [1]})").count("/axes/bogus"));                          // unknown knob
  EXPECT_TRUE(with_axes(R"({"time_step_factor": []})").count("/axes/time_step_factor"));      // empty axis
  EXPECT_TRUE(with_axes(R"({"time_step_factor": [0.1, -0.2]})").count("/axes/time_step_factor/1"));  // range
  EXPECT_TRUE(with_axes(R"({"time_step_factor": [0.1, 0]})").count("/axes/time_step_factor/1"));
  EXPECT_EQ(with_axes(R"({"time_step_factor": [0.1]})"), std::set<std::string>{"/axes/time_step_factor"});  // idle
  EXPECT_EQ(with_axes(R"({"rolling_resistance": [true]})"), std::set<std::string>{"/axes/rolling_resistance"});
  // The engine's scene checks, at the value that causes them.
  EXPECT_EQ(with_axes(R"({"series_interval": [0.001, 0.5]})"), std::set<std::string>{"/axes/series_interval/1"});
  EXPECT_TRUE(with_axes(R"({"domain": [4, 1.2]})").count("/axes/domain/1"));
  json s = small_study();
  s["max_variants"] = 5;  // 1 + 3 + 2 = 6 variants
  const auto v = study_violations(s);
  ASSERT_EQ(pointers(v), std::set<std::string>{"/axes"});
  EXPECT_NE(v[0].message.find("6 variants"), std::string::npos) << v[0].message;
  s = small_study();
  s["base"]["run"]["duration"] = 0.0005;  // shorter than the base's series interval
  EXPECT_TRUE(pointers(study_violations(s)).count("/base/run/series_interval"));
  s = small_study();
  s["base"]["locations"] = json::parse(R"({"points": [[0, 0], [0.5, 0], [0.5, 1]]})");  // same dx in 2D
  EXPECT_TRUE(pointers(study_violations(s)).count("/base/locations/points/2"));
  EXPECT_TRUE(study_violations(small_study()).empty());
}

namespace {

json metrics(double f, double v, double t_imp, double t_prime, double window_force) {
  return {{"max_f_boul", f},      {"t_max_f_boul", 0.01},   {"impact_duration", t_imp}, {"max_penetration", 0.5},
          {"final_penetration", 0.4}, {"rebound_velocity", v}, {"amplification", 2.0},     {"r_n", 0.0},
          {"r_v", 0.3},           {"r_e", 0.1},             {"t_prime", t_prime},       {"window_forces", {window_force}},
          {"weight", 1000.0}};
}

RunOutcome done(const json& m) {
  RunOutcome o;
  o.ok = true;
  o.metrics = m;
  o.run = {{"wall", 2.0}, {"cpu", 3.0}, {"steps", 100}, {"grains", 9}, {"simulated", 0.1}};
  return o;
}

const MetricError& error_of(const VariantComparison& c, const std::string& m) {
  for (const MetricError& e : c.errors)
    if (e.metric == m) return e;
  throw std::runtime_error("no " + m);
}

}  // namespace

TEST(StudyErrors, AgainstHandMadeResults) {
  json s = small_study();
  s["base"]["locations"]["per_side"] = 2;
  s["base"]["criteria"]["p_cri"] = 0.5;
  s["axes"] = json::parse(R"({"time_step_factor": [0.1, 0.2, 0.4]})");
  const StudyPlan p = plan_study(s);
  const StudyVariant &ref = p.reference(), &v = p.variants[2], &broken = p.variants[3];
  Outcomes o;
  // Reference: F 100 and 200, rebound 2 and 4, T_imp undefined at location 0; location 0 bounces
  // for alpha_cri >= 0.145 (F^ = 145 N, W = 1000 N), location 1 never (no t').
  o[ref.scenes[0]] = done(metrics(100, 2, -1, 0.05, 145));
  o[ref.scenes[1]] = done(metrics(200, 4, 0.04, -1, 0));
  // Variant: F 110 and 180, rebound 3 and 4; location 0 bounces from alpha_cri >= 0.045.
  o[v.scenes[0]] = done(metrics(110, 3, 0.05, 0.05, 45));
  o[v.scenes[1]] = done(metrics(180, 4, 0.05, -1, 0));
  o[broken.scenes[0]] = done(metrics(1, 1, 1, -1, 0));
  RunOutcome bad;
  bad.code = "unstable";
  bad.message = "overlap";
  o[broken.scenes[1]] = bad;

  const VariantComparison c = compare_variant(p, v, o);
  EXPECT_EQ(c.status, "done");
  const MetricError& f = error_of(c, "max_f_boul");
  EXPECT_NEAR(*f.mean, 0.1, 1e-12);                  // |110-100|/100 = |180-200|/200 = 0.1
  EXPECT_NEAR(*f.worst, 0.1, 1e-12);
  EXPECT_NEAR(*f.of_mean, 5.0 / 150, 1e-12);         // means 145 against 150
  const MetricError& r = error_of(c, "rebound_velocity");
  EXPECT_NEAR(*r.mean, 0.25, 1e-12);                 // 0.5 and 0
  EXPECT_NEAR(*r.worst, 0.5, 1e-12);
  EXPECT_NEAR(*r.of_mean, 0.5 / 3, 1e-12);           // 3.5 against 3
  const MetricError& t = error_of(c, "impact_duration");
  EXPECT_EQ(t.compared, 1);                          // location 0 undefined in the reference
  EXPECT_NEAR(*t.mean, 0.25, 1e-12);                 // |0.05-0.04|/0.04
  EXPECT_NE(t.reason.find("undefined in the reference"), std::string::npos);
  const MetricError& rn = error_of(c, "r_n");
  EXPECT_FALSE(rn.mean.has_value());
  EXPECT_NE(rn.reason.find("reference value 0"), std::string::npos);
  // Verdicts over alpha = 0, 0.01, ..., 0.2: location 0 differs for alpha 0.05 .. 0.14 (10 of 21),
  // location 1 never bounces on either side; at p_cri 0.5 the case verdict follows location 0.
  EXPECT_NEAR(*c.verdicts.local, 32.0 / 42, 1e-12);
  EXPECT_NEAR(*c.verdicts.cases, 11.0 / 21, 1e-12);
  EXPECT_EQ(c.verdicts.disagree.size(), 10u);
  EXPECT_TRUE(*c.verdicts.at_alpha_cri);             // at 0.2 both bounce
  EXPECT_EQ(alpha_grid(0.2).size(), 21u);
  EXPECT_EQ(alpha_grid(0.2).back(), 0.2);
  EXPECT_EQ(alpha_grid(0.0), std::vector<double>{0.0});
  // Up to a smaller alpha_max only: 0, 0.01, ..., 0.1; location 0 differs for 0.05 .. 0.1 (6 of
  // 11); at the study's alpha_cri 0.1 the variant's case bounces (1 of 2 >= 0.5), the reference's not.
  json s2 = s;
  s2["base"]["criteria"]["alpha_cri"] = 0.1;
  s2["base"]["criteria"]["alpha_max"] = 0.1;
  const StudyPlan p2 = plan_study(s2);
  Outcomes o2;
  for (std::size_t i = 0; i < 2; ++i) {
    o2[p2.reference().scenes[i]] = o[ref.scenes[i]];
    o2[p2.variants[2].scenes[i]] = o[v.scenes[i]];
  }
  const VariantComparison c2 = compare_variant(p2, p2.variants[2], o2);
  EXPECT_NEAR(*c2.verdicts.local, 16.0 / 22, 1e-12);
  EXPECT_NEAR(*c2.verdicts.cases, 5.0 / 11, 1e-12);
  EXPECT_EQ(c2.verdicts.disagree.size(), 6u);
  EXPECT_FALSE(*c2.verdicts.at_alpha_cri);
  // Cost: two runs of 100 steps x (9 + 1) bodies.
  EXPECT_DOUBLE_EQ(c.cost.particle_steps, 2000);
  EXPECT_DOUBLE_EQ(c.cost.core_seconds, 6);
  EXPECT_DOUBLE_EQ(c.cost.wall, 4);
  EXPECT_EQ(c.cost.runs, 2);

  const VariantComparison b = compare_variant(p, broken, o);
  EXPECT_EQ(b.status, "failed");
  EXPECT_EQ(b.code, "unstable");
  EXPECT_EQ(b.failed_location, 1);
  EXPECT_TRUE(b.errors.empty());

  const json report = study_report(p, o);
  EXPECT_EQ(report["boundaries"]["time_step_factor"]["largest_passing"], 0.2);
  EXPECT_EQ(report["boundaries"]["time_step_factor"]["smallest_failing"], 0.4);
  std::istringstream csv(study_csv(report));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 1 + 4);
}

TEST(Pareto, HandMadePoints) {
  const std::vector<TradeOff> points = {{1, 0.5}, {2, 0.3}, {3, 0.4}, {4, 0.1}, {2, 0.3}, {5, NAN}, {4, 0.2}, {6, 0.1}};
  EXPECT_EQ(pareto_front(points), (std::vector<std::size_t>{0, 1, 4, 3}));
  EXPECT_TRUE(pareto_front({}).empty());
}

TEST(AxisBoundary, LargestPassingSmallestFailing) {
  const AxisBoundary b = axis_boundary({{0.7, false}, {0.1, true}, {1.0, false}, {0.4, true}});
  EXPECT_EQ(b.largest_passing, 0.4);
  EXPECT_EQ(b.smallest_failing, 0.7);
  EXPECT_TRUE(b.monotonic);
  const AxisBoundary mixed = axis_boundary({{0.5, false}, {0.7, true}});
  EXPECT_FALSE(mixed.monotonic);
  const AxisBoundary none = axis_boundary({{0.5, true}});
  EXPECT_FALSE(none.smallest_failing.has_value());
}

TEST(StudyExamples, Validate) {
  const std::filesystem::path dir = std::filesystem::path(TALUS_SCHEMA_DIR) / "examples" / "studies";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(e.path());
    std::stringstream text;
    text << f.rdbuf();
    const auto v = study_violations(json::parse(text.str()));
    EXPECT_TRUE(v.empty()) << e.path() << ": " << violations_text(v);
    ++n;
  }
  EXPECT_GE(n, 2);
}

namespace {

json read_example(const std::string& name) {
  std::ifstream f(std::filesystem::path(TALUS_SCHEMA_DIR) / "examples" / "studies" / name);
  return json::parse(f);
}

}  // namespace

// The bundled preparation study: a grid over deposition_method x seed on the 2D diagram's bed.
// Neither knob is a fidelity: the reference is the first listed value of each (cut, seed 1),
// every combination is a variant of its own, and the knobs reach the scenes.
TEST(StudyPlan, PreparationGridOverMethodAndSeed) {
  const json spec = read_example("study-2d-preparation.json");
  EXPECT_TRUE(study_violations(spec).empty()) << violations_text(study_violations(spec));
  const StudyPlan p = plan_study(spec);
  ASSERT_EQ(p.variants.size(), 1u + 2 * 3);  // the reference and the six combinations
  EXPECT_EQ(p.reference().settings, json::parse(R"({"deposition_method": "cut", "seed": 1})"));
  EXPECT_EQ(p.runs.size(), 18u);  // 6 combinations x 3 locations, the reference's among them
  EXPECT_EQ(shared_with_reference(p), 1u);
  EXPECT_EQ(p.variants[1].id, "deposition_method=cut seed=1");
  EXPECT_TRUE(p.variants[1].same_as_reference);
  EXPECT_EQ(p.variants[6].id, "deposition_method=count seed=3");
  std::set<std::pair<std::string, long long>> seen;  // (method, seed) of the distinct scenes
  for (std::size_t k = 1; k < p.variants.size(); ++k) {
    const StudyVariant& v = p.variants[k];
    SCOPED_TRACE(v.id);
    ASSERT_EQ(v.scenes.size(), 3u);
    for (const std::string& h : v.scenes) {
      const json& scene = p.scenes.at(h);
      EXPECT_EQ(scene["deposition"]["method"], v.settings["deposition_method"]);
      EXPECT_EQ(scene["medium"]["seed"], v.settings["seed"]);
      EXPECT_EQ(scene["dimension"], 2);
      EXPECT_EQ(scene["medium"]["thickness_rm"], 20);
      EXPECT_EQ(scene["boulder"]["radius_rm"], 3);
      EXPECT_EQ(scene["fidelity"]["early_stop"], false);
      seen.insert({scene["deposition"]["method"].get<std::string>(), scene["medium"]["seed"].get<long long>()});
    }
  }
  EXPECT_EQ(seen.size(), 6u);
  // Seeds read as integers; a method has no place along an axis, a seed has one.
  EXPECT_EQ(knob_value_text("seed", json(9007199254740991ull)), "9007199254740991");
  EXPECT_FALSE(knob_number("deposition_method", json("count")).has_value());
  EXPECT_EQ(knob_number("seed", json(2)), 2.0);
  // The first listed is the reference, whatever the order.
  EXPECT_EQ(finest_value("deposition_method", json::parse(R"(["count", "cut"])"), 1.5), "count");
  EXPECT_EQ(finest_value("seed", json::parse("[7, 2, 3]"), 1.5), 7);
}

// base.deposition reaches every scene; the knob replaces its method and nothing else.
TEST(StudyPlan, BaseDepositionReachesTheScenes) {
  json s = small_study();
  s["base"]["deposition"] = {{"settle_ratio", 0.01}};
  s["axes"] = json::parse(R"({"deposition_method": ["count", "cut"]})");
  const StudyPlan p = plan_study(s);
  ASSERT_EQ(p.variants.size(), 3u);
  EXPECT_EQ(p.reference().settings["deposition_method"], "count");
  const json& ref = p.scenes.at(p.reference().scenes[0]);
  EXPECT_EQ(ref["deposition"], json({{"settle_ratio", 0.01}, {"method", "count"}}));
  EXPECT_EQ(p.scenes.at(p.variants[2].scenes[0])["deposition"]["method"], "cut");
  EXPECT_EQ(p.runs.size(), 6u);
  // Without options and knobs, the scenes carry no deposition (the scenes of before).
  const StudyPlan plain = plan_study(small_study());
  EXPECT_FALSE(plain.scenes.at(plain.runs[0]).contains("deposition"));
  // A bad option is the scene schema's, at the base's pointer.
  s["base"]["deposition"] = {{"settle_ratio", -1}};
  EXPECT_TRUE(pointers(study_violations(s)).count("/base/deposition/settle_ratio"));
}

// The idle-axis check holds for the preparation knobs: an axis of one value is the reference
// itself (it takes that value), two distinct values always give other scenes.
TEST(StudyViolations, IdlePreparationAxes) {
  auto with_axes = [](const char* axes) {
    json s = small_study();
    s["base"]["medium"]["seed"] = 4;
    s["axes"] = json::parse(axes);
    return pointers(study_violations(s));
  };
  EXPECT_EQ(with_axes(R"({"seed": [4]})"), std::set<std::string>{"/axes/seed"});
  EXPECT_EQ(with_axes(R"({"seed": [5]})"), std::set<std::string>{"/axes/seed"});
  EXPECT_EQ(with_axes(R"({"deposition_method": ["count"]})"), std::set<std::string>{"/axes/deposition_method"});
  EXPECT_EQ(with_axes(R"({"seed": [5], "time_step_factor": [0.1, 0.2]})"), std::set<std::string>{"/axes/seed"});
  EXPECT_TRUE(with_axes(R"({"seed": [4, 5]})").empty());
  EXPECT_TRUE(with_axes(R"({"deposition_method": ["cut", "count"]})").empty());
  // Values the schema refuses, by their pointer.
  EXPECT_TRUE(with_axes(R"({"seed": [1, -1]})").count("/axes/seed/1"));
  EXPECT_TRUE(with_axes(R"({"seed": [1.5]})").count("/axes/seed/0"));
  EXPECT_TRUE(with_axes(R"({"deposition_method": ["pile"]})").count("/axes/deposition_method/0"));
  EXPECT_TRUE(with_axes(R"({"seed": [1, 1]})").count("/axes/seed"));  // duplicates
}

// The knob's methods are the scene schema's (their one home is schemas/scene.schema.json).
TEST(StudySchema, DepositionMethodsAreTheScenes) {
  const json& knob = study_schema().document()["definitions"]["deposition_method"];
  const json& scene = scene_schema().document()["properties"]["deposition"]["properties"]["method"];
  EXPECT_EQ(knob["enum"], scene["enum"]);
  EXPECT_EQ(scene["enum"][0], scene["default"]);  // a `cut` knob value is the scenes' default
}
