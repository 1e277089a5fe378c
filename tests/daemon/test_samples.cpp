// The samples over the HTTP API in process (a Store, no worker pool): GET /v1/samples and
// /v1/samples/{key} against a sample report as the engine sends it.
#include <gtest/gtest.h>

#include <string>

#include "api_in_process.h"
#include "store.h"

using nlohmann::json;
using namespace talus;
using namespace talus::test;

namespace {

// A run.sample as the engine reports it (the issue "The bed decides the first impact").
json engine_sample_report() {
  return json::parse(R"({
    "method": "count", "target": 1.6, "height": 1.63, "height_deviation": 0.03,
    "porosity": 0.187, "bulk_density": 2195.1, "coordination": 3.9, "settle_time": 1.25, "steps": 41250,
    "criterion": 0.02, "reused": false, "grains": 52,
    "quality": {
      "slice": 0.2,
      "profile": [{"z_lo": 0.0, "z_hi": 0.4, "porosity": 0.21, "coordination": 3.5, "grains": 14},
                  {"z_lo": 0.4, "z_hi": 0.8, "porosity": 0.18, "coordination": 4.1, "grains": 15},
                  {"z_lo": 0.8, "z_hi": 1.2, "porosity": 0.18, "coordination": 4.0, "grains": 14},
                  {"z_lo": 1.2, "z_hi": 1.63, "porosity": 0.32, "coordination": 2.9, "grains": 9}],
      "top_porosity": 0.32, "top_layer": [1.23, 1.63], "interior_porosity": 0.187,
      "surface": {"area": [0.8, 3.2, 0.0, 0.0], "columns": 6, "mean": 1.6, "min": 1.51, "max": 1.68, "roughness": 0.05},
      "floating_fraction": 0.019, "floating": 1, "contacts": 101}
  })");
}

}  // namespace

// GET /v1/samples/{key} serves what the engine reported of a sample verbatim, and what
// determines it; GET /v1/samples lists them without the depth profile; a job names its sample.
TEST(Api, ServesSamplesAsTheEngineReportedThem) {
  InProcess s("samples");
  auto c = s.client();
  const json spec = {{"name", "samples"},
                     {"dimension", 2},
                     {"medium", {{"length", 4}}},
                     {"grid", {{"boulder_radius_rm", {1}}, {"thickness_rm", {8, 10}}}},
                     {"locations", {{"area", 1.0}, {"per_side", 2}}},
                     {"run", {{"duration", 0.1}}},
                     {"deposition", {{"method", "count"}}}};
  auto r = c.Post("/v1/campaigns", spec.dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  orch::Store& st = s.store();
  auto cl = st.claim("w0", "", {}, orch::now_seconds());
  ASSERT_TRUE(cl);
  ASSERT_EQ(cl->job, "c1-0-0");
  EXPECT_EQ(cl->scene["deposition"]["method"], "count");  // the campaign's options reach the job
  const json report = engine_sample_report();
  const json run = {{"wall", 1.0}, {"steps", 10}, {"grains", 52}, {"sample", report}};
  const json series = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}}}};
  ASSERT_TRUE(st.complete(cl->job, cl->attempt, {{"max_f_boul", 1.0}}, run, series, orch::now_seconds()));

  // The job names its sample; the sample answers with the engine's report as it was sent.
  r = c.Get("/v1/jobs/c1-0-0");
  ASSERT_EQ(r->status, 200) << r->body;
  const std::string key = body(r)["sample"];
  EXPECT_EQ(key, cl->sample);
  r = c.Get("/v1/samples/" + key);
  ASSERT_EQ(r->status, 200) << r->body;
  json b = body(r);
  EXPECT_EQ(b["key"], key);
  EXPECT_EQ(b["dimension"], 2);
  EXPECT_EQ(b["thickness_rm"], 8);
  EXPECT_EQ(b["medium"]["length"], 4);
  EXPECT_FALSE(b["medium"].contains("thickness_rm"));
  EXPECT_EQ(b["prepared"], true);
  EXPECT_EQ(b["sample"], report);  // verbatim, quality profile included
  EXPECT_EQ(b["runs"], 1);
  EXPECT_EQ(b["jobs"], 2);         // its two locations
  EXPECT_TRUE(b["first_used"].is_number());
  EXPECT_EQ(b["first_used"], b["last_used"]);

  // The other thickness: known, not yet prepared.
  const std::string other = body(c.Get("/v1/jobs/c1-1-0"))["sample"];
  EXPECT_NE(other, key);
  b = body(c.Get("/v1/samples/" + other));
  EXPECT_EQ(b["prepared"], false);
  EXPECT_TRUE(b["sample"].is_null());
  EXPECT_EQ(b["runs"], 0);
  EXPECT_EQ(b["jobs"], 2);
  EXPECT_TRUE(b["first_used"].is_null());

  // The listing: both, in the order asked for, the report without its profile.
  r = c.Get("/v1/samples");
  ASSERT_EQ(r->status, 200) << r->body;
  const json list = body(r)["samples"];
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["key"], key);
  EXPECT_EQ(list[1]["key"], other);
  json brief = report;
  brief["quality"].erase("profile");
  EXPECT_EQ(list[0]["sample"], brief);
  EXPECT_EQ(list[0]["jobs"], 2);
  EXPECT_TRUE(list[1]["sample"].is_null());

  // A malformed key is 400 invalid_id naming the parameter; an unknown one 404.
  for (const char* bad : {"s0123", "S0123456789abcdef", "s0123456789ABCDEF", "s0123456789abcdeg", "c1",
                          "s0123456789abcdef0"}) {
    SCOPED_TRACE(bad);
    r = c.Get(std::string("/v1/samples/") + bad);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << r->body;
    EXPECT_EQ(body(r)["error"]["code"], "invalid_id");
    EXPECT_EQ(body(r)["error"]["details"]["parameter"], "key");
  }
  r = c.Get("/v1/samples/s0123456789abcdef");
  EXPECT_EQ(r->status, 404) << r->body;
  EXPECT_EQ(body(r)["error"]["code"], "not_found");
  r = c.Get("/v1/samples?prepared=true");
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(body(r)["error"]["code"], "invalid_parameter");
}
