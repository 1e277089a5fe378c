#include "aggregate.h"

#include "common/bouncing.h"
#include "common/metrics.h"
#include "common/numbers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace talus::orch {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

const auto number = common::json_number;
using common::csv_number;
using common::local_bounce;
using common::metric_value;

}  // namespace

Diagram diagram(const std::vector<CaseSpec>& cases, int locations, const std::vector<JobRow>& jobs,
                const Criteria& criteria) {
  Diagram d;
  d.criteria = criteria;
  std::set<double> radii, thicknesses;
  for (const CaseSpec& c : cases) {
    radii.insert(c.radius_rm);
    thicknesses.insert(c.thickness_rm);
    CaseResult r;
    r.spec = c;
    r.locations = locations;
    d.cases.push_back(r);
  }
  d.radii.assign(radii.begin(), radii.end());
  d.thicknesses.assign(thicknesses.begin(), thicknesses.end());
  for (const JobRow& j : jobs) {
    if (j.case_index < 0 || std::size_t(j.case_index) >= d.cases.size()) continue;
    CaseResult& r = d.cases[std::size_t(j.case_index)];
    switch (j.state) {
      case JobState::done:
        ++r.done;
        if (local_bounce(j.metrics, criteria.alpha_cri)) ++r.bounced;
        break;
      case JobState::failed: ++r.failed; break;
      case JobState::running: ++r.running; break;
      case JobState::queued: ++r.queued; break;
      case JobState::cancelled: ++r.cancelled; break;
    }
  }
  for (CaseResult& r : d.cases) {
    r.complete = r.done == r.locations;
    if (r.done > 0) {
      r.fraction = double(r.bounced) / double(r.done);
      r.bounce = r.fraction >= criteria.p_cri;
      // Still to come: queued and running jobs. The verdict over all locations that will have
      // results cannot change when it holds for every outcome of those.
      const int pending = r.queued + r.running;
      const int total = r.done + pending;
      const bool bounce_all_fail = double(r.bounced) / double(total) >= criteria.p_cri;
      const bool bounce_all_pass = double(r.bounced + pending) / double(total) >= criteria.p_cri;
      r.decided = bounce_all_fail == bounce_all_pass;
    } else {
      r.fraction = kNaN;
    }
    if (!r.complete) d.incomplete.push_back(r.spec.index);
  }
  for (double rb : d.radii) {
    std::vector<const CaseResult*> column;
    for (const CaseResult& r : d.cases)
      if (r.spec.radius_rm == rb && r.bounce) column.push_back(&r);
    std::sort(column.begin(), column.end(),
              [](auto* a, auto* b) { return a->spec.thickness_rm < b->spec.thickness_rm; });
    BoundaryPoint p;
    p.radius_rm = rb;
    if (column.empty()) {
      p.kind = "unknown";
    } else {
      std::size_t first_nb = column.size();
      for (std::size_t i = 0; i < column.size(); ++i)
        if (!*column[i]->bounce) {
          first_nb = i;
          break;
        }
      if (first_nb == column.size()) p.kind = "above";
      else if (first_nb == 0) p.kind = "below";
      else {
        p.kind = "between";
        p.thickness_rm = 0.5 * (column[first_nb - 1]->spec.thickness_rm + column[first_nb]->spec.thickness_rm);
      }
      for (std::size_t i = first_nb; i < column.size(); ++i)
        if (*column[i]->bounce) p.monotonic = false;
    }
    d.boundary.push_back(p);
  }
  return d;
}

json diagram_json(const Diagram& d) {
  json cases = json::array();
  for (const CaseResult& r : d.cases) {
    cases.push_back({{"case", r.spec.index},
                     {"radius_rm", r.spec.radius_rm},
                     {"thickness_rm", r.spec.thickness_rm},
                     {"locations", r.locations},
                     {"n", r.done},
                     {"bounced", r.bounced},
                     {"fraction", number(r.fraction)},
                     {"verdict", r.bounce ? json(*r.bounce ? "bounce" : "no_bounce") : json(nullptr)},
                     {"complete", r.complete},
                     {"decided", r.decided},
                     {"failed", r.failed},
                     {"pending", r.queued + r.running},
                     {"cancelled", r.cancelled}});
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
          {"incomplete_cases", d.incomplete}};
}

std::string diagram_csv(const Diagram& d) {
  std::string out = "case,radius_rm,thickness_rm,locations,n,bounced,fraction,verdict,complete,decided,failed,pending,alpha_cri,p_cri\n";
  for (const CaseResult& r : d.cases) {
    out += std::to_string(r.spec.index) + "," + csv_number(r.spec.radius_rm) + "," +
           csv_number(r.spec.thickness_rm) + "," + std::to_string(r.locations) + "," + std::to_string(r.done) +
           "," + std::to_string(r.bounced) + "," + csv_number(r.fraction) + "," +
           (r.bounce ? (*r.bounce ? "bounce" : "no_bounce") : "") + "," + (r.complete ? "true" : "false") +
           "," + (r.decided ? "true" : "false") + "," + std::to_string(r.failed) + "," +
           std::to_string(r.queued + r.running) + "," + csv_number(d.criteria.alpha_cri) + "," +
           csv_number(d.criteria.p_cri) + "\n";
  }
  return out;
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
  return {{"n", s.n}, {"mean", number(s.mean)}, {"s", number(s.n > 1 ? s.sd : kNaN)},
          {"s_over_mean", number(s.n > 1 ? s.cv : kNaN)}, {"min", number(s.min)}, {"max", number(s.max)}};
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
              {"high", m.high}, {"percent", number(m.percent)}, {"zero_inside", m.zero_inside},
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
