// The HTTP API in process (a Store, no worker pool): the OpenAPI document against the registered
// routes, errors, and the renderings over synthetic stored results. The samples are
// test_samples.cpp.
#include <gtest/gtest.h>
#include <zip.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "api_in_process.h"
#include "campaign.h"
#include "server.h"
#include "store.h"
#include "talusd_assets.h"

using nlohmann::json;
using namespace talus;
using namespace talus::test;
namespace fs = std::filesystem;

namespace {

// paths -> methods of an OpenAPI YAML document written the way schemas/openapi.yaml is: path
// keys indented 2 under `paths:`, operations indented 4.
std::map<std::string, std::set<std::string>> openapi_operations(const std::string& yaml) {
  std::map<std::string, std::set<std::string>> out;
  std::istringstream in(yaml);
  std::string line, current;
  bool in_paths = false;
  while (std::getline(in, line)) {
    if (line.rfind("paths:", 0) == 0) {
      in_paths = true;
      continue;
    }
    if (!in_paths) continue;
    if (!line.empty() && line[0] != ' ' && line[0] != '#') break;  // next top-level key
    if (line.rfind("  /", 0) == 0 && line.back() == ':') {
      current = line.substr(2, line.size() - 3);
      out[current];
    } else if (line.rfind("    ", 0) == 0 && line.size() > 4 && line[4] != ' ' && !current.empty()) {
      const std::string key = line.substr(4, line.find(':') - 4);
      for (const char* m : {"get", "post", "put", "delete", "patch"})
        if (key == m) {
          std::string up = key;
          for (char& c : up) c = char(std::toupper(static_cast<unsigned char>(c)));
          out[current].insert(up);
        }
    }
  }
  return out;
}

// A 2D campaign of one case at three locations (jobs c1-0-0 .. c1-0-2 on a fresh store).
json one_case_spec(const std::string& name) {
  return {{"name", name},
          {"dimension", 2},
          {"medium", {{"length", 4}}},
          {"grid", {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}}},
          {"locations", {{"area", 1.0}, {"per_side", 3}}},
          {"run", {{"duration", 0.1}}}};
}


// Claims the next job and completes it with this analysis; its id.
std::string complete_next(orch::Store& st, const json& analysis) {
  auto cl = st.claim("w0", "", {}, orch::now_seconds());
  EXPECT_TRUE(cl);
  if (!cl) return "";
  EXPECT_TRUE(st.complete(cl->job, cl->attempt, {{"max_f_boul", 1.0}}, {{"wall", 1.0}}, json::object(),
                          orch::now_seconds(), analysis));
  return cl->job;
}

}  // namespace

TEST(OpenApi, DocumentsExactlyTheRegisteredRoutes) {
  // The served document is the compiled-in copy of schemas/openapi.yaml.
  std::ifstream f(fs::path(TALUS_SOURCE_DIR) / "schemas" / "openapi.yaml");
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_EQ(text.str(), api::embedded::kOpenApi);
  const auto documented = openapi_operations(text.str());
  ASSERT_GE(documented.size(), 10u);

  orch::Store store(fresh_dir("openapi") + "/talus.db");
  api::Api a(store, nullptr, {});
  std::map<std::string, std::set<std::string>> registered;
  for (const auto& r : a.routes()) registered[r.path].insert(r.method);
  for (const auto& [path, methods] : registered) {
    ASSERT_TRUE(documented.count(path)) << path << " is served but not in openapi.yaml";
    EXPECT_EQ(documented.at(path), methods) << path;
  }
  for (const auto& [path, methods] : documented)
    EXPECT_TRUE(registered.count(path)) << path << " is in openapi.yaml but not served";
  // SERVICE.md's table.
  for (const char* p : {"/v1/campaigns", "/v1/campaigns/{id}", "/v1/campaigns/{id}/cancel", "/v1/campaigns/{id}/diagram",
                        "/v1/campaigns/{id}/cases", "/v1/campaigns/{id}/cases/{case}/locations",
                        "/v1/campaigns/{id}/cases/{case}/stats", "/v1/jobs/{id}", "/v1/jobs/{id}/series", "/healthz",
                        "/metrics", "/"})
    EXPECT_TRUE(registered.count(p)) << p;
}

TEST(OpenApi, ServedAtItsRoute) {
  InProcess s("served");
  auto c = s.client();
  auto r = c.Get("/openapi.yaml");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, api::embedded::kOpenApi);
}

TEST(Api, ErrorsAreJson) {
  api::ApiOptions o;
  o.token = "sesame";
  o.max_body = 1000;
  InProcess s("errors", o);
  auto c = s.client();
  auto expect_error = [&](const httplib::Result& r, int status, const std::string& code, const std::string& fragment) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, status) << r->body;
    const json b = body(r);
    ASSERT_TRUE(b.contains("error")) << r->body;
    EXPECT_EQ(b["error"]["code"], code) << r->body;
    EXPECT_NE(b["error"]["message"].get<std::string>().find(fragment), std::string::npos) << r->body;
    EXPECT_TRUE(b["error"]["details"].is_object());
  };
  expect_error(c.Get("/v2/nothing"), 404, "not_found", "/v2/nothing");
  expect_error(c.Delete("/v1/campaigns"), 405, "method_not_allowed", "DELETE");
  auto r = c.Put("/v1/jobs/c1-0-0", "{}", "application/json");
  expect_error(r, 405, "method_not_allowed", "GET");
  EXPECT_EQ(r->get_header_value("Allow"), "GET");
  expect_error(c.Post("/v1/campaigns", "{}", "application/json"), 401, "unauthorized", "bearer token");
  httplib::Headers bad = {{"Authorization", "Bearer wrong"}};
  expect_error(c.Post("/v1/campaigns", bad, "{}", "application/json"), 401, "unauthorized", "invalid");
  httplib::Headers good = {{"Authorization", "Bearer sesame"}};
  expect_error(c.Post("/v1/campaigns", good, std::string(2000, ' '), "application/json"), 413, "payload_too_large", "larger");
  expect_error(c.Post("/v1/campaigns", good, "{}", "text/plain"), 415, "unsupported_media_type", "application/json");
  expect_error(c.Post("/v1/campaigns", good, "{\"grid\":", "application/json"), 400, "invalid_json", "not JSON");
  expect_error(c.Post("/v1/campaigns", good, "{}", "application/json"), 422, "invalid_campaign", "/grid");
  expect_error(c.Get("/v1/campaigns/c1"), 404, "not_found", "c1");
  expect_error(c.Get("/v1/campaigns/x1"), 400, "invalid_id", "x1");
  expect_error(c.Get("/v1/campaigns?colour=1"), 400, "invalid_parameter", "colour");
  expect_error(c.Get("/v1/jobs/c1-0"), 400, "invalid_id", "c1-0");
  EXPECT_TRUE(s.store().campaigns().empty());
  // GETs need no token.
  r = c.Get("/v1/campaigns");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(body(r)["campaigns"], json::array());
}

TEST(Api, RendersStoredResults) {
  InProcess s("render");
  auto c = s.client();
  const json spec = {{"name", "render"},
                     {"dimension", 2},
                     {"medium", {{"length", 4}}},
                     {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {8}}}},
                     {"locations", {{"area", 1.0}, {"per_side", 3}}},
                     {"run", {{"duration", 0.1}}}};
  auto r = c.Post("/v1/campaigns", spec.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["id"], "c1");
  EXPECT_EQ(body(r)["jobs"], 6);
  EXPECT_EQ(r->get_header_value("Location"), "/v1/campaigns/c1");
  // The same spec again: the existing campaign.
  r = c.Post("/v1/campaigns", spec.dump(), "application/json; charset=utf-8");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r)["created"], false);
  EXPECT_EQ(body(r)["id"], "c1");

  // Results by hand: case 0 bounces at 2 of 3 locations, case 1 at none; one job of case 1 is left.
  const json series = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}, {0.001, 2.0}}}};
  orch::Store& st = s.store();
  for (int k = 0; k < 5; ++k) {
    auto cl = st.claim("w0", "", {}, orch::now_seconds());
    ASSERT_TRUE(cl);
    // The values follow the job, not the claim order: i = 3 x case + location.
    const int i = 3 * (cl->job[3] - '0') + (cl->job[5] - '0');
    const bool bounce = cl->job == "c1-0-0" || cl->job == "c1-0-1";
    const json m = {{"t_prime", 0.01}, {"window_forces", {bounce ? 1.0 : 9.0}}, {"weight", 10.0},
                    {"max_f_boul", 1000.0 * (i + 1)}, {"rebound_velocity", 2.0}, {"impact_duration", 0.01},
                    {"max_penetration", 0.1}, {"r_n", 0.1 * (i + 1)}};
    ASSERT_TRUE(st.complete(cl->job, cl->attempt, m, {{"wall", 1.0}, {"steps", 10}, {"grains", 5}}, series, orch::now_seconds()));
  }
  r = c.Get("/v1/campaigns/c1/diagram");
  ASSERT_EQ(r->status, 200) << r->body;
  json d = body(r);
  EXPECT_EQ(d["cases"][0]["bounced"], 2);
  EXPECT_EQ(d["cases"][0]["verdict"], "bounce");
  EXPECT_EQ(d["cases"][1]["n"], 2);
  EXPECT_EQ(d["cases"][1]["verdict"], "no_bounce");
  EXPECT_EQ(d["incomplete_cases"], json({1}));
  r = c.Get("/v1/campaigns/c1/diagram?p_cri=0.7");
  EXPECT_EQ(body(r)["cases"][0]["verdict"], "no_bounce");
  r = c.Get("/v1/campaigns/c1/diagram?alpha_cri=0.05");  // 0.5 N: F^ = 1 N no longer bounces
  EXPECT_EQ(body(r)["cases"][0]["verdict"], "no_bounce");
  // Above criteria.alpha_max (0.2) the early-stopped runs' verdicts are not final: refused.
  r = c.Get("/v1/campaigns/c1/diagram?alpha_cri=1");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(body(r)["error"]["code"], "invalid_parameter");
  EXPECT_NE(body(r)["error"]["message"].get<std::string>().find("criteria.alpha_max = 0.2"), std::string::npos)
      << r->body;
  EXPECT_EQ(body(r)["error"]["details"]["alpha_max"], 0.2);
  r = c.Get("/v1/campaigns/c1/diagram?format=csv");
  EXPECT_EQ(r->get_header_value("Content-Type").rfind("text/csv", 0), 0u);
  r = c.Get("/v1/campaigns/c1/diagram?format=svg");
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_NE(r->body.find("1 of 2 cases incomplete"), std::string::npos);
  r = c.Get("/v1/campaigns/c1/diagram?format=png");
  EXPECT_EQ(r->status, 400);
  r = c.Get("/v1/campaigns/c1/diagram?alpha_cri=2");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r)["error"]["message"].get<std::string>().find("alpha_cri"), std::string::npos);

  r = c.Get("/v1/campaigns/c1/cases");
  json cases = body(r)["cases"];
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0]["metrics"]["max_f_boul"]["n"], 3);
  // Case 0: 1000, 2000, 3000 N (the first three claims), mean 2000, s 1000.
  EXPECT_DOUBLE_EQ(cases[0]["metrics"]["max_f_boul"]["mean"].get<double>(), 2000.0);
  EXPECT_DOUBLE_EQ(cases[0]["metrics"]["max_f_boul"]["s"].get<double>(), 1000.0);
  EXPECT_EQ(cases[1]["done"], 2);
  EXPECT_EQ(cases[1]["pending"], 1);
  // Restitution: case 0 has R_n 0.1, 0.2, 0.3 (mean 0.2, s 0.1, t*(0.975, 2) = 4.302653:
  // half-width 0.2484138); case 1 0.4, 0.5. No result holds r_t: n 0, all null.
  const json rn = cases[0]["restitution"]["r_n"];
  EXPECT_EQ(cases[0]["restitution"]["rebounded"], 3);
  EXPECT_EQ(rn["n"], 3);
  EXPECT_NEAR(rn["mean"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(rn["s"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(rn["confidence"]["half_width"].get<double>(), 0.2484138, 1e-7);
  EXPECT_EQ(rn["confidence"]["level"], 0.95);
  EXPECT_EQ(cases[1]["restitution"]["r_n"]["n"], 2);
  const json no_ci = {{"level", 0.95}, {"dof", nullptr}, {"t_star", nullptr}, {"half_width", nullptr},
                      {"note", "the confidence interval of a mean needs at least 2 values"}};
  EXPECT_EQ(cases[1]["restitution"]["r_t"],
            json({{"n", 0}, {"mean", nullptr}, {"s", nullptr}, {"low", nullptr}, {"high", nullptr}, {"confidence", no_ci}}));
  // The diagram and the case table describe a case alike.
  d = body(c.Get("/v1/campaigns/c1/diagram"));
  for (std::size_t i = 0; i < 2; ++i)
    for (const char* k : {"case", "radius_rm", "thickness_rm", "locations", "bounced", "fraction", "verdict", "complete",
                          "failed", "pending"})
      EXPECT_EQ(cases[i][k], d["cases"][i][k]) << "case " << i << ": " << k;
  r = c.Get("/v1/campaigns/c1/cases?format=csv");
  ASSERT_EQ(r->status, 200);
  const std::string table = r->body;
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "case,radius_rm,thickness_rm,locations,done,failed,pending,bounced,fraction,verdict,complete,"
            "max_f_boul_mean,max_f_boul_s,rebound_velocity_mean,rebound_velocity_s,max_penetration_mean,"
            "max_penetration_s,impact_duration_mean,impact_duration_s,rebounded,"
            "r_n_n,r_n_mean,r_n_s,r_n_low,r_n_high,r_t_n,r_t_mean,r_t_s,r_t_low,r_t_high,"
            "r_v_n,r_v_mean,r_v_s,r_v_low,r_v_high,r_e_n,r_e_mean,r_e_s,r_e_low,r_e_high");
  // (s of three equal penetrations is 0 up to rounding: the row is compared before it.)
  EXPECT_NE(table.find("\n0,1,8,3,3,0,0,2,0.6666666667,bounce,true,2000,1000,2,0,0.1,"), std::string::npos) << table;
  // Case 1's R_n: 0.4, 0.5, mean 0.45, s 0.0707107, t*(0.975, 1) = 12.706205: 0.45 -+ 0.6353102.
  EXPECT_NE(table.find("\n1,2,8,3,2,0,1,0,0,no_bounce,false,4500,707.1067812,2,0,0.1,0,0.01,0,2,"
                       "2,0.45,0.07071067812,-0.1853102368,1.085310237,0,,,,,0,,,,,0,,,,\n"),
            std::string::npos)
      << table;
  r = c.Get("/v1/campaigns/c1/cases/0/locations");
  json locs = body(r)["locations"];
  ASSERT_EQ(locs.size(), 3u);
  EXPECT_EQ(locs[0]["bounced"], true);
  EXPECT_EQ(locs[2]["bounced"], false);
  EXPECT_DOUBLE_EQ(locs[1]["x"].get<double>(), 2.0);
  r = c.Get("/v1/campaigns/c1/cases/2/locations");
  EXPECT_EQ(r->status, 404);
  r = c.Get("/v1/campaigns/c1/cases/0/stats?metric=max_f_boul&reference=1");
  ASSERT_EQ(r->status, 200) << r->body;
  json stats = body(r);
  EXPECT_EQ(stats["n"], 3);
  EXPECT_EQ(stats["reference"]["n"], 2);
  EXPECT_EQ(stats["difference"]["dof"], 1.0);
  r = c.Get("/v1/campaigns/c1/cases/0/stats?metric=nope");
  EXPECT_EQ(r->status, 400);
  r = c.Get("/v1/campaigns/c1/cases/0/stats?reference=c9/0");
  EXPECT_EQ(r->status, 404);

  r = c.Get("/v1/jobs/c1-0-0/series?format=csv");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "t,F_boul\n0,1\n0.001,2\n");
  r = c.Get("/v1/jobs/c1-1-2/series");
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(body(r)["error"]["code"], "no_result");

  r = c.Get("/metrics");
  EXPECT_NE(r->body.find("talus_jobs{state=\"done\"} 5"), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("talus_http_requests_total{route=\"/v1/campaigns/{id}/diagram\",method=\"GET\",status=\"200\"}"),
            std::string::npos);
  EXPECT_NE(r->body.find("talus_http_request_duration_seconds_bucket"), std::string::npos);

  r = c.Post("/v1/campaigns/c1/cancel", "", "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r)["state"], "cancelled");
  EXPECT_EQ(st.campaign("c1")->counts.cancelled, 1);
}

// The model's validity per job and on the diagram, over HTTP: one case of 3 locations, one job
// failed outside_validity (overlap), one done with the lateral_walls flag and an unknown final
// penetration, one done and clean.
TEST(Api, ShowsValidityPerJobAndOnTheDiagram) {
  InProcess s("validity");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns", one_case_spec("validity").dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const json series = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}}}};
  const std::string overlap_message =
      "outside validity (overlap): at t = 0.02 s (step 9, dt = 0.002 s) an overlap reached 1.2 of the smaller "
      "radius, 20 % beyond the limit 1, at a step 0.2 of the critical step";
  const std::string lateral_reason = "(L / H) t_a = (4 m / 1.6 m) x 0.004 s = 0.01 s <= T_imp = 0.02 s";
  orch::Store& st = s.store();
  for (int i = 0; i < 3; ++i) {
    auto cl = st.claim("w0", "", {}, orch::now_seconds());
    ASSERT_TRUE(cl);
    if (cl->job == "c1-0-0") {
      ASSERT_TRUE(st.fail(cl->job, cl->attempt, "outside_validity", overlap_message, std::nullopt, orch::now_seconds()));
      continue;
    }
    json m = {{"t_prime", 0.01}, {"window_forces", {1.0}}, {"weight", 10.0}, {"max_f_boul", 1000.0},
              {"final_penetration", nullptr}, {"undefined", json::object()},
              {"validity", {{"ok", true}, {"flags", json::array()}}}};
    if (cl->job == "c1-0-1") {
      m["undefined"]["final_penetration"] = "the run stopped at t = 0.05 s once the bounce verdict was final";
      m["impact_duration"] = -1.0;  // as engines before undefined_as_null stored a T_imp there was none of
      m["validity"] = {{"ok", false}, {"flags", {{{"name", "lateral_walls"}, {"reason", lateral_reason}}}}};
    } else {
      m["final_penetration"] = 0.1;
    }
    ASSERT_TRUE(st.complete(cl->job, cl->attempt, m, {{"wall", 1.0}, {"steps", 10}, {"grains", 5}}, series,
                            orch::now_seconds()));
  }
  // One job at a time: the failed one says which limit, the flagged one why.
  json j = body(c.Get("/v1/jobs/c1-0-0"));
  EXPECT_EQ(j["error"]["code"], "outside_validity");
  EXPECT_EQ(j["validity"], json({{"ok", false}, {"flags", {{{"name", "overlap"}, {"reason", overlap_message}}}}}));
  j = body(c.Get("/v1/jobs/c1-0-1"));
  EXPECT_EQ(j["validity"]["ok"], false);
  EXPECT_EQ(j["validity"]["flags"][0]["name"], "lateral_walls");
  EXPECT_EQ(j["metrics"]["undefined"]["final_penetration"],
            "the run stopped at t = 0.05 s once the bounce verdict was final");
  EXPECT_TRUE(j["metrics"]["impact_duration"].is_null());  // never shown as the number -1
  EXPECT_TRUE(j["metrics"]["undefined"]["impact_duration"].is_string());
  j = body(c.Get("/v1/jobs/c1-0-2"));
  EXPECT_EQ(j["validity"], json({{"ok", true}, {"flags", json::array()}}));

  // The locations view: validity and the reasons of unknown metrics per row, flags in the CSV.
  json locs = body(c.Get("/v1/campaigns/c1/cases/0/locations"))["locations"];
  ASSERT_EQ(locs.size(), 3u);
  EXPECT_EQ(locs[0]["validity"]["flags"][0]["name"], "overlap");
  EXPECT_EQ(locs[1]["validity"]["flags"][0]["reason"], lateral_reason);
  EXPECT_TRUE(locs[1]["final_penetration"].is_null());
  EXPECT_EQ(locs[1]["undefined"]["final_penetration"],
            "the run stopped at t = 0.05 s once the bounce verdict was final");
  EXPECT_TRUE(locs[1]["impact_duration"].is_null());
  EXPECT_TRUE(locs[1]["undefined"]["impact_duration"].is_string());
  EXPECT_EQ(locs[2]["validity"]["ok"], true);
  const std::string table = c.Get("/v1/campaigns/c1/cases/0/locations?format=csv")->body;
  const std::string header = table.substr(0, table.find('\n'));
  EXPECT_EQ(header.substr(header.size() - std::string(",error_code,validity_flags").size()), ",error_code,validity_flags");
  const auto line = [&](int k) {
    std::size_t a = 0;
    for (int n = 0; n <= k; ++n) a = table.find('\n', a) + 1;
    return table.substr(a, table.find('\n', a) - a);
  };
  EXPECT_EQ(line(0).substr(line(0).size() - std::string(",outside_validity,overlap").size()), ",outside_validity,overlap");
  EXPECT_EQ(line(1).substr(line(1).size() - std::string(",lateral_walls").size()), ",lateral_walls");
  EXPECT_EQ(line(2).back(), ',');  // no flag: an empty field

  // The diagram: the counts by reason, the marker and its legend, the CSV columns.
  const json d = body(c.Get("/v1/campaigns/c1/diagram"));
  EXPECT_EQ(d["cases"][0]["outside_validity"],
            json::parse(R"({"jobs": 2, "by_limit": {"overlap": 1, "lateral_walls": 1}})"));
  EXPECT_EQ(d["outside_validity_cases"], json::array({0}));
  const std::string svg = c.Get("/v1/campaigns/c1/diagram?format=svg")->body;
  EXPECT_NE(svg.find("class=\"outside-validity\""), std::string::npos);
  EXPECT_NE(svg.find(">outside validity</text>"), std::string::npos);
  const std::string csv = c.Get("/v1/campaigns/c1/diagram?format=csv")->body;
  EXPECT_NE(csv.find(",outside_validity,outside_validity_overlap,outside_validity_lateral_walls,"), std::string::npos);
  EXPECT_NE(csv.find(",1,0,2,1,1,0.2,0.6\n"), std::string::npos) << csv;  // failed, pending, the counts
}

// A job's energy propagation (scene analysis.energy_propagation) as stored with its result: as
// JSON and as CSV (one line per frame and part); 404 no_analysis for a job that did not ask,
// A route's dot is a dot: /openapi.yaml is served, /openapiXyaml is no route.
TEST(Api, ADotInARouteMatchesOnlyADot) {
  InProcess s("route-dot");
  auto c = s.client();
  EXPECT_EQ(c.Get("/openapi.yaml")->status, 200);
  const auto r = c.Get("/openapiXyaml");
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(body(r)["error"]["code"], "not_found");
}

// no_result before a job is done, not_found for no job; the job's links name it when asked.
TEST(Api, ServesAJobsEnergyPropagationOnlyWhenItsSceneAskedForIt) {
  InProcess s("energy-propagation");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns", one_case_spec("energy-propagation").dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const json ep = {{"parts", {{{"crown", 0}, {"part", "central"}, {"r_in", 0.0}, {"r_out", 0.2}, {"too_small", true}},
                              {{"crown", 0}, {"part", "lateral"}, {"r_in", 0.0}, {"r_out", 0.2}, {"too_small", true}}}},
                   {"columns", {"ek", "es"}},
                   {"frames", {{{"t", 0.0}, {"values", {{1.0, 2.0}, {3.0, 4.0}}}},
                               {{"t", 0.01}, {"values", {{5.0, 6.0}, {7.0, 8.0}}}}}}};
  orch::Store& st = s.store();
  const std::vector<std::string> done = {complete_next(st, {{"energy_propagation", ep}}), complete_next(st, nullptr)};
  r = c.Get("/v1/jobs/" + done[0] + "/energy-propagation");
  ASSERT_EQ(r->status, 200) << r->body;
  json b = body(r);
  EXPECT_EQ(b["job"], done[0]);
  b.erase("job");
  EXPECT_EQ(b, ep);
  r = c.Get("/v1/jobs/" + done[0] + "/energy-propagation?format=csv");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->body,
            "t,crown,part,r_in,r_out,too_small,ek,es\n"
            "0,0,central,0,0.2,true,1,2\n0,0,lateral,0,0.2,true,3,4\n"
            "0.01,0,central,0,0.2,true,5,6\n0.01,0,lateral,0,0.2,true,7,8\n");
  auto expect_404 = [&](const std::string& path, const std::string& code) {
    const auto a = c.Get(path);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->status, 404) << path;
    EXPECT_EQ(body(a)["error"]["code"], code) << a->body;
  };
  expect_404("/v1/jobs/" + done[1] + "/energy-propagation", "no_analysis");
  const auto none = c.Get("/v1/jobs/" + done[1] + "/energy-propagation");
  EXPECT_NE(body(none)["error"]["message"].get<std::string>().find("analysis.energy_propagation"), std::string::npos);
  expect_404("/v1/jobs/c1-0-2/energy-propagation", "no_result");
  expect_404("/v1/jobs/c9-0-0/energy-propagation", "not_found");
}

// Force chains, beside the energy propagation in the same stored analysis: JSON as stored, CSV
// a line per frame (t, then the columns; a null as an empty field); 404 no_analysis for a job
// whose scene asked for the energy propagation only.
TEST(Api, ServesAJobsForceChainsBesideItsOtherAnalyses) {
  InProcess s("force-chains");
  auto c = s.client();
  auto r = c.Post("/v1/campaigns", one_case_spec("force-chains").dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const json fc = {{"columns", {"chains", "cone_spacing"}},
                   {"frames", {{{"t", 0.0}, {"values", {0, nullptr}}, {"chains", json::array()}},
                               {{"t", 0.01}, {"values", {2, 1.5}}, {"chains", json::array()}}}},
                   {"chains", json::array()},
                   {"buckling", json::array()}};
  const json ep = {{"parts", json::array()}, {"columns", json::array()}, {"frames", json::array()}};
  orch::Store& st = s.store();
  const std::vector<std::string> done = {complete_next(st, {{"energy_propagation", ep}, {"force_chains", fc}}),
                                         complete_next(st, {{"energy_propagation", ep}})};
  r = c.Get("/v1/jobs/" + done[0] + "/force-chains");
  ASSERT_EQ(r->status, 200) << r->body;
  json b = body(r);
  EXPECT_EQ(b["job"], done[0]);
  b.erase("job");
  EXPECT_EQ(b, fc);
  r = c.Get("/v1/jobs/" + done[0] + "/force-chains?format=csv");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->body, "t,chains,cone_spacing\n0,0,\n0.01,2,1.5\n");
  EXPECT_EQ(c.Get("/v1/jobs/" + done[0] + "/energy-propagation")->status, 200);
  r = c.Get("/v1/jobs/" + done[1] + "/force-chains");
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(body(r)["error"]["code"], "no_analysis") << r->body;
  EXPECT_EQ(c.Get("/v1/jobs/" + done[0] + "/force-chains?format=xml")->status, 400);
}

namespace {

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Each entry of a zip archive, in order: (name, bytes, compression method), read back by libzip
// from a file holding `archive`.
struct ZipEntry {
  std::string name, bytes;
  int method = -1;
};
std::vector<ZipEntry> zip_entries(const std::string& archive, const fs::path& scratch) {
  write_file(scratch, archive);
  int error = 0;
  zip_t* z = zip_open(scratch.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &error);
  EXPECT_NE(z, nullptr) << "libzip error " << error;
  std::vector<ZipEntry> out;
  if (!z) return out;
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    EXPECT_EQ(zip_stat_index(z, zip_uint64_t(i), 0, &st), 0);
    std::string bytes(st.size, '\0');
    zip_file_t* f = zip_fopen_index(z, zip_uint64_t(i), 0);
    EXPECT_NE(f, nullptr);
    if (f) {
      EXPECT_EQ(zip_fread(f, bytes.data(), st.size), zip_int64_t(st.size));
      zip_fclose(f);
    }
    out.push_back({st.name, bytes, st.comp_method});
  }
  zip_discard(z);
  return out;
}

// A campaign of one_case_spec whose scenes ask for the frames (analysis.frames).
void submit_with_frames(orch::Store& st, const std::string& name) {
  json spec = one_case_spec(name);
  spec["analysis"] = {{"frames", {{"interval", 0.01}}}};
  ASSERT_TRUE(st.submit(spec.dump(), orch::plan_campaign(spec, {})).created);
}

void expect_error(const httplib::Result& r, int status, const std::string& code, const std::string& fragment) {
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, status) << r->body;
  const json b = body(r);
  EXPECT_EQ(b["error"]["code"], code) << r->body;
  EXPECT_NE(b["error"]["message"].get<std::string>().find(fragment), std::string::npos) << r->body;
}

}  // namespace

// A job's ParaView frames (scene analysis.frames) as the engine wrote them under
// <outputs>/<job>/: the stored listing with each file's route, each listed file's exact bytes
// (and nothing else from the directory), the zip of them all at their relative paths, 404
// file_missing once a listed file is gone, no_analysis for a job that did not ask; the job's
// links name the frames.
TEST(Api, ServesAJobsFrameFilesAndTheirZip) {
  const RemovedAtEnd outputs{fresh_dir("frames-outputs")};
  api::ApiOptions o;
  o.outputs_dir = outputs.path;
  InProcess s("frames", o);
  auto c = s.client();
  orch::Store& st = s.store();
  submit_with_frames(st, "frames");
  const std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
      "<DataSet timestep=\"0.01\" file=\"frames/frame_00000.vtp\"/>\n"
      "<DataSet timestep=\"0.02\" file=\"frames/frame_00001.vtp\"/>\n</Collection>\n</VTKFile>\n";
  const std::string vtp0 = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"><PolyData/></VTKFile>\n";
  const std::string vtp1 = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"><PolyData><Piece/></PolyData></VTKFile>\n";
  const json frames = {{"interval", 0.01},
                       {"pvd", "frames.pvd"},
                       {"bodies", 3},
                       {"files", {{{"t", 0.01}, {"file", "frames/frame_00000.vtp"}, {"bytes", vtp0.size()}},
                                  {{"t", 0.02}, {"file", "frames/frame_00001.vtp"}, {"bytes", vtp1.size()}}}},
                       {"reason", nullptr}};
  const std::string job = complete_next(st, {{"frames", frames}});
  const std::string other = complete_next(st, nullptr);
  const fs::path dir = fs::path(o.outputs_dir) / job;
  write_file(dir / "frames.pvd", pvd);
  write_file(dir / "frames" / "frame_00000.vtp", vtp0);
  write_file(dir / "frames" / "frame_00001.vtp", vtp1);
  write_file(dir / "notes.txt", "on disk, not listed");
  const std::string route = "/v1/jobs/" + job + "/frames";

  auto r = c.Get(route);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r), json({{"job", job},
                           {"interval", 0.01},
                           {"bodies", 3},
                           {"reason", nullptr},
                           {"frames", {{{"t", 0.01}, {"file", "frames/frame_00000.vtp"}, {"bytes", vtp0.size()},
                                        {"href", route + "/frame_00000.vtp"}},
                                       {{"t", 0.02}, {"file", "frames/frame_00001.vtp"}, {"bytes", vtp1.size()},
                                        {"href", route + "/frame_00001.vtp"}}}},
                           {"pvd", route + "/frames.pvd"},
                           {"zip", route + ".zip"}}));
  EXPECT_EQ(body(c.Get("/v1/jobs/" + job))["links"]["frames"], route);
  for (const auto& [name, bytes] : std::map<std::string, std::string>{
           {"frames.pvd", pvd}, {"frame_00000.vtp", vtp0}, {"frame_00001.vtp", vtp1}}) {
    r = c.Get(route + "/" + name);
    ASSERT_EQ(r->status, 200) << name << ": " << r->body;
    EXPECT_EQ(r->body, bytes) << name;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/xml") << name;
  }
  // Only listed names: not the directory's other files, nothing above it.
  for (const std::string name : {"notes.txt", "frame_00002.vtp", "..", "frames"}) {
    r = c.Get(route + "/" + name);
    expect_error(r, 404, "not_found", "'" + name + "'");
    EXPECT_EQ(body(r)["error"]["details"]["parameter"], "name") << name;
  }
  expect_error(c.Get(route + "/..%2F..%2Ftalus.db"), 404, "not_found", "no route");

  r = c.Get(route + ".zip");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/zip");
  EXPECT_EQ(r->get_header_value("Content-Disposition"), "attachment; filename=\"" + job + "-frames.zip\"");
  const std::vector<ZipEntry> want = {{"frames.pvd", pvd, ZIP_CM_DEFLATE},
                                      {"frames/frame_00000.vtp", vtp0, ZIP_CM_DEFLATE},
                                      {"frames/frame_00001.vtp", vtp1, ZIP_CM_DEFLATE}};
  const std::vector<ZipEntry> got = zip_entries(r->body, fs::path(o.outputs_dir) / "frames.zip");
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].name, want[i].name) << i;
    EXPECT_EQ(got[i].bytes, want[i].bytes) << i;
    EXPECT_EQ(got[i].method, want[i].method) << i;
  }

  // A listed file gone from the disk.
  fs::remove(dir / "frames" / "frame_00001.vtp");
  const std::string gone = (dir / "frames" / "frame_00001.vtp").string();
  expect_error(c.Get(route + "/frame_00001.vtp"), 404, "file_missing", gone);
  expect_error(c.Get(route + ".zip"), 404, "file_missing", gone);
  EXPECT_EQ(c.Get(route + "/frame_00000.vtp")->status, 200);

  // A job without the frames, one without a result, no job.
  for (const std::string suffix : {"/frames", "/frames/frames.pvd", "/frames.zip"}) {
    expect_error(c.Get("/v1/jobs/" + other + suffix), 404, "no_analysis", "analysis.frames");
    expect_error(c.Get("/v1/jobs/c1-0-2" + suffix), 404, "no_result", "c1-0-2");
    expect_error(c.Get("/v1/jobs/c9-0-0" + suffix), 404, "not_found", "c9-0-0");
  }
  // The links of a job whose scene has no analysis name no frames.
  r = c.Post("/v1/campaigns", one_case_spec("no-frames").dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_FALSE(body(c.Get("/v1/jobs/c2-0-0"))["links"].contains("frames"));
}

// Frames without files to serve: the engine had no output directory (pvd null, no files, the
// reason given), or talusd has no outputs directory (ApiOptions::outputs_dir ""): the listing
// with null routes, 404 not_found for the files and the zip.
TEST(Api, ListsAJobsFramesWithoutRoutesWhenNoFileCanBeServed) {
  InProcess s("frames-unserved");
  auto c = s.client();
  orch::Store& st = s.store();
  submit_with_frames(st, "frames-unserved");
  const json listed = {{"interval", 0.01},
                       {"pvd", "frames.pvd"},
                       {"bodies", 3},
                       {"files", {{{"t", 0.01}, {"file", "frames/frame_00000.vtp"}, {"bytes", 10}}}},
                       {"reason", nullptr}};
  const json none = {{"interval", 0.01}, {"pvd", nullptr}, {"bodies", 3}, {"files", json::array()},
                     {"reason", "the engine was given no output directory"}};
  const std::string unserved = complete_next(st, {{"frames", listed}});
  const std::string empty = complete_next(st, {{"frames", none}});

  auto r = c.Get("/v1/jobs/" + unserved + "/frames");
  ASSERT_EQ(r->status, 200) << r->body;
  json b = body(r);
  EXPECT_EQ(b["frames"], json::parse(R"([{"t": 0.01, "file": "frames/frame_00000.vtp", "bytes": 10, "href": null}])"));
  EXPECT_EQ(b["pvd"], nullptr);
  EXPECT_EQ(b["zip"], nullptr);
  expect_error(c.Get("/v1/jobs/" + unserved + "/frames/frame_00000.vtp"), 404, "not_found", "--outputs-dir");
  expect_error(c.Get("/v1/jobs/" + unserved + "/frames.zip"), 404, "not_found", "--outputs-dir");

  r = c.Get("/v1/jobs/" + empty + "/frames");
  ASSERT_EQ(r->status, 200) << r->body;
  b = body(r);
  EXPECT_EQ(b["frames"], json::array());
  EXPECT_EQ(b["reason"], "the engine was given no output directory");
  EXPECT_EQ(b["pvd"], nullptr);
  EXPECT_EQ(b["zip"], nullptr);
  expect_error(c.Get("/v1/jobs/" + empty + "/frames/frames.pvd"), 404, "not_found", "'frames.pvd'");
  r = c.Get("/v1/jobs/" + empty + "/frames.zip");
  expect_error(r, 404, "not_found", "the engine was given no output directory");
  EXPECT_EQ(body(r)["error"]["details"]["reason"], "the engine was given no output directory");
}
