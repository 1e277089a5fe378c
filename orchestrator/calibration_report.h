// What a calibration's stored triaxial tests say (GET /v1/campaigns/{id}/calibration): per
// combination of searched contact values, its tests (one per confining pressure), the
// Mohr-Coulomb envelope over the peaks of the tests fit for it (common/mohr_coulomb.h), and the
// verdict against the target friction angle; for a search, the combination chosen.
//
// Rules:
//   - A test enters its envelope when it is done, quasi-static and held sigma_3 (no
//     common/triaxial.h kQuasiStatic or kConfinement flag in metrics.validity) and has a peak
//     (peak_sigma_1 and peak_sigma_3 are numbers); otherwise it is listed with the reason.
//   - The friction angle compared with the target is the envelope's through the origin
//     (friction_deg_origin: a cohesionless soil, defined from one test on); the free fit's
//     friction_deg and cohesion are reported beside it.
//   - A combination is pending while one of its tests is queued or running; then it passes when
//     |friction_deg_origin - target.friction_deg| <= target.tolerance_deg, and fails otherwise
//     or without an envelope. Without a target there is no verdict.
//   - A search chooses, once no combination is pending, the combination with an envelope whose
//     friction angle is nearest the target (the first on a tie); the calibration's verdict is the
//     chosen one's (without a search: its one combination's).
// Proved by tests/daemon/test_calibration.cpp.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/mohr_coulomb.h"
#include "common/triaxial.h"
#include "records.h"

namespace talus::orch {

// The stored metrics of a triaxial test a calibration reports per test (common/triaxial.h's
// result vocabulary), in column order.
inline constexpr const char* kTestMetrics[] = {
    common::triaxial::kPeakQ,           common::triaxial::kPeakAxialStrain, common::triaxial::kPeakFriction,
    common::triaxial::kDilatancy,       common::triaxial::kYoungModulus,    common::triaxial::kCompactedPorosity,
    common::triaxial::kMaxInertial,     common::triaxial::kSigma3Deviation, common::triaxial::kPeakSigma1,
    common::triaxial::kPeakSigma3};

// The verdict values; "" is no verdict (no target).
inline constexpr const char* kPass = "pass";
inline constexpr const char* kFail = "fail";
inline constexpr const char* kPending = "pending";

struct TriaxialTest {
  int pressure = 0;       // index in confining_pressures
  double sigma_3 = 0;     // asked [Pa]
  JobRow job;             // with its metrics
  std::string excluded;   // why it is not in the envelope; "" when it is
};

struct Verdict {
  std::string result;  // kPass, kFail, kPending or "" (no target)
  std::string reason;
};

struct CombinationResult {
  int index = 0;
  json values;   // the searched values ({} without search)
  json contact;  // the whole contact law it ran
  std::vector<TriaxialTest> tests;
  std::optional<common::Envelope> envelope;
  std::string no_envelope;                // why envelope is empty
  std::optional<double> difference_deg;   // friction_deg_origin - target, with an envelope and a target
  Verdict verdict;
};

struct CalibrationReport {
  std::vector<CombinationResult> combinations;
  std::optional<int> chosen;  // a search's choice
  Verdict verdict;
};

// From the calibration's normalized spec and its jobs (Reads::jobs with metrics).
CalibrationReport calibration_report(const json& normalized, const std::vector<JobRow>& jobs);

// One test as a row: sigma_3, job, state, error, kTestMetrics, validity, in_envelope, excluded.
json test_json(const TriaxialTest& t);
// {circles, friction_deg_origin, friction_deg, cohesion, r2} (null members where the fit has none).
json envelope_json(const std::optional<common::Envelope>& e);
// The answer: target, search, confining_pressures, combinations (index, values, contact, tests,
// envelope, no_envelope, difference_deg, verdict), chosen, verdict.
json calibration_json(const json& normalized, const CalibrationReport& r);

}  // namespace talus::orch
