// A calibration's tests, envelopes and verdicts (calibration_report.h).
#include "calibration_report.h"

#include <algorithm>
#include <cmath>

#include "calibration.h"
#include "common/json_schema.h"
#include "common/metrics.h"
#include "common/numbers.h"
#include "common/triaxial.h"
#include "common/validity.h"

namespace talus::orch {

namespace {

using common::short_number;

bool is_number(const json& m, const char* name) { return m.is_object() && m.contains(name) && m[name].is_number(); }

// Why a test is not in its combination's envelope; "" when it is.
std::string exclusion(const JobRow& j) {
  if (j.state == JobState::queued || j.state == JobState::running)
    return std::string("not finished (") + state_name(j.state) + ")";
  if (j.state != JobState::done)
    return std::string(state_name(j.state)) + (j.error_code ? ": " + *j.error_code : "") +
           (j.error_message ? ": " + *j.error_message : "");
  for (const common::ValidityFlag& f : common::validity_flags(j.metrics)) {
    if (f.name == common::triaxial::kQuasiStatic) return "not quasi-static: " + f.reason;
    if (f.name == common::triaxial::kConfinement) return "sigma_3 not held: " + f.reason;
  }
  for (const char* peak : {common::triaxial::kPeakSigma1, common::triaxial::kPeakSigma3})
    if (!is_number(j.metrics, peak)) {
      const json reasons = j.metrics.is_object() ? j.metrics.value(common::kUndefinedReasons, json::object()) : json();
      return std::string("no peak (") + peak + (reasons.contains(peak) ? ": " + reasons[peak].get<std::string>() : "") +
             ")";
    }
  return "";
}

// The envelope of the tests fit for it and the verdict against the target.
void judge(CombinationResult& c, const json& target) {
  std::vector<common::MohrCircle> circles;
  int unfinished = 0;
  for (const TriaxialTest& t : c.tests) {
    unfinished += t.job.state == JobState::queued || t.job.state == JobState::running;
    if (t.excluded.empty())
      circles.push_back({t.job.metrics[common::triaxial::kPeakSigma3].get<double>(), t.job.metrics[common::triaxial::kPeakSigma1].get<double>()});
  }
  c.envelope = common::fit_envelope(circles);
  if (!c.envelope)
    c.no_envelope = circles.empty() ? "no test is fit for the envelope (each test's `excluded` says why)"
                                    : "no friction angle in [0, 90) deg fits the peaks";
  const bool targeted = target.is_object();
  if (c.envelope && targeted) c.difference_deg = c.envelope->friction_deg_origin - target["friction_deg"].get<double>();
  if (!targeted) {
    c.verdict = {"", "no target given"};
  } else if (unfinished > 0) {
    c.verdict = {kPending, std::to_string(unfinished) + " of " + std::to_string(c.tests.size()) + " tests still to run"};
  } else if (!c.envelope) {
    c.verdict = {kFail, c.no_envelope};
  } else {
    const double tolerance = target["tolerance_deg"].get<double>(), d = *c.difference_deg;
    const std::string text = "friction_deg_origin " + short_number(c.envelope->friction_deg_origin) + " deg over " +
                             std::to_string(c.envelope->circles) + " tests, " + short_number(d) +
                             " deg from the target " + short_number(target["friction_deg"].get<double>()) + " deg";
    c.verdict = std::abs(d) <= tolerance ? Verdict{kPass, text + ", within " + short_number(tolerance) + " deg"}
                                         : Verdict{kFail, text + ", beyond " + short_number(tolerance) + " deg"};
  }
}

// A search's choice and the calibration's verdict.
void choose(CalibrationReport& r, const json& normalized) {
  if (!normalized.contains("search")) {
    r.verdict = r.combinations.front().verdict;
    return;
  }
  int pending = 0;
  for (const CombinationResult& c : r.combinations) pending += c.verdict.result == kPending;
  if (pending > 0) {
    r.verdict = {kPending, std::to_string(pending) + " of " + std::to_string(r.combinations.size()) +
                               " combinations still have tests to run"};
    return;
  }
  for (const CombinationResult& c : r.combinations)
    if (c.difference_deg && (!r.chosen || std::abs(*c.difference_deg) < std::abs(*r.combinations[*r.chosen].difference_deg)))
      r.chosen = c.index;
  if (!r.chosen) {
    r.verdict = {kFail, "no combination has an envelope"};
    return;
  }
  const CombinationResult& c = r.combinations[std::size_t(*r.chosen)];
  r.verdict = {c.verdict.result, "combination " + std::to_string(c.index) + " " + c.values.dump() +
                                     " is the nearest the target: " + c.verdict.reason};
}

json verdict_json(const Verdict& v) {
  return {{"result", v.result.empty() ? json(nullptr) : json(v.result)}, {"reason", v.reason}};
}

json optional_number(const std::optional<double>& v) { return v ? common::json_number(*v) : json(nullptr); }

}  // namespace

CalibrationReport calibration_report(const json& n, const std::vector<JobRow>& jobs) {
  CalibrationReport r;
  const std::size_t combinations = calibration_combinations(n);
  const json& pressures = n["confining_pressures"];
  for (std::size_t k = 0; k < combinations; ++k) {
    CombinationResult c;
    c.index = int(k);
    c.values = combination_values(n, int(k));
    c.contact = calibration_scene(n, int(k), 0)["contact"];
    r.combinations.push_back(std::move(c));
  }
  for (const JobRow& j : jobs) {
    if (j.case_index < 0 || std::size_t(j.case_index) >= combinations) continue;
    if (j.location < 0 || std::size_t(j.location) >= pressures.size()) continue;
    r.combinations[std::size_t(j.case_index)].tests.push_back(
        {j.location, pressures[std::size_t(j.location)].get<double>(), j, exclusion(j)});
  }
  const json target = n.value("target", json(nullptr));
  for (CombinationResult& c : r.combinations) {
    std::sort(c.tests.begin(), c.tests.end(),
              [](const TriaxialTest& a, const TriaxialTest& b) { return a.pressure < b.pressure; });
    judge(c, target);
  }
  choose(r, n);
  return r;
}

json test_json(const TriaxialTest& t) {
  const JobRow& j = t.job;
  const bool done = j.state == JobState::done;
  json row = {{"sigma_3", t.sigma_3},
              {"job", j.id},
              {"state", state_name(j.state)},
              {"error", j.error_code ? json{{"code", *j.error_code}, {"message", j.error_message.value_or("")}}
                                     : json(nullptr)}};
  for (const char* name : kTestMetrics)
    row[name] = done && j.metrics.is_object() && j.metrics.contains(name) ? j.metrics[name] : json(nullptr);
  row["validity"] = done ? common::validity_json(common::validity_flags(j.metrics)) : json(nullptr);
  row["in_envelope"] = t.excluded.empty();
  row["excluded"] = t.excluded.empty() ? json(nullptr) : json(t.excluded);
  return row;
}

json envelope_json(const std::optional<common::Envelope>& e) {
  if (!e) return nullptr;
  return {{"circles", e->circles},
          {"friction_deg_origin", common::json_number(e->friction_deg_origin)},
          {"friction_deg", optional_number(e->friction_deg)},
          {"cohesion", optional_number(e->cohesion)},
          {"r2", optional_number(e->r2)}};
}

json calibration_json(const json& n, const CalibrationReport& r) {
  json combinations = json::array();
  for (const CombinationResult& c : r.combinations) {
    json tests = json::array();
    for (const TriaxialTest& t : c.tests) tests.push_back(test_json(t));
    combinations.push_back({{"index", c.index},
                            {"values", c.values},
                            {"contact", c.contact},
                            {"tests", tests},
                            {"envelope", envelope_json(c.envelope)},
                            {"no_envelope", c.no_envelope.empty() ? json(nullptr) : json(c.no_envelope)},
                            {"difference_deg", optional_number(c.difference_deg)},
                            {"verdict", verdict_json(c.verdict)}});
  }
  json chosen = nullptr;
  if (r.chosen) {
    const CombinationResult& c = r.combinations[std::size_t(*r.chosen)];
    chosen = {{"combination", c.index},
              {"values", c.values},
              {"friction_deg_origin", common::json_number(c.envelope->friction_deg_origin)},
              {"difference_deg", optional_number(c.difference_deg)}};
  }
  return {{"target", n.value("target", json(nullptr))},
          {"search", n.value("search", json(nullptr))},
          {"confining_pressures", n["confining_pressures"]},
          {"compared", "friction_deg_origin: the envelope through the origin (a cohesionless soil)"},
          {"combinations", combinations},
          {"chosen", chosen},
          {"verdict", verdict_json(r.verdict)}};
}

}  // namespace talus::orch
