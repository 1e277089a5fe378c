// A study variant against its reference (schemas/study.schema.json): the relative error of each
// compared metric, the agreement of the bouncing verdicts, and the cost, all from the runs'
// outcomes (a `result` message's metrics and run info, or its `error`). Engine-free: talusd
// compares stored results the same way.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/study.h"

namespace talus::common {

// One scene's run: its metrics and run info, or why it failed.
struct RunOutcome {
  bool ok = false;
  nlohmann::json metrics;   // `metrics` of the result (MODEL.md 5.2; common/metrics.h)
  nlohmann::json run;       // `run` of the result: wall, steps, grains, simulated; "cpu" when known
  std::string code, message;  // the error (not ok)
};
using Outcomes = std::map<std::string, RunOutcome>;  // by scene hash

// A worker `result` or `error` message (schemas/messages/) as an outcome.
RunOutcome outcome_of_message(const nlohmann::json& message);

// The metrics compared: max_f_boul, t_max_f_boul, impact_duration, max_penetration,
// final_penetration, rebound_velocity, amplification, r_n, r_v, r_e.
const std::vector<std::string>& compared_metrics();
// The alpha_cri the verdicts are compared at: 0, 0.01, ... up to the study's alpha_max
// (criteria.alpha_max, default 0.2: MODEL.md 5.3's sweep; early-stopped verdicts are final only
// up to it), alpha_max included.
std::vector<double> alpha_grid(double alpha_max);

// Summed over a variant's runs: wall [s], core seconds (the run's "cpu" when given, else wall),
// particle-steps = steps x (grains + 1), steps, grains, simulated time [s].
struct Cost {
  double wall = 0, core_seconds = 0, particle_steps = 0, steps = 0, grains = 0, simulated = 0;
  int runs = 0;  // runs counted (the variant's done locations)
};

// |variant - reference| / |reference| per matched location (same offset from the centre):
// `mean` and `worst` over the locations where both define the metric; `of_mean` the relative
// error of the mean over each side's locations (what a smaller set of locations is judged by).
// Null with `reason` where nothing could be compared.
struct MetricError {
  std::string metric;
  std::optional<double> mean, worst, of_mean;
  int compared = 0;
  std::string reason;
};

// Verdicts against the reference's, over the alpha grid: `local` is the fraction of (matched
// location, alpha) pairs with the same local verdict; `cases` the fraction of alphas with the same
// case verdict (bounce fraction >= p_cri); `at_alpha_cri` the case verdicts at the study's own
// alpha_cri; `disagree` the alphas whose case verdicts differ.
struct VerdictAgreement {
  std::optional<double> local, cases;
  std::optional<bool> at_alpha_cri;
  std::optional<bool> variant_bounces, reference_bounces;  // at alpha_cri, p_cri
  std::vector<double> disagree;
  std::string reason;
};

// The energy drift of a variant's done runs (metric energy_drift: |energy balance error| as a fraction
// of the boulder's initial kinetic energy, MODEL.md 3): a quality of the run itself, not an error
// against the reference. Null where no run defines it.
struct Drift {
  std::optional<double> mean, worst;
};

struct VariantComparison {
  std::string status;          // "done", "failed" (a location failed), "pending" (not all run)
  std::string code, message;   // the first failure
  int failed_location = -1;    // its index in the base's list
  Cost cost;
  Drift drift;
  std::vector<MetricError> errors;  // compared_metrics() order; empty unless done
  VerdictAgreement verdicts;
};

double relative_error(double value, double reference);  // NaN when the reference is 0

VariantComparison compare_variant(const StudyPlan& plan, const StudyVariant& variant, const Outcomes& outcomes);

}  // namespace talus::common
