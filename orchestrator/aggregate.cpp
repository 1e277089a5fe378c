// The diagram from stored results, its JSON and the per-case statistics and restitution
// coefficients (aggregate.h).
#include "aggregate.h"

#include "common/bouncing.h"
#include "common/metrics.h"
#include "common/numbers.h"
#include "common/protocol.h"
#include "common/validity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace talus::orch {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

using common::json_number;
using common::local_bounce;
using common::metric_value;

// The verdict of a case from its done locations, how sure it is, and whether the pending ones
// could change it.
void decide(CaseResult& r, double p_cri, double confidence) {
  const std::int64_t done = r.counts.done;
  // Complete: every location has its final state (done, failed or cancelled); nothing more
  // will come, so a finished campaign with failed runs is not shown as still running.
  r.complete = r.counts.done + r.counts.failed + r.counts.cancelled == r.locations;
  // Looks are counted over the planned locations: polls between results repeat a look, and
  // failed locations only leave looks unused.
  r.confidence = common::verdict_confidence(r.bounced, int(done), r.locations, p_cri, confidence);
  if (done == 0) {
    r.fraction = kNaN;
    return;
  }
  r.fraction = double(r.bounced) / double(done);
  r.bounce = common::global_bounce(r.bounced, double(done), p_cri);
  // Still to come: queued and running jobs. The verdict over all locations that will have
  // results cannot change when it holds for every outcome of those.
  r.decided = common::verdict_settled(r.bounced, double(done), double(r.counts.pending()), p_cri);
}

// The regime boundary of the column R_b = rb, from the cases with a verdict.
BoundaryPoint boundary_of(double rb, const std::vector<CaseResult>& cases) {
  std::vector<const CaseResult*> column;
  for (const CaseResult& r : cases)
    if (r.spec.radius_rm == rb && r.bounce) column.push_back(&r);
  std::sort(column.begin(), column.end(),
            [](auto* a, auto* b) { return a->spec.thickness_rm < b->spec.thickness_rm; });
  BoundaryPoint p;
  p.radius_rm = rb;
  if (column.empty()) {
    p.kind = "unknown";
    return p;
  }
  const auto first_nb = std::find_if(column.begin(), column.end(), [](auto* r) { return !*r->bounce; });
  if (first_nb == column.end()) {
    p.kind = "above";
  } else if (first_nb == column.begin()) {
    p.kind = "below";
  } else {
    p.kind = "between";
    p.thickness_rm = 0.5 * ((*(first_nb - 1))->spec.thickness_rm + (*first_nb)->spec.thickness_rm);
  }
  p.monotonic = std::none_of(first_nb, column.end(), [](auto* r) { return *r->bounce; });
  return p;
}

ValidityCount no_breaks() {
  ValidityCount c;
  for (const std::string& limit : common::validity_limits()) c.by_limit[limit] = 0;
  return c;
}

void count_breaks(const JobRow& j, ValidityCount& c) {
  const std::vector<std::string> limits = broken_limits(j);
  if (limits.empty()) return;
  ++c.jobs;
  for (const std::string& l : limits) ++c.by_limit[l];
}

// {level, looks, look_level, low, high, significant}: low and high bound the bounce fraction at
// look_level, the level that keeps `level` over all the looks (common/verdict_confidence.h).
json confidence_json(const common::VerdictConfidence& v) {
  return {{"level", v.level},
          {"looks", v.looks},
          {"look_level", v.look_level},
          {"low", v.interval.low},
          {"high", v.interval.high},
          {"significant", v.significant ? json(*v.significant) : json(nullptr)}};
}

}  // namespace

std::vector<std::string> broken_limits(const JobRow& j) {
  std::vector<std::string> out;
  if (j.state == JobState::failed && j.error_code == protocol::name(protocol::ErrorCode::outside_validity)) {
    // overlap is the one limit that ends a run; a message of another form still names it
    out.push_back(common::exceeded_limit(j.error_message.value_or("")).value_or(common::kOverlap));
  } else if (j.state == JobState::done) {
    for (const common::ValidityFlag& f : common::validity_flags(j.metrics))
      if (std::find(out.begin(), out.end(), f.name) == out.end()) out.push_back(f.name);
  }
  return out;
}

Diagram diagram(const std::vector<CaseSpec>& cases, int locations, const std::vector<JobRow>& jobs,
                const Criteria& criteria, double confidence) {
  Diagram d;
  d.criteria = criteria;
  d.confidence = confidence;
  std::set<double> radii, thicknesses;
  for (const CaseSpec& c : cases) {
    radii.insert(c.radius_rm);
    thicknesses.insert(c.thickness_rm);
    CaseResult r;
    r.spec = c;
    r.locations = locations;
    r.outside_validity = no_breaks();
    d.cases.push_back(r);
  }
  d.radii.assign(radii.begin(), radii.end());
  d.thicknesses.assign(thicknesses.begin(), thicknesses.end());
  for (const JobRow& j : jobs) {
    if (j.case_index < 0 || std::size_t(j.case_index) >= d.cases.size()) continue;
    CaseResult& r = d.cases[std::size_t(j.case_index)];
    ++r.counts[j.state];
    if (j.state == JobState::done && local_bounce(j.metrics, criteria.alpha_cri)) ++r.bounced;
    count_breaks(j, r.outside_validity);
  }
  for (CaseResult& r : d.cases) {
    decide(r, criteria.p_cri, confidence);
    if (!r.complete) d.incomplete.push_back(r.spec.index);
    if (r.outside_validity.any()) d.outside_validity.push_back(r.spec.index);
  }
  for (double rb : d.radii) d.boundary.push_back(boundary_of(rb, d.cases));
  return d;
}

json case_json(const CaseResult& r) {
  return {{"case", r.spec.index},
          {"radius_rm", r.spec.radius_rm},
          {"thickness_rm", r.spec.thickness_rm},
          {"locations", r.locations},
          {"bounced", r.bounced},
          {"fraction", json_number(r.fraction)},
          {"verdict", r.bounce ? json(*r.bounce ? "bounce" : "no_bounce") : json(nullptr)},
          {"confidence", confidence_json(r.confidence)},
          {"complete", r.complete},
          {"failed", r.counts.failed},
          {"pending", r.counts.pending()},
          {"outside_validity", {{"jobs", r.outside_validity.jobs}, {"by_limit", r.outside_validity.by_limit}}}};
}

json diagram_json(const Diagram& d) {
  json cases = json::array();
  for (const CaseResult& r : d.cases) {
    json row = case_json(r);
    row["n"] = r.counts.done;
    row["decided"] = r.decided;
    row["cancelled"] = r.counts.cancelled;
    cases.push_back(row);
  }
  json boundary = json::array();
  for (const BoundaryPoint& p : d.boundary)
    boundary.push_back({{"radius_rm", p.radius_rm},
                        {"kind", p.kind},
                        {"thickness_rm", p.thickness_rm ? json(*p.thickness_rm) : json(nullptr)},
                        {"monotonic", p.monotonic}});
  return {{"criteria", {{"alpha_cri", d.criteria.alpha_cri}, {"p_cri", d.criteria.p_cri}}},
          {"radii_rm", d.radii},
          {"thicknesses_rm", d.thicknesses},
          {"cases", cases},
          {"boundary", boundary},
          {"complete", d.incomplete.empty()},
          {"incomplete_cases", d.incomplete},
          {"outside_validity_cases", d.outside_validity}};
}

std::vector<double> case_values(const std::vector<JobRow>& jobs, int case_index, const std::string& metric) {
  std::vector<double> v;
  for (const JobRow& j : jobs)
    if (j.case_index == case_index && j.state == JobState::done)
      if (auto x = metric_value(j.metrics, metric)) v.push_back(*x);
  return v;
}

Summary case_summary(const std::vector<JobRow>& jobs, int case_index, const std::string& metric) {
  return summarize(case_values(jobs, case_index, metric));
}

json summary_json(const Summary& s) {
  return {{"n", s.n}, {"mean", json_number(s.mean)}, {"s", json_number(s.n > 1 ? s.sd : kNaN)},
          {"s_over_mean", json_number(s.n > 1 ? s.cv : kNaN)}, {"min", json_number(s.min)}, {"max", json_number(s.max)}};
}

namespace {

// {n, mean, s, low, high, confidence} of one coefficient (restitution_json).
json mean_interval_json(const Summary& s, double confidence) {
  json out = {{"n", s.n}, {"mean", json_number(s.mean)}, {"s", json_number(s.n > 1 ? s.sd : kNaN)}};
  if (s.n < 2) {
    out["low"] = out["high"] = nullptr;
    out["confidence"] = {{"level", confidence}, {"dof", nullptr}, {"t_star", nullptr}, {"half_width", nullptr},
                         {"note", "the confidence interval of a mean needs at least 2 values"}};
    return out;
  }
  const MeanInterval m = mean_interval(s, confidence);
  out["low"] = json_number(m.low);
  out["high"] = json_number(m.high);
  out["confidence"] = {{"level", confidence}, {"dof", m.dof}, {"t_star", m.t_star},
                       {"half_width", json_number(m.half_width)}, {"note", nullptr}};
  return out;
}

}  // namespace

Restitution case_restitution(const std::vector<JobRow>& jobs, int case_index) {
  Restitution r;
  // t' exists as in the bouncing rule (common/bouncing.h): t' >= 0; undefined reads as no value.
  const std::vector<double> t_prime = case_values(jobs, case_index, "t_prime");
  r.rebounded = int(std::count_if(t_prime.begin(), t_prime.end(), [](double t) { return t >= 0; }));
  for (const char* name : kRestitutionMetrics) r.coefficients[name] = case_summary(jobs, case_index, name);
  return r;
}

json restitution_json(const Restitution& r, double confidence) {
  json out = {{"rebounded", r.rebounded}};
  for (const auto& [name, s] : r.coefficients) out[name] = mean_interval_json(s, confidence);
  return out;
}

json stats_json(const std::vector<double>& values, const std::vector<double>* reference, double confidence) {
  const Summary s = summarize(values);
  json out = summary_json(s);
  std::string why;
  if (auto sw = shapiro_wilk(values, &why))
    out["shapiro_wilk"] = {{"w", sw->w}, {"p", sw->p}, {"note", nullptr}};
  else
    out["shapiro_wilk"] = {{"w", nullptr}, {"p", nullptr}, {"note", why}};
  if (reference) {
    const Summary r = summarize(*reference);
    json ref = summary_json(r);
    json diff;
    if (s.n >= 2 && r.n >= 2) {
      const MeanDifference m = mean_difference(s, r, confidence);
      diff = {{"confidence", confidence}, {"dof", m.dof},         {"t_star", m.t_star},
              {"difference", m.difference}, {"half_width", m.half_width}, {"low", m.low},
              {"high", m.high}, {"percent", json_number(m.percent)}, {"zero_inside", m.zero_inside},
              {"significant", !m.zero_inside}, {"note", nullptr}};
    } else {
      diff = {{"confidence", confidence}, {"note", "the difference of means needs at least 2 values in each case"}};
    }
    out["reference"] = ref;
    out["difference"] = diff;
  }
  return out;
}

}  // namespace talus::orch
