// Campaign specs: the schema's defaults, validation (every violation with its JSON pointer),
// normalization and expansion into cases, locations and engine scenes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "calibration.h"
#include "campaign.h"
#include "common/hash.h"
#include "common/scene_rules.h"
#include "common/schemas.h"

using nlohmann::json;
using namespace talus::orch;
using talus::common::campaign_schema;
using talus::common::with_defaults;
namespace fs = std::filesystem;

namespace {

json tiny() {
  return json::parse(R"({
    "name": "tiny", "dimension": 2,
    "medium": {"length": 4},
    "grid": {"boulder_radius_rm": [1, 2], "thickness_rm": [8, 10]},
    "locations": {"area": 1.0, "per_side": 4},
    "run": {"duration": 0.1}
  })");
}

std::set<std::string> pointers(const std::vector<Violation>& v) {
  std::set<std::string> s;
  for (const auto& x : v) s.insert(x.pointer);
  return s;
}

std::string text(const std::vector<Violation>& v) { return talus::common::violations_text(v); }

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

}  // namespace

TEST(CampaignSchema, EveryPropertyHasADescriptionAndOptionalOnesADefault) {
  const json& schema = campaign_schema().document();
  std::function<void(const json&, const std::string&, bool)> walk = [&](const json& s, const std::string& at,
                                                                          bool required) {
    EXPECT_TRUE(s.contains("description")) << at;
    // fidelity.auto is filled in with its fields' defaults only when fidelity.mode is auto;
    // analysis.cases omitted means every case, which no list can say; locations.mean_tolerance
    // omitted means the verdict alone stops an adaptive case, which no tolerance can say (and a
    // default would change every campaign's content hash).
    if (!required && at != "" && at != "/fidelity/auto" && at != "/analysis/cases" &&
        at != "/locations/mean_tolerance") {
      EXPECT_TRUE(s.contains("default")) << at << " has no default";
    }
    if (!s.contains("properties")) return;
    std::set<std::string> req;
    if (s.contains("required"))
      for (const json& r : s["required"]) req.insert(r);
    for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it)
      walk(it.value(), at + "/" + it.key(), req.count(it.key()) > 0 || at == "/grid");
  };
  walk(schema, "", true);
}

TEST(CampaignSchema, DefaultsAgreeWithTheSceneSchema) {
  // A campaign's defaults must be the engine's: the same fields of scene.schema.json.
  const json& c = campaign_schema().document()["properties"];
  const json& s = talus::common::scene_schema().document()["properties"];
  int compared = 0;
  for (const char* group : {"medium", "contact", "boulder", "run", "criteria", "fidelity"})
    for (auto it = c[group]["properties"].begin(); it != c[group]["properties"].end(); ++it) {
      if (!s[group]["properties"].contains(it.key())) continue;
      const json& sd = s[group]["properties"][it.key()];
      if (!sd.contains("default")) continue;
      EXPECT_EQ(it.value()["default"], sd["default"]) << group << "/" << it.key();
      ++compared;
    }
  EXPECT_EQ(c["dimension"]["default"], s["dimension"]["default"]);
  EXPECT_GE(compared, 15);
  // Every field a campaign passes on to its scenes exists there (p_cri and the fidelity's mode
  // and pilot are the campaign's own).
  const std::set<std::string> own = {"criteria/p_cri", "fidelity/mode", "fidelity/auto"};
  for (const char* group : {"medium", "contact", "boulder", "run", "criteria", "fidelity"})
    for (auto it = c[group]["properties"].begin(); it != c[group]["properties"].end(); ++it)
      if (!own.count(std::string(group) + "/" + it.key())) {
        EXPECT_TRUE(s[group]["properties"].contains(it.key())) << group << "/" << it.key() << " is not a scene field";
      }
}

TEST(CampaignSpec, MinimalSpecIsNormalizedWithEveryDefault) {
  const json spec = {{"grid", {{"boulder_radius_rm", {2}}, {"thickness_rm", {10}}}}};
  const Plan p = plan_campaign(spec, {});
  const json& n = p.normalized;
  EXPECT_EQ(n["dimension"], 3);
  EXPECT_EQ(n["medium"]["mean_radius"], 0.2);
  EXPECT_EQ(n["medium"]["length"], 20);
  EXPECT_EQ(n["locations"]["per_side"], 7);
  EXPECT_EQ(n["locations"]["area"], 2.0);
  EXPECT_EQ(n["criteria"]["p_cri"], 0.6);
  EXPECT_EQ(n["criteria"]["alpha_cri"], 0.2);
  EXPECT_EQ(n["criteria"]["window"], 0.05);
  EXPECT_EQ(n["run"]["duration"], 3.0);
  EXPECT_EQ(n["fidelity"]["domain"], "fixed");
  EXPECT_EQ(p.locations.size(), 49u);
  EXPECT_EQ(p.cases.size(), 1u);
  // Normalizing is idempotent and the hash follows the content.
  EXPECT_EQ(with_defaults(n, campaign_schema().document()), n);
  EXPECT_EQ(plan_campaign(n, {}).hash, p.hash);
  json other = spec;
  other["grid"]["thickness_rm"] = {12};
  EXPECT_NE(plan_campaign(other, {}).hash, p.hash);
}

TEST(CampaignSpec, ExamplesValidateAndExpand) {
  const fs::path dir = fs::path(TALUS_SOURCE_DIR) / "schemas" / "examples" / "campaigns";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    const json spec = read_json(e.path());
    if (talus::orch::is_calibration(spec)) {  // its own kind: its own checks and expansion
      const auto v = talus::orch::calibration_violations(spec, {});
      EXPECT_TRUE(v.empty()) << text(v);
      const Plan p = talus::orch::plan_calibration(spec, {});
      EXPECT_GT(p.jobs(), 0u);
      for (const CaseSpec& c : p.cases) {
        const auto sv = talus::common::scene_violations(job_scene(p, c, p.locations.front()));
        EXPECT_TRUE(sv.empty()) << text(sv);
      }
      ++n;
      continue;
    }
    const auto v = campaign_violations(spec, {});
    EXPECT_TRUE(v.empty()) << text(v);
    const Plan p = plan_campaign(spec, {});
    EXPECT_GT(p.jobs(), 0u);
    for (const CaseSpec& c : p.cases) {
      const auto sv = talus::common::scene_violations(job_scene(p, c, p.locations.front()));
      EXPECT_TRUE(sv.empty()) << text(sv);
    }
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(CampaignSpec, Expansion2D) {
  const Plan p = plan_campaign(tiny(), {});
  ASSERT_EQ(p.cases.size(), 4u);
  ASSERT_EQ(p.locations.size(), 4u);
  EXPECT_EQ(p.jobs(), 16u);
  // Cases: radius outer, thickness inner.
  EXPECT_EQ(p.cases[0].radius_rm, 1);
  EXPECT_EQ(p.cases[0].thickness_rm, 8);
  EXPECT_EQ(p.cases[1].radius_rm, 1);
  EXPECT_EQ(p.cases[1].thickness_rm, 10);
  EXPECT_EQ(p.cases[2].radius_rm, 2);
  EXPECT_EQ(p.cases[2].thickness_rm, 8);
  // Samples per thickness, shared by the radii.
  EXPECT_EQ(p.cases[0].sample, p.cases[2].sample);
  EXPECT_EQ(p.cases[1].sample, p.cases[3].sample);
  EXPECT_NE(p.cases[0].sample, p.cases[1].sample);
  // Locations: a points over a central segment of length `area` (edges included).
  EXPECT_DOUBLE_EQ(p.locations[0].x, 1.5);
  EXPECT_DOUBLE_EQ(p.locations[3].x, 2.5);
  EXPECT_NEAR(p.locations[1].x, 1.5 + 1.0 / 3, 1e-12);
  const json scene = job_scene(p, p.cases[3], p.locations[2]);
  EXPECT_EQ(scene["kind"], "impact");
  EXPECT_EQ(scene["dimension"], 2);
  EXPECT_EQ(scene["boulder"]["radius_rm"], 2);
  EXPECT_EQ(scene["medium"]["thickness_rm"], 10);
  EXPECT_DOUBLE_EQ(scene["boulder"]["x"].get<double>(), p.locations[2].x);
  EXPECT_FALSE(scene["boulder"].contains("y"));
  EXPECT_EQ(scene["criteria"]["window"], 0.05);
  EXPECT_FALSE(scene["criteria"].contains("p_cri"));  // not a scene field
  const auto v = talus::common::scene_violations(scene);
  EXPECT_TRUE(v.empty()) << text(v);
}

TEST(CampaignSpec, Expansion3D) {
  json spec = {{"dimension", 3},
               {"medium", {{"length", 6}, {"width", 8}}},
               {"grid", {{"boulder_radius_rm", {2}}, {"thickness_rm", {10}}}},
               {"locations", {{"area", 2.0}, {"per_side", 3}}}};
  const Plan p = plan_campaign(spec, {});
  ASSERT_EQ(p.locations.size(), 9u);
  std::set<std::pair<double, double>> xy;
  for (const auto& l : p.locations) xy.insert({l.x, l.y});
  EXPECT_EQ(xy.size(), 9u);
  EXPECT_DOUBLE_EQ(p.locations[0].x, 2);
  EXPECT_DOUBLE_EQ(p.locations[0].y, 3);
  EXPECT_DOUBLE_EQ(p.locations[4].x, 3);  // the centre
  EXPECT_DOUBLE_EQ(p.locations[4].y, 4);
  EXPECT_DOUBLE_EQ(p.locations[8].x, 4);
  EXPECT_DOUBLE_EQ(p.locations[8].y, 5);
  const json scene = job_scene(p, p.cases[0], p.locations[5]);
  EXPECT_DOUBLE_EQ(scene["boulder"]["y"].get<double>(), 4);
  // per_side 1: the centre alone.
  spec["locations"]["per_side"] = 1;
  const Plan one = plan_campaign(spec, {});
  ASSERT_EQ(one.locations.size(), 1u);
  EXPECT_DOUBLE_EQ(one.locations[0].x, 3);
  EXPECT_DOUBLE_EQ(one.locations[0].y, 4);
}

struct Bad {
  const char* what;
  std::function<void(json&)> edit;
  std::string pointer;     // expected among the violations
  std::string fragment;    // expected in that violation's message
};

TEST(CampaignSpec, ViolationsNameTheirPointer) {
  const std::vector<Bad> cases = {
      {"missing grid", [](json& s) { s.erase("grid"); }, "/grid", "required"},
      {"unknown top-level field", [](json& s) { s["colour"] = "red"; }, "/colour", "unknown property"},
      {"unknown nested field", [](json& s) { s["medium"]["height"] = 3; }, "/medium/height", "unknown property"},
      {"wrong type", [](json& s) { s["dimension"] = "2"; }, "/dimension", "must be"},
      {"dimension 4", [](json& s) { s["dimension"] = 4; }, "/dimension", "one of"},
      {"negative radius", [](json& s) { s["grid"]["boulder_radius_rm"] = {1, -2}; }, "/grid/boulder_radius_rm/1", "> 0"},
      {"empty grid", [](json& s) { s["grid"]["thickness_rm"] = json::array(); }, "/grid/thickness_rm", ""},
      {"duplicate grid values", [](json& s) { s["grid"]["thickness_rm"] = {8, 8}; }, "/grid/thickness_rm", ""},
      {"grid of strings", [](json& s) { s["grid"]["thickness_rm"] = {"8"}; }, "/grid/thickness_rm/0", "must be a number"},
      {"negative mean radius", [](json& s) { s["medium"]["mean_radius"] = -0.2; }, "/medium/mean_radius", "> 0"},
      {"p_cri above 1", [](json& s) { s["criteria"]["p_cri"] = 1.5; }, "/criteria/p_cri", "<= 1"},
      {"per_side 0", [](json& s) { s["locations"]["per_side"] = 0; }, "/locations/per_side", ">= 1"},
      {"per_side fractional", [](json& s) { s["locations"]["per_side"] = 2.5; }, "/locations/per_side", "integer"},
      {"too many jobs", [](json& s) { s["locations"]["per_side"] = 100; s["dimension"] = 3;
                                      s["grid"]["boulder_radius_rm"] = {1, 2, 3}; }, "/grid", "limit"},
      {"locations outside the box", [](json& s) { s["locations"]["area"] = 3.9; }, "/locations/area", "inside the box"},
      {"boulder larger than the box", [](json& s) { s["grid"]["boulder_radius_rm"] = {1, 20}; }, "/grid/boulder_radius_rm/1", "does not fit"},
      {"layer thinner than a grain", [](json& s) { s["grid"]["thickness_rm"] = {1, 10}; }, "/grid/thickness_rm/0", "grain diameter"},
      {"alpha_max below alpha_cri", [](json& s) { s["criteria"]["alpha_max"] = 0.1; }, "/criteria/alpha_max", "at least the scene's own alpha_cri 0.2"},
      {"series interval beyond the duration", [](json& s) { s["run"]["series_interval"] = 1.0; }, "/run/series_interval", "duration"},
      {"unknown domain", [](json& s) { s["fidelity"]["domain"] = "adaptive"; }, "/fidelity/domain", "one of"},
      {"unknown deposition method", [](json& s) { s["deposition"]["method"] = "pile"; }, "/deposition/method", "one of"},
      {"unknown deposition option", [](json& s) { s["deposition"]["speed"] = 1; }, "/deposition/speed", "unknown property"},
      {"deposition not an object", [](json& s) { s["deposition"] = "count"; }, "/deposition", "object"},
      {"coincident locations", [](json& s) { s["locations"]["area"] = 0; }, "/locations/area", "coincide"},
      {"mean tolerance without adaptive", [](json& s) { s["locations"]["mean_tolerance"] = 0.05; }, "/locations/mean_tolerance", "only with locations.adaptive true"},
      {"mean tolerance 0", [](json& s) { s["locations"]["adaptive"] = true; s["locations"]["mean_tolerance"] = 0; }, "/locations/mean_tolerance", "> 0"},
      {"not an object", [](json& s) { s = json::array({1, 2}); }, "", "object"},
      // The scene schema's physical ranges reach the campaign's fields.
      {"speed beyond the range", [](json& s) { s["boulder"]["speed"] = 1e308; }, "/boulder/speed", "<= 200"},
      {"rolling stiffness beyond the range", [](json& s) { s["contact"]["rolling_stiffness"] = 1.8e19; }, "/contact/rolling_stiffness", "<= 10"},
      {"modulus below the range", [](json& s) { s["contact"]["normal_modulus"] = 1e-320; }, "/contact/normal_modulus", ">= 100000"},
      {"series of too many rows", [](json& s) { s["run"]["duration"] = 10; s["run"]["series_interval"] = 1e-6; }, "/run/series_interval", "rows"},
      {"grid of 60 000 values", [](json& s) {
         json r = json::array();
         for (int i = 0; i < 60000; ++i) r.push_back(1 + i * 1e-4);
         s["grid"]["boulder_radius_rm"] = r;
       }, "/grid/boulder_radius_rm", "60000 items, more than the limit of 64"},
  };
  for (const Bad& b : cases) {
    json spec = tiny();
    b.edit(spec);
    const auto v = campaign_violations(spec, {1000});
    SCOPED_TRACE(b.what);
    ASSERT_FALSE(v.empty());
    bool found = false;
    for (const auto& x : v)
      if (x.pointer == b.pointer && x.message.find(b.fragment) != std::string::npos) found = true;
    EXPECT_TRUE(found) << "wanted " << b.pointer << " '" << b.fragment << "', got: " << text(v);
    EXPECT_THROW(plan_campaign(spec, {1000}), InvalidCampaign);
  }
}

TEST(CampaignSpec, EveryViolationIsListed) {
  json spec = tiny();
  spec["colour"] = 1;
  spec["shape"] = 2;
  spec["medium"]["mean_radius"] = -1;
  spec["criteria"]["alpha_cri"] = 3;
  spec["grid"]["boulder_radius_rm"] = {0};
  const auto p = pointers(campaign_violations(spec, {}));
  for (const char* want : {"/colour", "/shape", "/medium/mean_radius", "/criteria/alpha_cri", "/grid/boulder_radius_rm/0"})
    EXPECT_TRUE(p.count(want)) << want;
}

TEST(CampaignSpec, JobLimitIsConfigurable) {
  EXPECT_TRUE(campaign_violations(tiny(), {16}).empty());
  const auto v = campaign_violations(tiny(), {15});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].pointer, "/grid");
  EXPECT_NE(v[0].message.find("16 jobs"), std::string::npos) << v[0].message;
}

// The campaign's deposition options reach every scene, and the sample key follows them: two
// campaigns that differ only by the method never share a sample, and a campaign without options
// (or with the default ones) keeps the key it always had.
TEST(CampaignSpec, DepositionReachesTheScenesAndTheSampleKey) {
  const Plan plain = plan_campaign(tiny(), {});
  json count_spec = tiny(), cut_spec = tiny(), empty_spec = tiny();
  count_spec["deposition"] = {{"method", "count"}};
  cut_spec["deposition"] = {{"method", "cut"}};
  empty_spec["deposition"] = json::object();
  const Plan count = plan_campaign(count_spec, {}), cut = plan_campaign(cut_spec, {}),
             empty = plan_campaign(empty_spec, {});

  // Scenes: the options as given; none without them (the scenes are those of before).
  EXPECT_EQ(job_scene(count, count.cases[1], count.locations[0])["deposition"], json({{"method", "count"}}));
  EXPECT_FALSE(job_scene(plain, plain.cases[1], plain.locations[0]).contains("deposition"));
  EXPECT_TRUE(talus::common::scene_violations(job_scene(count, count.cases[1], count.locations[0])).empty());

  // Keys: today's formula without options (dimension, medium without its width in 2D, thickness).
  json medium = plain.normalized["medium"];
  medium.erase("width");
  const std::string today =
      "s" + talus::common::hash_text(json{{"dimension", 2}, {"medium", medium}, {"thickness_rm", 8.0}}.dump());
  EXPECT_EQ(plain.cases[0].sample, today);
  for (std::size_t i = 0; i < plain.cases.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(empty.cases[i].sample, plain.cases[i].sample);
    EXPECT_EQ(cut.cases[i].sample, plain.cases[i].sample);  // the default method is no option
    EXPECT_NE(count.cases[i].sample, cut.cases[i].sample);
  }
  EXPECT_EQ(count.cases[0].sample, count.cases[2].sample);  // still one sample per thickness
  EXPECT_NE(count.cases[0].sample, count.cases[1].sample);
  // The content hash of a spec without options is unchanged by the (empty) default.
  EXPECT_EQ(empty.hash, plain.hash);
  EXPECT_NE(count.hash, plain.hash);
}

// The campaign's analyses reach the scenes of the cases it names (every case without a list),
// as given; a named case the grid does not have is refused at its pointer; without analyses the
// scenes and the content hash are those of before.
TEST(CampaignSpec, AnalysesReachTheScenesOfTheirCases) {
  const Plan plain = plan_campaign(tiny(), {});
  json all_spec = tiny(), named_spec = tiny();
  all_spec["analysis"] = {{"energy_propagation", json::object()}};
  named_spec["analysis"] = {{"energy_propagation", {{"cone_half_angle_deg", 30}}},
                            {"cases", {{{"boulder_radius_rm", 2}, {"thickness_rm", 8}}}}};
  const Plan all = plan_campaign(all_spec, {}), named = plan_campaign(named_spec, {});
  for (const CaseSpec& c : all.cases)
    EXPECT_EQ(job_scene(all, c, all.locations[0])["analysis"], json({{"energy_propagation", json::object()}}));
  int analysed = 0;
  for (const CaseSpec& c : named.cases) {
    const json scene = job_scene(named, c, named.locations[1]);
    if (c.radius_rm == 2 && c.thickness_rm == 8) {
      ++analysed;
      EXPECT_EQ(scene["analysis"], json({{"energy_propagation", {{"cone_half_angle_deg", 30}}}}));
    } else {
      EXPECT_FALSE(scene.contains("analysis")) << c.index;
    }
  }
  EXPECT_EQ(analysed, 1);
  for (const CaseSpec& c : plain.cases) EXPECT_FALSE(job_scene(plain, c, plain.locations[0]).contains("analysis"));
  json empty_spec = tiny();
  empty_spec["analysis"] = json::object();
  EXPECT_EQ(plan_campaign(empty_spec, {}).hash, plain.hash);
  EXPECT_NE(all.hash, plain.hash);
  EXPECT_NE(named.hash, all.hash);

  json unknown = named_spec;
  unknown["analysis"]["cases"].push_back({{"boulder_radius_rm", 3}, {"thickness_rm", 8}});
  const auto v = campaign_violations(unknown, {});
  ASSERT_EQ(v.size(), 1u) << text(v);
  EXPECT_EQ(v[0].pointer, "/analysis/cases/1");
  EXPECT_EQ(v[0].message, "R_b/R_m = 3, H/R_m = 8 is not a case of the grid");
}
