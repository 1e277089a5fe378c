// What a run reports about the model's validity and about what it could not know: the result
// JSON of a run with an unknown final penetration and a lateral_walls flag against the result
// schema, `talus-engine run` on contacts too soft for the load (outside_validity, exit 4), and its
// --skin-steps speed knob (the same results).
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
  ImpactMetrics whole;
  whole.t_first_contact = 0.001, whole.impact_duration = 0.02, whole.wave_arrival = 0.005, whole.wave_speed = 300;
  whole.t_prime = 0.021;
  const json clean = metrics_json(whole);
  EXPECT_EQ(clean["undefined"], json::object());
  EXPECT_EQ(clean["validity"], json::parse(R"({"ok": true, "flags": []})"));
}

// A time or speed the run's physics did not produce is no number either: a boulder that never
// touched the layer has no first contact, no T_imp, no wave and no t'. Each is null, and each null
// metric says why; the message still matches the schema.
TEST(ResultJson, MetricsThePhysicsDidNotProduceAreNullWithTheirReason) {
  ImpactResult r;  // nothing recorded: no contact
  r.metrics.final_penetration.reset();
  r.metrics.undefined["final_penetration"] = "the run stopped before the boulder came to rest";
  const json m = metrics_json(r.metrics);
  for (const char* name : {"t_first_contact", "impact_duration", "wave_arrival", "wave_speed", "t_prime"}) {
    EXPECT_TRUE(m[name].is_null()) << name;
    EXPECT_TRUE(undefined_reason(m, name).has_value()) << name;
  }
  for (const std::string& name : metric_names()) {
    if (m.contains(name) && m[name].is_null()) {
      EXPECT_TRUE(undefined_reason(m, name).has_value()) << name;
    }
  }
  EXPECT_EQ(undefined_reason(m, "final_penetration"), "the run stopped before the boulder came to rest");
  // An auto-domain box whose run measured no wave says so the same way; a measured T_imp stays.
  r.auto_domain = true;
  r.domain_boxes.push_back({.side = 4.2, .grains = 900, .lateral_ok = false, .wave_arrival = -1,
                            .impact_duration = 0.031, .energy_drift = 0.002});
  const json run = run_info_json(r);
  const json& box = run["domain_boxes"].at(0);
  EXPECT_TRUE(box["wave_arrival"].is_null());
  EXPECT_EQ(undefined_reason(box, "wave_arrival"), undefined_reason(m, "wave_arrival"));
  EXPECT_DOUBLE_EQ(box["impact_duration"].get<double>(), 0.031);
  EXPECT_FALSE(undefined_reason(box, "impact_duration").has_value());
  const json msg = {{"type", "result"}, {"job", "j"}, {"kind", "impact"}, {"metrics", m},
                    {"series", series_json(r.series.rows)}, {"run", run}};
  const auto v = message_schema("result")->validate(json::parse(msg.dump()));
  EXPECT_TRUE(v.empty()) << violations_text(v);
  // A result stored with -1 (an older engine) reads the same once its undefined values are null.
  json stored = m;
  for (const char* name : {"t_first_contact", "impact_duration", "wave_arrival", "wave_speed", "t_prime"})
    stored[name] = -1.0;
  stored["undefined"] = {{"final_penetration", "the run stopped before the boulder came to rest"}};
  EXPECT_EQ(undefined_as_null(stored), m);
  // A value that is defined stays as it is, -1 included where -1 is a value (a speed may be).
  stored["rebound_velocity"] = -1.0;
  EXPECT_EQ(undefined_as_null(stored)["rebound_velocity"], -1.0);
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

// `run --skin-steps` is a speed knob: every margin at half the skin (0) against the engine's fast
// bodies' margins on the 2D example, whose boulder throws grains into the air. The series and the
// metrics are the same bits; the lists are rebuilt less often with the margins.
TEST(RunCommand, SkinStepsChangeTheRebuildsNotTheResults) {
  const std::string out = talus::test::fresh_dir("talus-skin", "steps");
  const std::string scene = (kSchemas / "examples" / "impact.json").string();
  auto run = [&](const std::string& name, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"run", scene, "--out", out + "/" + name, "--cache", out + "/cache", "--threads", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(run_engine(args, out + "/" + name + ".log"), 0) << read_text(out + "/" + name + ".log");
    return read_json(out + "/" + name + "/metrics.json");
  };
  const json margins = run("margins", {}), half = run("half", {"--skin-steps", "0"});
  EXPECT_EQ(read_text(out + "/margins/series.csv"), read_text(out + "/half/series.csv"));
  EXPECT_EQ(margins["metrics"], half["metrics"]);
  EXPECT_EQ(margins["run"]["steps"], half["run"]["steps"]);
  EXPECT_LT(margins["run"]["list_rebuilds"].get<int>(), half["run"]["list_rebuilds"].get<int>())
      << margins["run"].dump() << half["run"].dump();
  // A negative count is refused by name.
  EXPECT_NE(run_engine({"run", scene, "--out", out + "/bad", "--skin-steps", "-1"}, out + "/bad.log"), 0);
  EXPECT_NE(read_text(out + "/bad.log").find("--skin-steps"), std::string::npos) << read_text(out + "/bad.log");
}
