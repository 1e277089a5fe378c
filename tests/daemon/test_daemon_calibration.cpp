// A calibration campaign through talusd and the built engine: two biaxial tests of a small
// sample, their stored series and metrics, and the envelope and verdict served for them.
#include <algorithm>
#include <cmath>

#include "common/mohr_coulomb.h"
#include "common/triaxial.h"
#include "daemon_harness.h"

using namespace talus::test;
namespace tx = talus::common::triaxial;

TEST(Daemon, CalibrationRunsItsTestsAndServesTheirEnvelope) {
  Daemon d(fresh("calibration"));
  const json spec = json::parse(R"({
    "kind": "calibration", "name": "tiny biaxial", "dimension": 2,
    "triaxial": {"grains": 150, "max_axial_strain": 0.01, "series_strain": 0.001},
    "confining_pressures": [100000, 200000],
    "target": {"friction_deg": 25, "tolerance_deg": 20}
  })");
  const Reply sub = d.post("/v1/campaigns", spec.dump());
  ASSERT_EQ(sub.status, 201) << sub.body;
  const std::string id = sub.doc()["id"];
  EXPECT_EQ(sub.doc()["kind"], "calibration");
  EXPECT_EQ(sub.doc()["jobs"], 2);
  const json c = d.wait_completed(id);
  ASSERT_EQ(c["state"], "completed") << d.log_tail();

  const json report = d.get("/v1/campaigns/" + id + "/calibration").doc();
  ASSERT_TRUE(report.is_object()) << report.dump();
  ASSERT_EQ(report["combinations"].size(), 1u);
  const json& combination = report["combinations"][0];
  ASSERT_EQ(combination["tests"].size(), 2u);
  std::vector<talus::common::MohrCircle> circles;
  for (std::size_t i = 0; i < 2; ++i) {
    const json& t = combination["tests"][i];
    EXPECT_EQ(t["sigma_3"], spec["confining_pressures"][i]);
    const json job = d.get("/v1/jobs/" + t["job"].get<std::string>()).doc();
    ASSERT_EQ(job["state"], "done") << job.dump();
    EXPECT_EQ(job["scene"]["kind"], tx::kKind);
    EXPECT_EQ(job["scene"]["triaxial"]["confining_pressure"], spec["confining_pressures"][i]);
    const json& m = job["metrics"];
    // The engine compacted to the pressure asked and held it: the test is fit for the envelope.
    EXPECT_TRUE(m["validity"]["ok"].get<bool>()) << m.dump();
    EXPECT_LE(std::abs(m["compaction"]["mean_stress"].get<double>() / t["sigma_3"].get<double>() - 1), 0.02);
    EXPECT_EQ(t["in_envelope"], true) << t.dump();
    EXPECT_EQ(t[tx::kPeakQ], m[tx::kPeakQ]);
    // Its series: the vocabulary's columns, from eps_1 = 0 to the end of the shear.
    const json series = d.get("/v1/jobs/" + t["job"].get<std::string>() + "/series").doc();
    ASSERT_EQ(series["columns"], json(tx::series_columns())) << series.dump().substr(0, 400);
    ASSERT_GE(series["rows"].size(), 10u);
    EXPECT_EQ(series["rows"][0][1], 0.0);
    EXPECT_GE(series["rows"].back()[1].get<double>(), 0.01);
    circles.push_back({m[tx::kPeakSigma3].get<double>(), m[tx::kPeakSigma1].get<double>()});
  }
  // The envelope through the origin of the two stored peaks, and the verdict against the target.
  const auto fit = talus::common::fit_envelope(circles);
  ASSERT_TRUE(fit);
  const double phi = combination["envelope"]["friction_deg_origin"].get<double>();
  EXPECT_NEAR(phi, fit->friction_deg_origin, 1e-9);
  EXPECT_GT(phi, 5);
  EXPECT_LT(phi, 60);
  EXPECT_EQ(combination["envelope"]["circles"], 2);
  EXPECT_EQ(report["verdict"]["result"], std::abs(phi - 25) <= 20 ? "pass" : "fail") << report["verdict"].dump();
  // The CSV view: a header and a line per test.
  const Reply csv = d.get("/v1/campaigns/" + id + "/calibration?format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 3) << csv.body;
}
