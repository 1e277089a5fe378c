// Calibration campaigns (orchestrator/calibration.h, calibration_report.h, GET
// /v1/campaigns/{id}/calibration): bad specs refused at their pointers, the expansion into triaxial
// jobs, their price, and the report computed from hand-made stored results whose envelopes are
// known (circles of sigma_1 = N sigma_3, N = (1 + sin phi) / (1 - sin phi), through the origin).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "api_in_process.h"
#include "calibration.h"
#include "common/scene_rules.h"
#include "common/triaxial.h"
#include "cost_model.h"
#include "store.h"

using nlohmann::json;
using namespace talus;
using namespace talus::test;

namespace {

json calibration_spec() {
  return {{"kind", "calibration"},
          {"name", "ticino"},
          {"triaxial", {{"grains", 500}}},
          {"confining_pressures", {1e5, 2e5, 3e5}},
          {"target", {{"friction_deg", 30}}}};
}

// The pointers of the violations of a spec.
std::set<std::string> pointers(const json& spec) {
  std::set<std::string> out;
  for (const orch::Violation& v : orch::calibration_violations(spec, {})) out.insert(v.pointer);
  return out;
}

// sigma_1 of a cohesionless peak at phi [deg].
double peak_sigma_1(double sigma_3, double phi_deg) {
  const double s = std::sin(phi_deg * std::numbers::pi / 180);
  return sigma_3 * (1 + s) / (1 - s);
}

// The stored metrics of a triaxial test that peaked at (sigma_3, sigma_1), with these flags.
json triaxial_metrics(double sigma_3, double sigma_1, const json& flags = json::array()) {
  return {{"confining_pressure", sigma_3},
          {"grains", 500},
          {"porosity", 0.38},
          {"peak_q", sigma_1 - sigma_3},
          {"peak_axial_strain", 0.04},
          {"peak_sigma_1", sigma_1},
          {"peak_sigma_3", sigma_3},
          {"peak_friction_deg", std::asin((sigma_1 - sigma_3) / (sigma_1 + sigma_3)) * 180 / std::numbers::pi},
          {"dilatancy_deg", 8.0},
          {"young_modulus", 5e7},
          {"max_inertial_number", 2e-4},
          {"sigma3_max_deviation", 0.005},
          {"validity", {{"ok", flags.empty()}, {"flags", flags}}},
          {"undefined", json::object()}};
}

// Claims every queued job and completes it with metrics(job's scene) (null: fails it instead).
template <class Metrics>
void run_all(orch::Store& st, const Metrics& metrics) {
  while (auto cl = st.claim("w0", "", {}, orch::now_seconds())) {
    const json m = metrics(cl->scene);
    if (m.is_null()) {
      ASSERT_TRUE(st.fail(cl->job, cl->attempt, "unstable", "blew up", std::nullopt, orch::now_seconds()));
      continue;
    }
    const json series = {{"columns", common::triaxial::series_columns()}, {"rows", json::array()}};
    ASSERT_TRUE(st.complete(cl->job, cl->attempt, m,
                            {{"wall", 2.0}, {"steps", 1000}, {"dt", 1e-4}, {"particle_steps", 5e5}}, series,
                            orch::now_seconds()));
  }
}

double sigma_3_of(const json& scene) { return scene["triaxial"]["confining_pressure"].get<double>(); }
double friction_of(const json& scene) { return scene["contact"]["friction_deg"].get<double>(); }

}  // namespace

TEST(Calibration, BadSpecsAreRefusedAtTheirPointers) {
  EXPECT_TRUE(pointers(calibration_spec()).empty());
  auto with = [](const std::string& pointer, const json& value) {
    json s = calibration_spec();
    s[json::json_pointer(pointer)] = value;
    return s;
  };
  EXPECT_EQ(pointers(with("/confining_pressures", {1e5, 2e5, 1e5})), std::set<std::string>{"/confining_pressures/2"});
  EXPECT_EQ(pointers(with("/confining_pressures", json::array())), std::set<std::string>{"/confining_pressures"});
  // Below the scene's 1 kPa: the scene check, mapped back to the pressure's index.
  EXPECT_EQ(pointers(with("/confining_pressures", {1e5, 500})), std::set<std::string>{"/confining_pressures/1"});
  EXPECT_EQ(pointers(with("/triaxial/grains", 10)), std::set<std::string>{"/triaxial/grains"});
  EXPECT_EQ(pointers(with("/triaxial/confining_pressure", 1e5)), std::set<std::string>{"/triaxial/confining_pressure"});
  EXPECT_EQ(pointers(with("/medium/length", 4)), std::set<std::string>{"/medium/length"});
  EXPECT_EQ(pointers(with("/medium/density", 10)), std::set<std::string>{"/medium/density"});
  EXPECT_EQ(pointers(with("/kind", "impact")), std::set<std::string>{"/kind"});
  EXPECT_EQ(pointers(with("/target/friction_deg", 90)), std::set<std::string>{"/target/friction_deg"});

  json search = calibration_spec();
  search.erase("target");
  search["search"] = {{"friction_deg", {20, 30}}};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search"});
  search["target"] = {{"friction_deg", 30}};
  EXPECT_TRUE(pointers(search).empty());
  // A searched parameter pinned in contact is fine; the search's values are what is checked.
  search["contact"] = {{"friction_deg", 10}};
  EXPECT_TRUE(pointers(search).empty());
  search["search"]["friction_deg"] = {20, 95, 40};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search/friction_deg/1"});
  search["search"]["friction_deg"] = {20, 30, 20};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search/friction_deg/2"});
  search["search"] = {{"friction_deg", {20}}};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search/friction_deg"});
  search["search"] = {{"friction_deg", {20, 30}}, {"rolling_limit", {0.1, 0.2}}, {"rolling_stiffness", {0.01, 0.1}}};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search"});
  search["search"] = {{"normal_modulus", {1e8, 2e8}}};
  EXPECT_EQ(pointers(search), std::set<std::string>{"/search/normal_modulus"});

  // Over HTTP: 422 invalid_campaign with every violation's pointer.
  InProcess s("calibration-refused");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns", with("/confining_pressures", {1e5, 1e5}).dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_EQ(body(r)["error"]["code"], "invalid_campaign");
  EXPECT_EQ(body(r)["error"]["details"]["violations"][0]["pointer"], "/confining_pressures/1");
  EXPECT_TRUE(s.store().campaigns().empty());
}

TEST(Calibration, ExpandsIntoATriaxialJobPerCombinationAndPressure) {
  json spec = calibration_spec();
  spec["search"] = {{"rolling_limit", {0.1, 0.5}}, {"friction_deg", {20, 30, 40}}};
  const orch::Plan p = orch::plan_calibration(spec, {});
  EXPECT_EQ(p.kind, orch::kKindCalibration);
  EXPECT_EQ(p.cases.size(), 6u);      // 3 friction angles x 2 rolling limits
  EXPECT_EQ(p.locations.size(), 3u);  // the pressures
  EXPECT_EQ(p.jobs(), 18u);
  // Row-major in name order (friction_deg, then rolling_limit, the faster).
  EXPECT_EQ(orch::combination_values(p.normalized, 0), json({{"friction_deg", 20}, {"rolling_limit", 0.1}}));
  EXPECT_EQ(orch::combination_values(p.normalized, 1), json({{"friction_deg", 20}, {"rolling_limit", 0.5}}));
  EXPECT_EQ(orch::combination_values(p.normalized, 5), json({{"friction_deg", 40}, {"rolling_limit", 0.5}}));
  // The normalized blocks are the scene schema's defaults, cut to the calibration's fields.
  EXPECT_EQ(p.normalized["medium"], json({{"mean_radius", 0.2}, {"radius_spread", 0.3333333333333333},
                                          {"density", 2700}, {"seed", 1}}));
  EXPECT_EQ(p.normalized["fidelity"], json({{"time_step_factor", 0.2}}));
  EXPECT_EQ(p.normalized["target"]["tolerance_deg"], 1);
  EXPECT_FALSE(p.normalized["triaxial"].contains("confining_pressure"));
  for (const orch::CaseSpec& c : p.cases) EXPECT_EQ(c.sample, "");  // each test compacts its own sample

  const json scene = orch::job_scene(p, p.cases[3], p.locations[2]);
  EXPECT_EQ(scene["kind"], "triaxial");
  EXPECT_EQ(scene["dimension"], 3);
  EXPECT_EQ(scene["contact"]["friction_deg"], 30);
  EXPECT_EQ(scene["contact"]["rolling_limit"], 0.5);
  EXPECT_EQ(scene["contact"]["normal_modulus"], 2e8);  // the scene's default, unsearched
  EXPECT_EQ(scene["triaxial"]["confining_pressure"], 3e5);
  EXPECT_EQ(scene["triaxial"]["grains"], 500);
  EXPECT_EQ(scene["triaxial"]["strain_rate"], 0.01);
  EXPECT_TRUE(common::scene_violations(scene).empty()) << common::violations_text(common::scene_violations(scene));

  // Stored: a campaign of kind calibration, jobs on no sample, listed with the impact campaigns.
  InProcess s("calibration-expand");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns", spec.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["kind"], "calibration");
  EXPECT_EQ(body(r)["jobs"], 18);
  EXPECT_EQ(body(r)["links"]["calibration"], "/v1/campaigns/c1/calibration");
  r = c.Post("/v1/campaigns", spec.dump(), "application/json");
  EXPECT_EQ(r->status, 200);  // the same calibration again: the live one
  r = c.Get("/v1/campaigns");
  ASSERT_EQ(body(r)["campaigns"].size(), 1u);
  EXPECT_EQ(body(r)["campaigns"][0]["kind"], "calibration");
  EXPECT_TRUE(s.store().samples().empty());
  // Claimed in rank order: every combination's first pressure before any second.
  std::vector<std::pair<double, double>> claimed;
  for (int i = 0; i < 7; ++i) {
    auto cl = s.store().claim("w0", "", {}, orch::now_seconds());
    ASSERT_TRUE(cl);
    EXPECT_EQ(cl->sample, "");
    EXPECT_EQ(cl->scene["kind"], "triaxial");
    claimed.emplace_back(friction_of(cl->scene), sigma_3_of(cl->scene));
  }
  for (int i = 0; i < 6; ++i) EXPECT_EQ(claimed[std::size_t(i)].second, 1e5) << i;
  EXPECT_EQ(claimed[6], std::make_pair(20.0, 2e5));
  // An impact route on a calibration: 409.
  r = c.Get("/v1/campaigns/c1/diagram");
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(body(r)["error"]["code"], "wrong_kind");
}

TEST(Calibration, DryRunPricesEachTestOnItsGrainsAndSteps) {
  // The default law (MODEL.md 3 by hand): the stiffest partner of the smallest grain (r = 0.1333 m,
  // m = 26.80 kg) is the largest (r = 0.2667 m): k_n = 2 E_n a b / (a + b) = 3.556e7 N/m,
  // sqrt(m / k_n) = 8.683e-4 s, so dt = 0.2 x that = 1.7366e-4 s; the shear 0.1 / 0.01 = 10 s is
  // 57 582 steps, plus the 53 000 of compaction: 110 582 steps of 500 grains per test.
  InProcess s("calibration-cost");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns?dry_run=true&slots=1", calibration_spec().dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json d = body(r);
  EXPECT_EQ(d["jobs"], 3);
  EXPECT_NEAR(d["per_case"][0]["dt"].get<double>(), 1.7366e-4, 1e-8) << d["per_case"][0].dump();
  EXPECT_NEAR(d["total"]["particle_steps"].get<double>(), 3 * 500 * 110582.36, 3 * 500 * 1.0);
  EXPECT_TRUE(s.store().campaigns().empty());
}

TEST(Calibration, ReportsTheEnvelopeOfTheValidTestsAndTheVerdict) {
  InProcess s("calibration-report");
  auto c = s.client();
  json spec = calibration_spec();
  spec["confining_pressures"] = {1e5, 2e5, 3e5, 4e5};
  auto r = c.Post("/v1/campaigns", spec.dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  r = c.Get("/v1/campaigns/c1/calibration");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r)["verdict"]["result"], "pending");
  EXPECT_EQ(body(r)["combinations"][0]["envelope"], nullptr);

  // phi = 30 deg through the origin (sigma_1 = 3 sigma_3) at 100-300 kPa; the 400 kPa test was
  // sheared too fast (flagged) and peaked far above: left out, the envelope stays at 30 deg.
  run_all(s.store(), [](const json& scene) {
    const double p = sigma_3_of(scene);
    if (p == 4e5)
      return triaxial_metrics(p, 10 * p, json::array({{{"name", common::triaxial::kQuasiStatic},
                                                       {"reason", "max inertial number 0.02 >= 0.001"}}}));
    return triaxial_metrics(p, 3 * p);
  });
  r = c.Get("/v1/campaigns/c1/calibration");
  ASSERT_EQ(r->status, 200) << r->body;
  const json b = body(r);
  const json& k = b["combinations"][0];
  ASSERT_EQ(k["tests"].size(), 4u);
  EXPECT_EQ(k["tests"][0]["sigma_3"], 1e5);
  EXPECT_EQ(k["tests"][0]["peak_q"], 2e5);
  EXPECT_NEAR(k["tests"][0]["peak_friction_deg"].get<double>(), 30, 1e-9);
  EXPECT_EQ(k["tests"][0]["in_envelope"], true);
  EXPECT_EQ(k["tests"][3]["in_envelope"], false);
  EXPECT_EQ(k["tests"][3]["excluded"], "not quasi-static: max inertial number 0.02 >= 0.001");
  EXPECT_EQ(k["tests"][3]["validity"]["ok"], false);
  EXPECT_EQ(k["envelope"]["circles"], 3);
  EXPECT_NEAR(k["envelope"]["friction_deg_origin"].get<double>(), 30, 1e-9);
  EXPECT_NEAR(k["envelope"]["friction_deg"].get<double>(), 30, 1e-9);
  EXPECT_NEAR(k["envelope"]["cohesion"].get<double>(), 0, 1e-6);
  EXPECT_NEAR(k["envelope"]["r2"].get<double>(), 1, 1e-12);
  EXPECT_EQ(k["verdict"]["result"], "pass");
  EXPECT_EQ(b["verdict"]["result"], "pass");
  EXPECT_EQ(b["chosen"], nullptr);
  EXPECT_EQ(b["state"], "completed");

  // CSV: a header and a line per test.
  r = c.Get("/v1/campaigns/c1/calibration?format=csv");
  ASSERT_EQ(r->status, 200);
  std::istringstream lines(r->body);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("combination,sigma_3,job,state,error_code,peak_q,", 0), 0u) << header;
  int n = 0;
  while (std::getline(lines, line)) ++n;
  EXPECT_EQ(n, 4);

  // The tests' series through the job routes, with the triaxial columns.
  r = c.Get("/v1/jobs/" + k["tests"][0]["job"].get<std::string>() + "/series?format=csv");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->body.rfind("t,axial_strain,q,volumetric_strain,", 0), 0u) << r->body;
  // Stored particle-steps are the run's own (a triaxial run says no grains).
  EXPECT_EQ(s.store().campaign("c1")->done_particle_steps, 4 * 5e5);

  // Unknown id: 404; an impact campaign: 409.
  EXPECT_EQ(c.Get("/v1/campaigns/c9/calibration")->status, 404);
  const json impact = {{"dimension", 2},
                       {"medium", {{"length", 4}}},
                       {"grid", {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}}},
                       {"locations", {{"area", 1.0}, {"per_side", 1}}},
                       {"run", {{"duration", 0.1}}}};
  ASSERT_EQ(c.Post("/v1/campaigns", impact.dump(), "application/json")->status, 201);
  r = c.Get("/v1/campaigns/c2/calibration");
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(body(r)["error"]["code"], "wrong_kind");
  EXPECT_EQ(c.Get("/v1/campaigns/c2/diagram")->status, 200);
}

TEST(Calibration, ASearchChoosesTheCombinationNearestTheTarget) {
  InProcess s("calibration-search");
  auto c = s.client();
  json spec = calibration_spec();
  spec["confining_pressures"] = {1e5, 2e5};
  spec["search"] = {{"friction_deg", {20, 30, 40}}};
  spec["target"] = {{"friction_deg", 35}, {"tolerance_deg", 1}};
  ASSERT_EQ(c.Post("/v1/campaigns", spec.dump(), "application/json")->status, 201);
  // The soil's angle per local friction: 20 -> 28, 30 -> 35.4, 40 -> 44 deg; the 200 kPa test at
  // local 40 deg fails, its combination keeps one circle.
  const std::map<double, double> phi = {{20, 28}, {30, 35.4}, {40, 44}};
  run_all(s.store(), [&](const json& scene) {
    const double p = sigma_3_of(scene), local = friction_of(scene);
    if (local == 40 && p == 2e5) return json(nullptr);
    return triaxial_metrics(p, peak_sigma_1(p, phi.at(local)));
  });
  auto r = c.Get("/v1/campaigns/c1/calibration");
  ASSERT_EQ(r->status, 200) << r->body;
  const json b = body(r);
  ASSERT_EQ(b["combinations"].size(), 3u);
  const double expected[] = {28, 35.4, 44};
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(b["combinations"][k]["envelope"]["friction_deg_origin"].get<double>(), expected[k], 1e-9) << k;
  EXPECT_EQ(b["combinations"][0]["verdict"]["result"], "fail");
  EXPECT_EQ(b["combinations"][1]["verdict"]["result"], "pass");
  EXPECT_NEAR(b["combinations"][1]["difference_deg"].get<double>(), 0.4, 1e-9);
  const json& failed = b["combinations"][2];
  EXPECT_EQ(failed["envelope"]["circles"], 1);
  EXPECT_EQ(failed["tests"][1]["state"], "failed");
  EXPECT_EQ(failed["tests"][1]["excluded"], "failed: unstable: blew up");
  EXPECT_EQ(b["chosen"]["combination"], 1);
  EXPECT_EQ(b["chosen"]["values"], json({{"friction_deg", 30}}));
  EXPECT_EQ(b["verdict"]["result"], "pass");
  // CSV: the searched parameter is a column, the chosen combination marked.
  r = c.Get("/v1/campaigns/c1/calibration?format=csv");
  EXPECT_EQ(r->body.rfind("combination,friction_deg,sigma_3,", 0), 0u) << r->body;
  EXPECT_NE(r->body.find(",pass,true\n"), std::string::npos) << r->body;
}
