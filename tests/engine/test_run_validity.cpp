// What a run reports about the model's validity and about what it could not know: the result
// JSON of a run with an unknown final penetration and a lateral_walls flag against the result
// schema, and `talus-engine run` on contacts too soft for the load (outside_validity, exit 4).
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/json_schema.h"
#include "common/metrics.h"
#include "common/schemas.h"
#include "common/series.h"
#include "cli_helpers.h"
#include "result_json.h"

using nlohmann::json;
using namespace talus;
using namespace talus::app;
using talus::test::read_json;
using talus::test::read_text;
using talus::test::run_engine;
using namespace talus::common;
namespace fs = std::filesystem;

namespace {

const fs::path kSchemas = TALUS_SCHEMA_DIR;

}  // namespace

// What a run could not know is null with its reason, and a broken validity limit is a named
// flag: both in the schema's shape.
TEST(ResultJson, UnknownMetricsAndValidityFlags) {
  ImpactResult r;
  r.metrics.final_penetration.reset();
  r.metrics.undefined["final_penetration"] = "the run stopped at t = 0.2 s once the bounce verdict was final";
  r.metrics.validity.push_back({"lateral_walls", "(L / H) t_a = 0.01 s <= T_imp = 0.011 s"});
  r.early_stopped = true;
  r.early_stop_rule = "bounce final: ...";
  const json msg = {{"type", "result"}, {"job", "j"}, {"kind", "impact"}, {"metrics", metrics_json(r.metrics)},
                    {"series", series_json(r.series.rows)}, {"run", run_info_json(r)}};
  const auto v = message_schema("result")->validate(json::parse(msg.dump()));
  EXPECT_TRUE(v.empty()) << violations_text(v);
  const json& m = msg["metrics"];
  EXPECT_TRUE(m["final_penetration"].is_null());
  EXPECT_FALSE(metric_value(m, "final_penetration").has_value());
  EXPECT_EQ(undefined_reason(m, "final_penetration"), r.metrics.undefined["final_penetration"]);
  EXPECT_FALSE(undefined_reason(m, "max_penetration").has_value());
  EXPECT_EQ(m["validity"], json::parse(R"({"ok": false, "flags": [{"name": "lateral_walls",
                                          "reason": "(L / H) t_a = 0.01 s <= T_imp = 0.011 s"}]})"));
  // A run with nothing to hide says so with empty members.
  const json clean = metrics_json(ImpactMetrics{});
  EXPECT_EQ(clean["undefined"], json::object());
  EXPECT_EQ(clean["validity"], json::parse(R"({"ok": true, "flags": []})"));
}

// Contacts 200 times softer than the default under a 20 m/s boulder: its contact with a grain,
// k = 2 E r R / (r + R) ~ 2.7e5 N/m, would need an overlap of about v sqrt(M_b / k) ~ 1 m, five
// grain radii, to stop 724 kg; the step stays 0.2 of the critical one. The run ends
// outside_validity (exit status 4), not unstable, and says which limit, by how much, when.
TEST(RunCommand, SoftContactsEndOutsideValidity) {
  const std::string out = talus::test::fresh_dir("talus-validity", "soft");
  json scene = json::parse(read_text(kSchemas / "examples" / "impact.json"));
  scene["contact"]["normal_modulus"] = 1e6;
  {
    std::ofstream f(out + "/soft.json");
    f << scene.dump();
  }
  const int status = run_engine({"run", out + "/soft.json", "--out", out, "--cache", out + "/cache", "--threads", "1"},
                            out + "/log");
  const std::string log = read_text(out + "/log");
  EXPECT_EQ(status, 4) << log;
  EXPECT_NE(log.find("error outside_validity: outside validity (overlap): at t = "), std::string::npos) << log;
  EXPECT_NE(log.find("% beyond the limit 1"), std::string::npos) << log;
  EXPECT_EQ(log.find("error unstable"), std::string::npos) << log;
}
