// Aggregation of stored per-job results (no rerun): global bouncing (MODEL.md 5.3) for any
// criteria from the local rule of common/bouncing.h and how sure each verdict is
// (common/verdict_confidence.h), the occurrence diagram with its regime boundary and its JSON,
// the per-case row every answer about cases shares, the per-case values and statistics of a
// metric (MODEL.md 5.4) and of the restitution coefficients. Renderings (CSV, SVG) are talusd's
// (api/).
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/verdict_confidence.h"
#include "records.h"  // the store's rows (CaseSpec, JobRow): aggregation needs no store
#include "stats.h"

namespace talus::orch {

struct Criteria {
  double alpha_cri = 0.2;
  double p_cri = 0.6;
};

// The jobs of a case outside the model's validity (common/validity.h), and why: failed
// `outside_validity` jobs by the limit their message names (overlap), done jobs by each flag of
// their metrics (lateral_walls). A job counts once in `jobs`, once per limit in `by_limit`.
struct ValidityCount {
  int jobs = 0;
  std::map<std::string, int> by_limit;  // every name of common::validity_limits(), 0 included
  bool any() const { return jobs > 0; }
};

// The limits one job broke: none unless it failed outside_validity or is done with flags.
std::vector<std::string> broken_limits(const JobRow& job);

struct CaseResult {
  CaseSpec spec;
  int locations = 0;
  Counts counts;                    // the case's jobs by state
  int bounced = 0;                  // done locations that bounce
  double fraction = 0;              // bounced / done (NaN when none done)
  std::optional<bool> bounce;       // verdict from the done locations (empty when none)
  bool complete = false;            // no location pending (each done, failed or cancelled)
  bool decided = false;             // the verdict can no longer change, whatever the rest gives
  common::VerdictConfidence confidence;  // the bounce fraction's interval; significant: it clears p_cri
  ValidityCount outside_validity;   // its jobs outside the model's validity, by limit
};

struct BoundaryPoint {
  double radius_rm = 0;
  // "between" (thickness_rm between the last bouncing and the first non-bouncing H), "above"
  // (every known case bounces), "below" (none bounces), "unknown" (no verdict yet).
  std::string kind;
  std::optional<double> thickness_rm;
  bool monotonic = true;  // no bouncing case above the first non-bouncing one
};

struct Diagram {
  Criteria criteria;
  double confidence = common::kVerdictConfidence;  // family-wise, of each case's verdict
  std::vector<double> radii, thicknesses;  // ascending
  std::vector<CaseResult> cases;           // in case order
  std::vector<BoundaryPoint> boundary;     // one per radius, ascending
  std::vector<int> incomplete;             // case indices not complete
  std::vector<int> outside_validity;       // case indices with a job outside validity
};

Diagram diagram(const std::vector<CaseSpec>& cases, int locations, const std::vector<JobRow>& jobs,
                const Criteria& criteria, double confidence = common::kVerdictConfidence);
// The row of one case every answer about cases shares: case, radius_rm, thickness_rm,
// locations, bounced, fraction, verdict ("bounce", "no_bounce", null), confidence {level, looks,
// look_level, low, high, significant (null when none is done)}, complete, failed, pending
// (queued + running), outside_validity {jobs, by_limit: {overlap, lateral_walls}}.
json case_json(const CaseResult& r);
// criteria, radii_rm, thicknesses_rm, boundary, complete, incomplete_cases,
// outside_validity_cases, and cases: case_json plus n (the done locations), decided and
// cancelled.
json diagram_json(const Diagram& d);

// Summary of a metric over the done locations of a case.
Summary case_summary(const std::vector<JobRow>& jobs, int case_index, const std::string& metric);
std::vector<double> case_values(const std::vector<JobRow>& jobs, int case_index, const std::string& metric);

json summary_json(const Summary& s);

// The restitution coefficients of the first rebound (MODEL.md 5.2, engine/src/scenes/
// impact_metrics.h: -V_z / V_0z, V_x / V_0x, |V| / |V_0|, E_kb / E_kb0), what rockfall trajectory
// codes consume, in column order.
inline constexpr const char* kRestitutionMetrics[] = {"r_n", "r_t", "r_v", "r_e"};

// A case's restitution coefficients over its done locations.
// Which locations count: every done one whose result holds the coefficient (metric_value), a
// location without rebound included. The engine writes all four as 0 when V_boul never turned
// positive (no t'): the boulder stayed in the layer, and R = 0 is the true answer a trajectory
// code needs there (the block stops); leaving those locations out would raise the mean and hide
// how often the layer stops the block. `rebounded` counts the locations with t', so a code that
// treats stopping apart has it: over the rebounds only, the mean of r_n, r_v or r_e is
// mean n / rebounded (the others add 0; when every done result holds the coefficient). r_t is
// null for a vertical release (V_0x = 0: V_x / V_0x is not defined, the result says so), so such
// locations leave its n.
struct Restitution {
  int rebounded = 0;                            // done locations with t'
  std::map<std::string, Summary> coefficients;  // by kRestitutionMetrics name
};
Restitution case_restitution(const std::vector<JobRow>& jobs, int case_index);
// {rebounded, r_n: {n, mean, s, low, high, confidence: {level, dof, t_star, half_width, note}},
// r_t, r_v, r_e}: [low, high] is the Student t interval of the mean at `confidence`
// (mean_interval); with n < 2 s (n = 0: mean too), low, high and the numbers of confidence are
// null and its note says why.
json restitution_json(const Restitution& r, double confidence);

// {n, mean, s, s_over_mean, shapiro_wilk: {w, p} | null, ...}; with a reference: difference
// {confidence, dof, t_star, difference, low, high, percent, zero_inside}.
json stats_json(const std::vector<double>& values, const std::vector<double>* reference, double confidence);

}  // namespace talus::orch
