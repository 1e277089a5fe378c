// Aggregation of stored per-job results (no rerun): local and global bouncing (MODEL.md 5.3) for
// any criteria, the occurrence diagram with its regime boundary, per-case and per-location
// rows, and per-location statistics (MODEL.md 5.4).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stats.h"
#include "store.h"

namespace talus::orch {

struct Criteria {
  double alpha_cri = 0.2;
  double p_cri = 0.6;
};

struct CaseResult {
  CaseSpec spec;
  int locations = 0;
  int done = 0, failed = 0, running = 0, queued = 0, cancelled = 0;
  int bounced = 0;
  double fraction = 0;              // bounced / done (NaN when none done)
  std::optional<bool> bounce;       // verdict from the done locations (empty when none)
  bool complete = false;            // every location done
  bool decided = false;             // the verdict can no longer change, whatever the rest gives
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
  std::vector<double> radii, thicknesses;  // ascending
  std::vector<CaseResult> cases;           // in case order
  std::vector<BoundaryPoint> boundary;     // one per radius, ascending
  std::vector<int> incomplete;             // case indices not complete
};

Diagram diagram(const std::vector<CaseSpec>& cases, int locations, const std::vector<JobRow>& jobs,
                const Criteria& criteria);
json diagram_json(const Diagram& d);
std::string diagram_csv(const Diagram& d);

// Summary of a metric over the done locations of a case.
Summary case_summary(const std::vector<JobRow>& jobs, int case_index, const std::string& metric);
std::vector<double> case_values(const std::vector<JobRow>& jobs, int case_index, const std::string& metric);

json summary_json(const Summary& s);
// {n, mean, s, s_over_mean, shapiro_wilk: {w, p} | null, ...}; with a reference: difference
// {confidence, dof, t_star, difference, low, high, percent, zero_inside}.
json stats_json(const std::vector<double>& values, const std::vector<double>* reference, double confidence);

}  // namespace talus::orch
