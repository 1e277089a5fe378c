#include "common/study_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/bouncing.h"
#include "common/metrics.h"

namespace talus::common {

namespace {

using nlohmann::json;

constexpr double kAlphaStep = 0.01;  // the alpha_cri grid's step

double number_or(const json& j, const char* key, double fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

// A variant's locations with the outcome of each.
struct Runs {
  std::vector<StudyLocation> locations;
  std::vector<const RunOutcome*> outcomes;  // nullptr: not run yet
};

Runs runs_of(const StudyVariant& v, const Outcomes& outcomes) {
  Runs r{v.locations, {}};
  for (const std::string& h : v.scenes) {
    const auto it = outcomes.find(h);
    r.outcomes.push_back(it == outcomes.end() ? nullptr : &it->second);
  }
  return r;
}

Cost cost_of(const Runs& r) {
  Cost c;
  for (const RunOutcome* o : r.outcomes) {
    if (!o || !o->ok) continue;
    const double wall = number_or(o->run, "wall", 0), steps = number_or(o->run, "steps", 0),
                 grains = number_or(o->run, "grains", 0);
    c.wall += wall;
    c.core_seconds += number_or(o->run, "cpu", wall);
    c.steps += steps;
    c.grains += grains;
    c.particle_steps += steps * (grains + 1);
    c.simulated += number_or(o->run, "simulated", 0);
    ++c.runs;
  }
  return c;
}

Drift drift_of(const Runs& r) {
  Drift d;
  double sum = 0;
  int n = 0;
  for (const RunOutcome* o : r.outcomes) {
    if (!o || !o->ok) continue;
    const auto v = metric_value(o->metrics, "energy_drift");
    if (!v) continue;
    sum += *v;
    ++n;
    d.worst = std::max(d.worst.value_or(*v), *v);
  }
  if (n > 0) d.mean = sum / n;
  return d;
}

// Pairs (variant location, reference location) at the same place.
std::vector<std::pair<std::size_t, std::size_t>> matches(const Runs& v, const Runs& ref) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < v.locations.size(); ++i)
    for (std::size_t j = 0; j < ref.locations.size(); ++j)
      if (same_place(v.locations[i], ref.locations[j])) {
        out.push_back({i, j});
        break;
      }
  return out;
}

std::optional<double> mean_of(const Runs& r, const std::string& metric) {
  double sum = 0;
  int n = 0;
  for (const RunOutcome* o : r.outcomes)
    if (const auto x = metric_value(o->metrics, metric)) {
      sum += *x;
      ++n;
    }
  if (n == 0) return std::nullopt;
  return sum / n;
}

MetricError metric_error(const std::string& metric, const Runs& v, const Runs& ref,
                         const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
  MetricError e;
  e.metric = metric;
  int undefined_v = 0, undefined_ref = 0, zero_ref = 0;
  double sum = 0, worst = 0;
  for (const auto& [i, j] : pairs) {
    const auto x = metric_value(v.outcomes[i]->metrics, metric);
    const auto r = metric_value(ref.outcomes[j]->metrics, metric);
    if (!r) ++undefined_ref;
    if (!x) ++undefined_v;
    if (!x || !r) continue;
    const double err = relative_error(*x, *r);
    if (!std::isfinite(err)) {
      ++zero_ref;
      continue;
    }
    sum += err;
    worst = std::max(worst, err);
    ++e.compared;
  }
  if (e.compared > 0) {
    e.mean = sum / e.compared;
    e.worst = worst;
  }
  std::vector<std::string> why;
  if (pairs.empty()) why.push_back("no location in common with the reference");
  if (undefined_ref) why.push_back("undefined in the reference at " + std::to_string(undefined_ref) + " location(s)");
  if (undefined_v) why.push_back("undefined in the variant at " + std::to_string(undefined_v) + " location(s)");
  if (zero_ref) why.push_back("reference value 0 at " + std::to_string(zero_ref) + " location(s)");
  const auto mv = mean_of(v, metric), mr = mean_of(ref, metric);
  if (mv && mr && std::isfinite(relative_error(*mv, *mr))) e.of_mean = relative_error(*mv, *mr);
  else why.push_back(!mr ? "no reference mean" : !mv ? "no variant mean" : "reference mean 0");
  for (std::size_t k = 0; k < why.size(); ++k) e.reason += (k ? "; " : "") + why[k];
  return e;
}

// Case verdict at (alpha, p_cri): the fraction of the locations that bounce, at least p_cri.
bool case_bounces(const Runs& r, double alpha, double p_cri) {
  int n = 0;
  for (const RunOutcome* o : r.outcomes) n += local_bounce(o->metrics, alpha) ? 1 : 0;
  return !r.outcomes.empty() && common::global_bounce(n, double(r.outcomes.size()), p_cri);
}

VerdictAgreement verdicts(const Runs& v, const Runs& ref, const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                          const json& criteria) {
  VerdictAgreement a;
  const double p_cri = criteria["p_cri"].get<double>(), alpha_cri = criteria["alpha_cri"].get<double>();
  int same_local = 0, same_case = 0;
  const std::vector<double> grid = alpha_grid(criteria["alpha_max"].get<double>());
  for (double alpha : grid) {
    for (const auto& [i, j] : pairs)
      same_local += local_bounce(v.outcomes[i]->metrics, alpha) == local_bounce(ref.outcomes[j]->metrics, alpha);
    if (case_bounces(v, alpha, p_cri) == case_bounces(ref, alpha, p_cri)) ++same_case;
    else a.disagree.push_back(alpha);
  }
  const double alphas = double(grid.size());
  if (!pairs.empty()) a.local = same_local / (alphas * double(pairs.size()));
  else a.reason = "no location in common with the reference: local verdicts not compared";
  a.cases = same_case / alphas;
  a.variant_bounces = case_bounces(v, alpha_cri, p_cri);
  a.reference_bounces = case_bounces(ref, alpha_cri, p_cri);
  a.at_alpha_cri = *a.variant_bounces == *a.reference_bounces;
  return a;
}

}  // namespace

RunOutcome outcome_of_message(const json& m) {
  RunOutcome o;
  if (m.value("type", "") == "result") {
    o.ok = true;
    o.metrics = m.value("metrics", json::object());
    o.run = m.value("run", json::object());
  } else {
    o.code = m.value("code", "internal");
    o.message = m.value("message", "");
  }
  return o;
}

const std::vector<std::string>& compared_metrics() {
  static const std::vector<std::string> names = {
      "max_f_boul",       "t_max_f_boul",  "impact_duration", "max_penetration", "final_penetration",
      "rebound_velocity", "amplification", "r_n",             "r_v",             "r_e"};
  return names;
}

std::vector<double> alpha_grid(double alpha_max) {
  std::vector<double> g;
  const int steps = int(std::lround(alpha_max / kAlphaStep));
  for (int i = 0; i < steps; ++i) g.push_back(i * kAlphaStep);
  g.push_back(alpha_max);
  return g;
}

double relative_error(double value, double reference) {
  if (reference == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::abs(value - reference) / std::abs(reference);
}

VariantComparison compare_variant(const StudyPlan& plan, const StudyVariant& variant, const Outcomes& outcomes) {
  VariantComparison c;
  const Runs v = runs_of(variant, outcomes), ref = runs_of(plan.reference(), outcomes);
  c.cost = cost_of(v);
  c.status = "done";
  for (std::size_t i = 0; i < v.outcomes.size(); ++i) {
    if (!v.outcomes[i]) {
      if (c.status == "done") c.status = "pending";
    } else if (!v.outcomes[i]->ok && c.status != "failed") {
      c.status = "failed";
      c.code = v.outcomes[i]->code;
      c.message = v.outcomes[i]->message;
      c.failed_location = v.locations[i].index;
    }
  }
  c.drift = drift_of(v);
  if (c.status != "done") return c;
  const bool ref_done = std::all_of(ref.outcomes.begin(), ref.outcomes.end(),
                                    [](const RunOutcome* o) { return o && o->ok; });
  if (!ref_done) {
    c.verdicts.reason = "the reference did not complete: nothing to compare with";
    return c;
  }
  const auto pairs = matches(v, ref);
  for (const std::string& m : compared_metrics()) c.errors.push_back(metric_error(m, v, ref, pairs));
  c.verdicts = verdicts(v, ref, pairs, plan.normalized["base"]["criteria"]);
  return c;
}

}  // namespace talus::common
